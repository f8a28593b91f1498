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
