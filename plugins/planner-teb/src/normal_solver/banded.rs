//! The normal equations solved by a banded Cholesky (`LLᵀ` in band storage, `nv · w²` work
//! for half-bandwidth `w`) in the order that makes them banded ([`BandedMatrix`]): every term
//! reads at most three consecutive poses and the times between them, so with each time placed
//! beside its poses ([`crate::variables::band_position`]) the matrix of a 40-pose band is 153
//! wide and at most 11 across its diagonal.

use super::banded_matrix::BandedMatrix;
use super::NotPositiveDefinite;

/// The banded solver and its buffers (kept from call to call: no allocation once grown).
#[derive(Clone, Debug, Default)]
pub struct BandedSolver {
    /// The factor's rows: row `i` holds `L[i][i − w ..= i]` in column order at
    /// `i·(w + 1) + (j − i + w)` (zeros before the first column), the diagonal `L[i][i]`
    /// last, kept as `1 / L[i][i]`.
    factor: Vec<f64>,
    /// The right-hand side in the banded order.
    rhs: Vec<f64>,
}

impl BandedSolver {
    /// Factorises `matrix`, every nonzero of which lies within `width` places of its diagonal
    /// (≤ [`BandedMatrix::MAX_WIDTH`]), damped — each diagonal entry mapped by
    /// `diagonal(variable, entry)`, and each `(a, b, value)` of `couplings` added to the
    /// entries between variables `a` and `b` (within the width) — and solves it for `rhs` (by
    /// variable) in place.
    pub fn solve(
        &mut self,
        matrix: &BandedMatrix,
        width: usize,
        diagonal: impl Fn(usize, f64) -> f64,
        couplings: impl IntoIterator<Item = (usize, usize, f64)>,
        rhs: &mut [f64],
    ) -> Result<(), NotPositiveDefinite> {
        let nv = matrix.len();
        let w = width.min(BandedMatrix::MAX_WIDTH).min(nv.saturating_sub(1));
        let stride = w + 1;
        // The damped matrix into the factor's storage.
        self.factor.clear();
        for r in 0..nv {
            self.factor.extend_from_slice(matrix.row_within(r, w));
            let last = self.factor.len() - 1;
            self.factor[last] = diagonal(matrix.var_at(r), self.factor[last]);
        }
        for (a, b, value) in couplings {
            let (pa, pb) = (matrix.place_of(a), matrix.place_of(b));
            let (r, d) = (pa.max(pb), pa.abs_diff(pb));
            assert!(d <= w, "a coupling {d} places apart, outside the width {w}");
            self.factor[r * stride + w - d] += value;
        }
        // Right-looking: column k of L from the updated column k of the matrix, then the
        // rows below it updated by it, each a contiguous run (L[i][j] −= L[i][k]·L[j][k]).
        // Every entry sees its updates in the order of k, as a row-by-row sum would.
        let mut column = [0.0; BandedMatrix::MAX_WIDTH];
        for k in 0..nv {
            let s = self.factor[k * stride + w];
            if !(s > 0.0 && s.is_finite()) {
                return Err(NotPositiveDefinite);
            }
            // The diagonal is kept as its reciprocal: a multiplication where each entry below
            // it would otherwise wait on a division.
            let inverse = 1.0 / s.sqrt();
            self.factor[k * stride + w] = inverse;
            let below = w.min(nv - 1 - k);
            for (t, l_ik) in column[..below].iter_mut().enumerate() {
                let entry = &mut self.factor[(k + 1 + t) * stride + w - (t + 1)];
                *entry *= inverse;
                *l_ik = *entry;
            }
            for t in 0..below {
                let i = k + 1 + t;
                let l_ik = column[t];
                // Row i's entries j = k + 1 ..= i.
                let row = &mut self.factor[i * stride + w - t..(i + 1) * stride];
                for (a, l_jk) in row.iter_mut().zip(&column[..=t]) {
                    *a -= l_ik * l_jk;
                }
            }
        }
        self.rhs.clear();
        self.rhs.extend((0..nv).map(|r| rhs[matrix.var_at(r)]));
        // L y = b (row by row), then Lᵀ x = y (row by row from the last, each row's
        // entries taken off the ones before it).
        for i in 0..nv {
            let from = i.saturating_sub(w);
            let row = &self.factor[i * stride..(i + 1) * stride];
            let dot = row[from + w - i..w].iter().zip(&self.rhs[from..i]).fold(0.0, |s, (l, y)| s + l * y);
            self.rhs[i] = (self.rhs[i] - dot) * row[w];
        }
        for k in (0..nv).rev() {
            let row = &self.factor[k * stride..(k + 1) * stride];
            let x = self.rhs[k] * row[w];
            self.rhs[k] = x;
            let from = k.saturating_sub(w);
            for (y, l) in self.rhs[from..k].iter_mut().zip(&row[from + w - k..w]) {
                *y -= l * x;
            }
        }
        for (r, x) in self.rhs.iter().enumerate() {
            rhs[matrix.var_at(r)] = *x;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::banded_matrix::Accumulate;
    use super::super::dense::dense_solve;
    use super::*;
    use faer::MatMut;

    /// A system banded in a shuffled order: `position` puts variable `v` at `position[v]`, and
    /// `hess` (dense, lower triangle) couples variables whose positions are at most `w` apart.
    fn shuffled_banded_system(nv: usize, w: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<usize>) {
        let mut x = seed | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut position: Vec<usize> = (0..nv).collect();
        for i in (1..nv).rev() {
            position.swap(i, (next() * (i + 1) as f64) as usize);
        }
        let mut hess = vec![0.0; nv * nv];
        for i in 0..nv {
            for j in 0..i {
                if position[i].abs_diff(position[j]) <= w && next() < 0.7 {
                    hess[i * nv + j] = next() - 0.5;
                }
            }
            // Diagonally dominant: positive definite.
            hess[i * nv + i] = 1.0 + 2.0 * w as f64;
        }
        let grad = (0..nv).map(|_| next() - 0.5).collect();
        (hess, grad, position)
    }

    /// The band of a dense lower triangle.
    fn banded(hess: &[f64], nv: usize, position: &[usize]) -> BandedMatrix {
        let mut m = BandedMatrix::default();
        m.set_order(nv, |v| position[v]);
        m.reset(nv);
        for i in 0..nv {
            for j in 0..=i {
                if hess[i * nv + j] != 0.0 {
                    m.add(i, j, hess[i * nv + j]);
                }
            }
        }
        m
    }

    proptest::proptest! {
        #[test]
        fn the_banded_step_is_the_dense_step(nv in 1usize..160, w in 0usize..12, seed in 0u64..u64::MAX) {
            let (hess, grad, position) = shuffled_banded_system(nv, w, seed);
            let damped = |d: f64| d + 0.01 * (d + 1e-6) + 1e-9;
            let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
            BandedSolver::default()
                .solve(&banded(&hess, nv, &position), w, |_, d| damped(d), [], &mut step)
                .unwrap();
            let mut dense_step: Vec<f64> = grad.iter().map(|g| -g).collect();
            dense_solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut dense_step, nv, 1)).unwrap();
            for (b, d) in step.iter().zip(&dense_step) {
                proptest::prop_assert!((b - d).abs() <= 1e-11 * (1.0 + d.abs()), "banded {b} vs dense {d}");
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_an_error_not_a_step() {
        let hess = vec![1.0, 0.0, 2.0, 1.0]; // [[1, 2], [2, 1]]: eigenvalues 3 and −1.
        let mut step = vec![1.0, 1.0];
        let result = BandedSolver::default().solve(&banded(&hess, 2, &[1, 0]), 1, |_, d| d, [], &mut step);
        assert!(result.is_err());
    }
}
