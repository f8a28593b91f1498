//! The Levenberg–Marquardt normal equations `(JᵀJ + damping) δ = −Jᵀr`, accumulated as a band
//! ([`BandedMatrix`], `banded_matrix.rs`) and solved by a banded Cholesky (`banded.rs`).
//!
//! Every term reads at most three consecutive poses and the times between them, so in the
//! order that puts each time beside its poses ([`crate::variables::band_position`]) the
//! matrix is banded: by the intervals when the pedestrian terms' start times are fixed for an
//! outer iteration (`fix_pedestrian_times`), and by the cumulative times otherwise, since a
//! pedestrian term on segment `k` reads the intervals before it only through their sum. The
//! default's step by the intervals is solved by the cumulative times with the intervals'
//! damping carried over (`optimizer/levenberg_marquardt.rs`). Until 2026-12-25 that step was
//! solved dense by faer's Cholesky (sparse above 160 variables): `nv³` work where the banded
//! factor is `nv·w²`. The dense solve (`dense.rs`) stays as the tests' reference.

mod banded;
mod banded_matrix;
#[cfg(test)]
pub(crate) mod dense;

pub use banded::BandedSolver as NormalSolver;
pub use banded_matrix::{Accumulate, BandedMatrix};

/// The matrix was not numerically positive definite (the caller raises λ).
#[derive(Debug)]
pub struct NotPositiveDefinite;

#[cfg(test)]
pub(super) mod tests {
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
}
