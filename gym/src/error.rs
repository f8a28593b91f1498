//! [`GymError`]: why an environment could not be made or stepped.

use socnav_core::ConfigError;
use socnav_sim::world::SpawnError;

/// Anything an environment refuses.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GymError {
    /// A pipeline or scenario file is wrong.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The scenario could not be sampled for this seed.
    #[error(transparent)]
    Spawn(#[from] SpawnError),
    /// An option of the environment has a value it does not know.
    #[error("{option} = {value:?}: expected one of {expected}")]
    Option {
        /// The option.
        option: &'static str,
        /// What was given.
        value: String,
        /// What it may be.
        expected: &'static str,
    },
    /// Options that do not go together.
    #[error("{0}")]
    Combination(String),
    /// An action of the wrong shape or with a non-finite value.
    #[error("action {0}")]
    Action(String),
    /// `step` before `reset`, or after the episode ended.
    #[error("{0}")]
    State(&'static str),
    /// Drawing the picture failed.
    #[error(transparent)]
    Picture(#[from] socnav_sim::picture::PictureError),
}
