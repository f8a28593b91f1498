//! Readers for recorded pedestrian trajectories and the windows their benchmarks score on.
//!
//! [`eth_ucy`] reads the ETH/UCY 4-column files with the Social-GAN protocol (8 observed, 12
//! predicted frames, leave-one-scene-out) and scores predictors with ADE/FDE. The Python trainer
//! (`training/socnav_training/eth_ucy.py`) implements the same rules; both are tested on the same
//! hand-made file.
#![warn(missing_docs)]

mod baselines;
pub mod eth_ucy;
mod scoring;

pub use baselines::{damped_constant_velocity, fit_damping, LinearSigma};
pub use eth_ucy::{EthUcyError, Recording, Window, WindowSet, OBS_LEN, PRED_LEN, SCENES, STEP_S};
pub use scoring::{constant_velocity, DisplacementErrors, CALIBRATED_1SIGMA, CALIBRATED_2SIGMA};
