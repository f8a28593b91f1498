//! The normal equations solved by a banded Cholesky (`LLᵀ` in band storage, `nv · w²` work
//! for half-bandwidth `w`) in the order that makes them banded: with the band's times as
//! cumulative variables ([`crate::params::TimeVariables::Cumulative`]) or the pedestrian
//! terms' times fixed for an outer iteration ([`crate::params::TebParams::fix_pedestrian_times`])
//! every term reads at most three consecutive poses and the times between them, so with each
//! time placed beside its poses ([`crate::variables::band_position`]) the matrix of a 40-pose
//! band is 153 wide and 10 across its diagonal.

use faer::MatMut;

use super::NotPositiveDefinite;

/// The banded solver and its buffers (kept from call to call: no allocation once grown).
#[derive(Clone, Debug, Default)]
pub struct BandedSolver {
    /// The variable at each position of the banded order.
    var_at: Vec<usize>,
    /// The half-bandwidth in that order.
    width: usize,
    /// The factor's rows: row `i` holds `L[i][i − width ..= i]` at `i·(width + 1) + (i − j)`,
    /// the diagonal `L[i][i]` as `1 / L[i][i]`.
    factor: Vec<f64>,
    /// The right-hand side in the banded order.
    rhs: Vec<f64>,
}

impl BandedSolver {
    /// Takes the banded order (`position[var]`, a permutation of `0..nv`) and the
    /// half-bandwidth in it: every nonzero of the matrices solved next lies within `width`
    /// positions of the diagonal (the caller knows it from the terms' variables).
    pub fn set_pattern(&mut self, nv: usize, position: &[usize], width: usize) {
        self.var_at.clear();
        self.var_at.resize(nv, 0);
        for (v, &p) in position[..nv].iter().enumerate() {
            self.var_at[p] = v;
        }
        self.width = width.min(nv.saturating_sub(1));
    }

    /// Factorises the matrix `hess` holds (lower triangle, row-major, as
    /// [`super::NormalSolver::set_pattern`] takes it), its diagonal mapped by `diagonal`, and
    /// solves it for `rhs` in place. Entries outside the band of the last pattern are not read.
    pub fn solve(
        &mut self,
        hess: &[f64],
        nv: usize,
        diagonal: impl Fn(f64) -> f64,
        mut rhs: MatMut<'_, f64>,
    ) -> Result<(), NotPositiveDefinite> {
        let w = self.width;
        let stride = w + 1;
        self.factor.clear();
        self.factor.resize(nv * stride, 0.0);
        // The damped matrix into band storage, in the banded order.
        for r in 0..nv {
            let i = self.var_at[r];
            self.factor[r * stride] = diagonal(hess[i * nv + i]);
            for d in 1..=w.min(r) {
                let j = self.var_at[r - d];
                self.factor[r * stride + d] = hess[i.max(j) * nv + i.min(j)];
            }
        }
        // L row by row: L[i][j] = (A[i][j] − Σ_k L[i][k]·L[j][k]) / L[j][j], k over the band.
        for i in 0..nv {
            for j in i.saturating_sub(w)..=i {
                let from = i.saturating_sub(w).max(j.saturating_sub(w));
                let mut s = self.factor[i * stride + (i - j)];
                for k in from..j {
                    s -= self.factor[i * stride + (i - k)] * self.factor[j * stride + (j - k)];
                }
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(NotPositiveDefinite);
                    }
                    // The diagonal is kept as its reciprocal: a multiplication where each
                    // entry below it would otherwise wait on a division.
                    self.factor[i * stride] = 1.0 / s.sqrt();
                } else {
                    self.factor[i * stride + (i - j)] = s * self.factor[j * stride];
                }
            }
        }
        self.rhs.clear();
        self.rhs.resize(nv, 0.0);
        for (r, &v) in self.var_at.iter().enumerate() {
            self.rhs[r] = rhs[(v, 0)];
        }
        // L y = b, then Lᵀ x = y.
        for i in 0..nv {
            let mut s = self.rhs[i];
            for k in i.saturating_sub(w)..i {
                s -= self.factor[i * stride + (i - k)] * self.rhs[k];
            }
            self.rhs[i] = s * self.factor[i * stride];
        }
        for i in (0..nv).rev() {
            let mut s = self.rhs[i];
            for k in i + 1..(i + w + 1).min(nv) {
                s -= self.factor[k * stride + (k - i)] * self.rhs[k];
            }
            self.rhs[i] = s * self.factor[i * stride];
        }
        for (r, &v) in self.var_at.iter().enumerate() {
            rhs[(v, 0)] = self.rhs[r];
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense::DenseSolver;
    use super::*;

    /// A system banded in a shuffled order: `position` puts variable `v` at `position[v]`, and
    /// `hess` couples variables whose positions are at most `w` apart.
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

    proptest::proptest! {
        #[test]
        fn the_banded_step_is_the_dense_step(nv in 1usize..160, w in 0usize..12, seed in 0u64..u64::MAX) {
            let (mut hess, grad, position) = shuffled_banded_system(nv, w, seed);
            for i in 0..nv {
                for j in i + 1..nv {
                    hess[i * nv + j] = f64::NAN; // only the lower triangle may be read
                }
            }
            let damped = |d: f64| d + 0.01 * (d + 1e-6) + 1e-9;
            let mut banded = BandedSolver::default();
            banded.set_pattern(nv, &position, w);
            let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
            banded.solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut step, nv, 1)).unwrap();
            let mut dense_step: Vec<f64> = grad.iter().map(|g| -g).collect();
            DenseSolver::default()
                .solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut dense_step, nv, 1))
                .unwrap();
            for (b, d) in step.iter().zip(&dense_step) {
                proptest::prop_assert!((b - d).abs() <= 1e-11 * (1.0 + d.abs()), "banded {b} vs dense {d}");
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_an_error_not_a_step() {
        let nv = 2;
        let hess = vec![1.0, 0.0, 2.0, 1.0]; // [[1, 2], [2, 1]]: eigenvalues 3 and −1.
        let mut banded = BandedSolver::default();
        banded.set_pattern(nv, &[1, 0], 1);
        let mut step = vec![1.0, 1.0];
        let rhs = MatMut::from_column_major_slice_mut(&mut step, nv, 1);
        assert!(banded.solve(&hess, nv, |d| d, rhs).is_err());
    }
}
