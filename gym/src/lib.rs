//! socnav-gym: a socnav scenario as a reinforcement-learning environment, in Rust; the Python
//! package `socnav` (`python/`) wraps it as a `gymnasium.Env`.
//!
//! - [`spec`]: what an environment is made of: scenario, optional pipeline, which stage the
//!   agent replaces, the observation and the reward.
//! - [`action`]: the action space from the scenario's base, and an action as a velocity
//!   command or as a plan for the pipeline's kinematic planner.
//! - [`observation`]: the observation layouts (`tracks`, `crowdnav`, `image`, `scan`).
//! - [`reward`]: CrowdNav's reward and a social one built from socnav's metrics.
//! - [`env`]: [`GymEnv`], one environment: reset, step, render.
//! - [`vec_env`]: [`VecGymEnv`], n environments stepped on all cores in one call.
//!
//! An environment steps the same [`socnav_sim::EpisodeStepper`] as `socnav run`: the same
//! seed gives the same episode, and the recording it keeps scores with the same metrics.
#![warn(missing_docs)]

pub mod action;
pub mod env;
pub mod error;
pub mod observation;
pub mod reward;
pub mod spec;
pub mod vec_env;

pub use env::{GymEnv, StepResult};
pub use error::GymError;
pub use spec::{AgentRole, EnvSpec, ObservationKind, RewardKind};
pub use vec_env::VecGymEnv;
