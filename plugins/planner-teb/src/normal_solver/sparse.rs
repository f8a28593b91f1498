//! The normal equations of a band of more than [`super::DENSE_UP_TO`] variables solved by
//! faer's sparse Cholesky into reused buffers: the lower triangle is read straight from the
//! dense accumulator into compressed columns, and the symbolic factorisation (AMD ordering,
//! elimination tree, supernodes: most of a small factorisation's time) is kept per sparsity
//! pattern and reused whenever a pattern comes back — across λ retries, iterations, candidate
//! bands and cycles. The numeric factorisation and the solve run in a reused [`MemBuffer`].
//!
//! The calls are the ones `SparseColMat::sp_cholesky` and `Llt::solve_in_place` make, on the
//! same pattern and values, so the step is bit for bit the one they give.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::NotPositiveDefinite;

/// Patterns whose symbolic factorisation is kept (least recently used replaced).
const CACHED_PATTERNS: usize = 16;

/// One kept symbolic factorisation and the pattern it was computed for.
struct Cached {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    last_used: u64,
}

/// The sparse solver and its buffers.
#[derive(Default)]
pub struct SparseSolver {
    /// The current pattern: compressed columns of the lower triangle (diagonal first in each).
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Where each stored entry is in the dense `nv × nv` accumulator.
    dense_at: Vec<usize>,
    values: Vec<f64>,
    /// The kept pattern that matches the current one.
    current: Option<usize>,
    cache: Vec<Cached>,
    clock: u64,
    factor_values: Vec<f64>,
    /// One workspace, as large as the largest kept pattern's.
    scratch: Option<(StackReq, MemBuffer)>,
    /// Symbolic factorisations computed and reused (for the profile note and the tests).
    pub computed: u64,
    /// See `computed`.
    pub reused: u64,
}

impl std::fmt::Debug for SparseSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseSolver")
            .field("patterns", &self.cache.len())
            .field("computed", &self.computed)
            .field("reused", &self.reused)
            .finish()
    }
}

impl Clone for SparseSolver {
    /// A cache: a clone starts empty.
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl SparseSolver {
    /// Takes the pattern of the dense lower triangle `hess` (`nv × nv`, row-major, entry
    /// `(i, j)` with `i ≥ j` at `i·nv + j`): every non-zero below the diagonal, and the whole
    /// diagonal. Finds its symbolic factorisation among the kept ones or computes it.
    pub fn set_pattern(&mut self, hess: &[f64], nv: usize) {
        self.col_ptr.clear();
        self.row_idx.clear();
        self.dense_at.clear();
        self.col_ptr.push(0);
        for j in 0..nv {
            for i in j..nv {
                let at = i * nv + j;
                if i == j || hess[at] != 0.0 {
                    self.row_idx.push(i);
                    self.dense_at.push(at);
                }
            }
            self.col_ptr.push(self.row_idx.len());
        }
        self.clock += 1;
        let found = self.cache.iter().position(|c| c.col_ptr == self.col_ptr && c.row_idx == self.row_idx);
        self.current = match found {
            Some(k) => {
                self.reused += 1;
                Some(k)
            }
            None => self.compute_symbolic(nv),
        };
        if let Some(k) = self.current {
            self.cache[k].last_used = self.clock;
        }
    }

    fn compute_symbolic(&mut self, nv: usize) -> Option<usize> {
        let pattern = SymbolicSparseColMatRef::new_checked(nv, nv, &self.col_ptr, None, &self.row_idx);
        let symbolic =
            factorize_symbolic_cholesky(pattern, Side::Lower, Default::default(), Default::default()).ok()?;
        self.computed += 1;
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let fits = self.scratch.as_ref().is_some_and(|(have, _)| {
            have.size_bytes() >= scratch.size_bytes() && have.align_bytes() >= scratch.align_bytes()
        });
        if !fits {
            let req = self.scratch.as_ref().map_or(scratch, |(have, _)| have.or(scratch));
            self.scratch = Some((req, MemBuffer::new(req)));
        }
        let entry = Cached {
            col_ptr: self.col_ptr.clone(),
            row_idx: self.row_idx.clone(),
            symbolic,
            last_used: self.clock,
        };
        if self.cache.len() < CACHED_PATTERNS {
            self.cache.push(entry);
            return Some(self.cache.len() - 1);
        }
        let oldest = (0..self.cache.len()).min_by_key(|&k| self.cache[k].last_used)?;
        self.cache[oldest] = entry;
        Some(oldest)
    }

    /// Factorises the matrix of the current pattern with the values `hess` holds, the diagonal
    /// mapped by `diagonal` (λ's damping), and solves it for `rhs` in place.
    pub fn solve(
        &mut self,
        hess: &[f64],
        nv: usize,
        diagonal: impl Fn(f64) -> f64,
        rhs: MatMut<'_, f64>,
    ) -> Result<(), NotPositiveDefinite> {
        let k = self.current.ok_or(NotPositiveDefinite)?;
        self.values.clear();
        for j in 0..nv {
            let (start, end) = (self.col_ptr[j], self.col_ptr[j + 1]);
            for (slot, &at) in self.dense_at[start..end].iter().enumerate() {
                let v = hess[at];
                // The first entry of a column is its diagonal.
                self.values.push(if slot == 0 { diagonal(v) } else { v });
            }
        }
        let symbolic = &self.cache[k].symbolic;
        let par = Par::Seq;
        // Grown to every kept pattern's needs when that pattern was added.
        let Some((_, buffer)) = self.scratch.as_mut() else { return Err(NotPositiveDefinite) };
        self.factor_values.resize(symbolic.len_val(), 0.0);
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(nv, nv, &self.col_ptr, None, &self.row_idx),
            &self.values,
        );
        let llt = symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor_values,
                matrix,
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(buffer),
                Default::default(),
            )
            .map_err(|_| NotPositiveDefinite)?;
        llt.solve_in_place_with_conj(Conj::No, rhs, par, MemStack::new(buffer));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::banded_system as system;
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};
    use faer::Mat;

    /// What the optimiser did before: triplets, `sp_cholesky`, `solve_in_place`.
    fn by_sp_cholesky(hess: &[f64], grad: &[f64], nv: usize, lambda: f64) -> Vec<f64> {
        let mut triplets = Vec::new();
        for i in 0..nv {
            for j in 0..i {
                if hess[i * nv + j] != 0.0 {
                    triplets.push(Triplet::new(i, j, hess[i * nv + j]));
                }
            }
            let d = hess[i * nv + i];
            triplets.push(Triplet::new(i, i, d + lambda * (d + 1e-6) + 1e-9));
        }
        let h = SparseColMat::<usize, f64>::try_new_from_triplets(nv, nv, &triplets).unwrap();
        let llt = h.sp_cholesky(Side::Lower).unwrap();
        let mut step = Mat::<f64>::from_fn(nv, 1, |i, _| -grad[i]);
        llt.solve_in_place(step.as_mut());
        (0..nv).map(|i| step[(i, 0)]).collect()
    }

    #[test]
    fn the_step_is_bit_for_bit_sp_choleskys_and_a_pattern_seen_before_is_reused() {
        let mut solver = SparseSolver::default();
        for round in 0..2 {
            for (seed, nv) in [(1, 12), (2, 30), (3, 12)] {
                let (hess, grad) = system(nv, seed);
                solver.set_pattern(&hess, nv);
                for lambda in [1e-2, 0.4] {
                    let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
                    let damped = |d: f64| d + lambda * (d + 1e-6) + 1e-9;
                    solver
                        .solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut step, nv, 1))
                        .unwrap();
                    let expected = by_sp_cholesky(&hess, &grad, nv, lambda);
                    let same = step.iter().zip(&expected).all(|(a, b)| a.to_bits() == b.to_bits());
                    assert!(same, "round {round}, seed {seed}: {step:?} vs {expected:?}");
                }
            }
        }
        // Three distinct patterns, each computed once; the other three set_pattern calls reuse.
        assert_eq!((solver.computed, solver.reused), (3, 3));
    }
}
