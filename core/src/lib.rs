//! socnav core: everything a pipeline and a plugin author share.
//!
//! - [`geometry`]: SI-unit 2-D geometry on nalgebra (right-handed world frame, radians).
//! - [`messages`]: the plain-data, fixed-capacity messages that flow between stages. They are
//!   `#[repr(C)]` and `Copy` so the same bytes can cross a thread, a process or a C ABI.
//! - [`stage`]: the four stage traits (perception, forecaster, social planner, kinematic planner).
//! - [`kind`]: the stage kinds described once ([`kind::Kind`], [`kind::StageOf`], the tick's
//!   [`kind::Board`]), so the executor, registry, ABI and transport have one generic path.
//! - [`privileged`]: what only a simulation can give a stage (the true world, rolled forward).
//! - [`registry`]: named plugin factories.
//! - [`config`]: TOML documents whose errors name file, line and key, and the pipeline file.
//! - [`abi`]: the versioned C ABI for plugin libraries and the [`export_plugin!`] macro.
//! - [`executor`]: runs one pipeline tick by tick, timing each stage and containing faults.
#![warn(missing_docs)]

pub mod abi;
pub mod config;
pub mod executor;
pub mod geometry;
pub mod kind;
pub mod messages;
pub mod panic_log;
pub mod privileged;
pub mod registry;
pub mod stage;
pub mod stage_error;

pub use config::{ConfigError, PipelineConfig, StageConfig};
pub use executor::{Executor, FaultKind, StageFault, TickReport};
pub use geometry::{normalize_angle, Pose2, Vec2};
pub use kind::{Board, StageOf};
pub use messages::*;
pub use privileged::{ForkSlot, Simulation, SimulationFork};
pub use registry::{LibraryLoader, PluginInfo, Registry};
pub use stage::{
    Forecaster, KinematicInput, KinematicPlanner, Perception, SocialInput, SocialPlanner, StageError,
    StageKind,
};
