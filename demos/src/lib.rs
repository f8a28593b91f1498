//! Demonstrations for learning social planners, written in the format `training/` reads.
//!
//! - [`synthetic`]: the CNP paper's bars task (A* + smoothing spline on a 30 × 30 grid).
//! - [`social`]: ETH/UCY walkers, each in turn the "robot": its path over the next 4.8 s in its
//!   own frame, and the people around it (now and forecast) in the planner's image.
//! - [`expert`]: the privileged expert driving the robot in the simulator, over every scenario
//!   family of a suite, one family held out.
//!
//! [`store`] writes a folder with `manifest.json` and raw little-endian arrays; [`spec`] reads
//! the TOML that `socnav demos SPEC --out DIR` takes.
#![warn(missing_docs)]

pub mod expert;
mod generate;
pub mod picture;
pub mod randomise;
pub mod smoothing;
pub mod social;
pub mod spec;
pub mod store;
pub mod synthetic;

pub use generate::{generate, Counts, DemoError};
pub use spec::DemoSpec;
