//! socnav-crowd: the crowd models, one idea in one crate. What a walker (a simulated person,
//! or a robot driven like one) does given where it wants to go and who is around it:
//!
//! - [`orca`]: Optimal Reciprocal Collision Avoidance (van den Berg et al. 2011), a faithful
//!   port of RVO2, over the 2-D and 3-D linear programs of [`linear_program`];
//! - [`sfm`]: the Helbing–Molnár social force model.
//!
//! Both read the others as [`Neighbour`]s and static obstacles as nearby points. The simulator
//! (`socnav-sim`) moves its pedestrians with them; `socnav-planner-crowd` drives the robot
//! with them (the ORCA-robot and SFM-robot baselines), without depending on the simulator.
#![warn(missing_docs)]

pub mod linear_program;
pub mod orca;
pub mod sfm;

pub use orca::{OrcaParams, OrcaScratch};
pub use sfm::SfmParams;

use socnav_core::Vec2;

/// Another body a walker reacts to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// Position, m.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Radius, m.
    pub radius_m: f64,
}
