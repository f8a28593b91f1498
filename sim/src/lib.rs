//! socnav-sim: a deterministic 2-D crowd simulator for evaluating navigation pipelines.
//!
//! - [`scenario`]: scenario files (map, robot, pedestrians, lidar) and seeded sampling.
//! - [`map`]: static obstacles (segments, convex polygons, circles) on parry2d, and rasters.
//! - [`robot`]: unicycle or holonomic base with velocity and acceleration limits.
//! - [`pedestrians`]: Social Force Model and ORCA crowds.
//! - [`lidar`]: a 360° planar lidar by ray casting.
//! - [`world`]: the simulation state and its step; builds each tick's [`Observation`].
//! - [`fork`]: privileged access — a copy of the world a stage may roll forward.
//! - [`suite`]: scenario suites (the families an evaluation runs).
//! - [`episode`]: runs a pipeline [`Executor`] on a scenario and records the episode.
//! - [`stage_frame`]: the stages' outputs at a tick (forecast, plan, scan), kept for viewers.
//! - [`stepper`]: one episode advanced a step at a time by any driver (a pipeline, an agent).
//! - [`frame`]: the world at one step as recorded; [`scoring`]: how contacts are detected.
//! - [`recording`], [`metrics`], [`picture`], [`replay`]: episode files, the metrics, a
//!   top-down picture and an animated replay.
//!
//! Same scenario + same seed + same pipeline = the same episode, bit for bit.
//!
//! [`Observation`]: socnav_core::Observation
//! [`Executor`]: socnav_core::Executor
#![warn(missing_docs)]

pub mod episode;
pub mod fork;
pub mod frame;
pub mod lidar;
pub mod map;
pub mod metrics;
pub mod pedestrians;
pub mod picture;
pub mod recording;
pub mod replay;
pub mod robot;
pub mod scenario;
pub mod scoring;
pub mod spawn;
pub mod stage_frame;
pub mod stepper;
pub mod suite;
pub mod world;

pub use episode::{
    run_episode, run_episode_recorded, run_episode_with, EpisodeOptions, EpisodeOutcome, RecordDetail,
};
pub use metrics::EpisodeMetrics;
pub use recording::{Frame, Recording};
pub use scenario::Scenario;
pub use socnav_core::executor::Controller;
pub use stepper::{EpisodeStepper, StepReport};
pub use world::World;
