//! The Levenberg–Marquardt normal equations `(JᵀJ + λ·D) δ = −Jᵀr`, solved by Cholesky:
//! dense (`dense.rs`) for a band of up to [`DENSE_UP_TO`] variables, which every band of the
//! default `max_samples = 40` is (at most 3·38 + 39 = 153), sparse (`sparse.rs`) above.
//!
//! Why dense for the usual band: the pedestrian terms couple every segment's poses with all
//! the intervals before it, so the matrix is far from banded, and its sparsity pattern changes
//! whenever a hinge term switches on or off. The sparse solve then needs a new symbolic
//! analysis (ordering, elimination tree) most of the time — about a fifth of TEB's cycle, and
//! over a thousand allocations a cycle (`integration-tests/tests/no_allocation.rs`) — where
//! the dense one has none, and costs about as much in all (docs/PROFILE.md, "TEB's cycle").
//! For much larger bands the dense solve's `nv³` would dominate, so they stay sparse.
//!
//! With the band's times as cumulative variables (`time_variables = "cumulative"`) or the
//! pedestrian terms' times fixed for an outer iteration (`fix_pedestrian_times`, as
//! teb_local_planner's dynamic obstacle edges) the matrix is banded in the order that puts
//! each time beside its poses, and is solved banded (`banded.rs`) at any size.

use faer::MatMut;

mod banded;
mod dense;
mod sparse;

use banded::BandedSolver;
use dense::DenseSolver;
use sparse::SparseSolver;

/// Bands with at most this many variables are solved dense.
pub const DENSE_UP_TO: usize = 160;

/// The matrix was not numerically positive definite (the caller raises λ).
#[derive(Debug)]
pub struct NotPositiveDefinite;

/// The normal equations' solvers and their buffers (kept by the planner's workspace).
#[derive(Clone, Debug, Default)]
pub struct NormalSolver {
    dense: DenseSolver,
    sparse: SparseSolver,
    banded: BandedSolver,
    /// Whether the last pattern came with a banded order.
    use_banded: bool,
}

impl NormalSolver {
    /// Takes the matrix's pattern: `hess` is its lower triangle (`nv × nv`, row-major, entry
    /// `(i, j)` with `i ≥ j` at `i·nv + j`; the upper triangle is not read). Call once for
    /// every λ tried with the same `hess`, before [`NormalSolver::solve`].
    pub fn set_pattern(&mut self, hess: &[f64], nv: usize) {
        self.use_banded = false;
        if nv > DENSE_UP_TO {
            self.sparse.set_pattern(hess, nv);
        }
    }

    /// [`Self::set_pattern`] for a matrix that is banded with variable `v` at `position[v]`,
    /// every nonzero within `width` positions of the diagonal: the solves that follow are
    /// banded.
    pub fn set_banded_pattern(&mut self, nv: usize, position: &[usize], width: usize) {
        self.use_banded = true;
        self.banded.set_pattern(nv, position, width);
    }

    /// Factorises the matrix `hess` holds, its diagonal mapped by `diagonal` (λ's damping),
    /// and solves it for `rhs` in place.
    pub fn solve(
        &mut self,
        hess: &[f64],
        nv: usize,
        diagonal: impl Fn(f64) -> f64,
        rhs: MatMut<'_, f64>,
    ) -> Result<(), NotPositiveDefinite> {
        if self.use_banded {
            self.banded.solve(hess, nv, diagonal, rhs)
        } else if nv > DENSE_UP_TO {
            self.sparse.solve(hess, nv, diagonal, rhs)
        } else {
            self.dense.solve(hess, nv, diagonal, rhs)
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A banded SPD lower triangle, some off-diagonals zero, the rest pseudo-random.
    pub(super) fn banded_system(nv: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut hess = vec![0.0; nv * nv];
        let mut x = seed as f64 * 0.37 + 0.1;
        let mut next = || {
            x = (x * 7.31 + 0.17).fract();
            x
        };
        for i in 0..nv {
            for j in i.saturating_sub(3)..i {
                hess[i * nv + j] = if next() < 0.3 { 0.0 } else { next() - 0.5 };
            }
            hess[i * nv + i] = 2.0 + next();
        }
        let grad = (0..nv).map(|_| next() - 0.5).collect();
        (hess, grad)
    }

    #[test]
    fn an_indefinite_matrix_is_an_error_not_a_step() {
        let nv = 2;
        let hess = vec![1.0, 0.0, 2.0, 1.0]; // [[1, 2], [2, 1]]: eigenvalues 3 and −1.
        let mut step = vec![1.0, 1.0];
        let rhs = MatMut::from_column_major_slice_mut(&mut step, nv, 1);
        assert!(DenseSolver::default().solve(&hess, nv, |d| d, rhs).is_err());
        let mut sparse = SparseSolver::default();
        sparse.set_pattern(&hess, nv);
        let rhs = MatMut::from_column_major_slice_mut(&mut step, nv, 1);
        assert!(sparse.solve(&hess, nv, |d| d, rhs).is_err());
    }

    /// A random SPD lower triangle: `A·Aᵀ + nv·I` of a pseudo-random `A`, lower part only.
    fn system(nv: usize) -> (Vec<f64>, Vec<f64>) {
        let mut x = 0.3;
        let mut next = || {
            x = (x * 7.31 + 0.17f64).fract();
            x - 0.5
        };
        let a: Vec<f64> = (0..nv * nv).map(|_| next()).collect();
        let mut hess = vec![0.0; nv * nv];
        for i in 0..nv {
            for j in 0..=i {
                let dot: f64 = (0..nv).map(|k| a[i * nv + k] * a[j * nv + k]).sum();
                hess[i * nv + j] = dot + if i == j { nv as f64 } else { 0.0 };
            }
        }
        (hess, (0..nv).map(|_| next()).collect())
    }

    #[test]
    fn either_side_of_the_threshold_the_step_is_the_same_to_rounding() {
        for nv in [DENSE_UP_TO, DENSE_UP_TO + 1] {
            let (hess, grad) = system(nv);
            let damped = |d: f64| d * 1.01;
            let mut steps = Vec::new();
            for dense in [true, false] {
                let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
                let rhs = MatMut::from_column_major_slice_mut(&mut step, nv, 1);
                if dense {
                    DenseSolver::default().solve(&hess, nv, damped, rhs).unwrap();
                } else {
                    let mut s = SparseSolver::default();
                    s.set_pattern(&hess, nv);
                    s.solve(&hess, nv, damped, rhs).unwrap();
                }
                steps.push(step);
            }
            let mut via_dispatch: Vec<f64> = grad.iter().map(|g| -g).collect();
            let mut solver = NormalSolver::default();
            solver.set_pattern(&hess, nv);
            solver
                .solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut via_dispatch, nv, 1))
                .unwrap();
            let expected = if nv <= DENSE_UP_TO { &steps[0] } else { &steps[1] };
            assert_eq!(&via_dispatch, expected, "nv {nv}: the dispatch picks the wrong solver");
            for (d, s) in steps[0].iter().zip(&steps[1]) {
                assert!((d - s).abs() <= 1e-12 * (1.0 + s.abs()), "nv {nv}: dense {d} vs sparse {s}");
            }
        }
    }
}
