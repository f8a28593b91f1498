//! The normal equations solved by faer's dense Cholesky (`LLᵀ`, in place): how TEB solved the
//! default's system until 2026-12-25, now the reference the banded solve is tested against.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::{factor, solve};
use faer::{Conj, MatMut, Par};

use super::NotPositiveDefinite;

/// The dense solver and its buffers.
#[derive(Default)]
pub struct DenseSolver {
    /// The damped matrix, column-major, overwritten by its factor.
    matrix: Vec<f64>,
    /// faer's workspace, and the size it was made for.
    scratch: Option<(usize, MemBuffer)>,
}

impl std::fmt::Debug for DenseSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseSolver").field("capacity", &self.matrix.capacity()).finish()
    }
}

impl Clone for DenseSolver {
    /// Buffers only: a clone starts empty.
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl DenseSolver {
    /// Factorises the symmetric matrix whose lower triangle `hess` holds (`nv × nv`,
    /// row-major, entry `(i, j)` with `i ≥ j` at `i·nv + j`; the upper triangle is not read),
    /// its diagonal mapped by `diagonal` (λ's damping), and solves it for `rhs` in place.
    pub fn solve(
        &mut self,
        hess: &[f64],
        nv: usize,
        diagonal: impl Fn(f64) -> f64,
        rhs: MatMut<'_, f64>,
    ) -> Result<(), NotPositiveDefinite> {
        self.matrix.resize(nv * nv, 0.0);
        // Column j of the lower triangle is row j of `hess` read down its column.
        for j in 0..nv {
            let column = &mut self.matrix[j * nv..(j + 1) * nv];
            column[j] = diagonal(hess[j * nv + j]);
            for i in j + 1..nv {
                column[i] = hess[i * nv + j];
            }
        }
        if self.scratch.as_ref().is_none_or(|(size, _)| *size < nv) {
            let req = factor::cholesky_in_place_scratch::<f64>(nv, Par::Seq, Default::default())
                .or(solve::solve_in_place_scratch::<f64>(nv, 1, Par::Seq));
            self.scratch = Some((nv, MemBuffer::new(req)));
        }
        let Some((_, buffer)) = self.scratch.as_mut() else { return Err(NotPositiveDefinite) };
        let mut factor_in_place = MatMut::from_column_major_slice_mut(&mut self.matrix, nv, nv);
        factor::cholesky_in_place(
            factor_in_place.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(buffer),
            Default::default(),
        )
        .map_err(|_| NotPositiveDefinite)?;
        solve::solve_in_place_with_conj(
            factor_in_place.as_ref(),
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(buffer),
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::banded_system as system;
    use super::*;
    use faer::Mat;

    #[test]
    fn the_step_solves_the_damped_system_and_the_buffers_are_reused() {
        let mut solver = DenseSolver::default();
        for (seed, nv) in [(1, 12), (2, 30), (3, 12), (4, 160)] {
            let (mut hess, grad) = system(nv, seed);
            // Garbage above the diagonal: only the lower triangle may be read.
            for i in 0..nv {
                for j in i + 1..nv {
                    hess[i * nv + j] = f64::NAN;
                }
            }
            for lambda in [1e-2, 0.4] {
                let damped = |d: f64| d + lambda * (d + 1e-6) + 1e-9;
                let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
                solver
                    .solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut step, nv, 1))
                    .unwrap();
                // The full symmetric matrix times the step gives back −grad.
                let full = Mat::<f64>::from_fn(nv, nv, |i, j| {
                    let (i, j) = if i >= j { (i, j) } else { (j, i) };
                    if i == j {
                        damped(hess[i * nv + i])
                    } else {
                        hess[i * nv + j]
                    }
                });
                for i in 0..nv {
                    let row: f64 = (0..nv).map(|j| full[(i, j)] * step[j]).sum();
                    assert!((row + grad[i]).abs() < 1e-10, "seed {seed}, row {i}: {row} vs {}", -grad[i]);
                }
            }
        }
    }
}
