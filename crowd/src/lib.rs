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

/// A walker asking its crowd model for its next velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walker {
    /// Position, m.
    pub position: Vec2,
    /// Current velocity, m/s.
    pub velocity: Vec2,
    /// Radius, m.
    pub radius_m: f64,
    /// The velocity it would walk at alone (towards its goal at its preferred speed), m/s.
    pub preferred_velocity: Vec2,
    /// Its preferred speed, m/s (each model caps the speed at its `max_speed_factor` times it).
    pub preferred_speed_mps: f64,
}

/// A crowd model with its parameters: the one place that chooses between ORCA and the social
/// force model, for the simulator's people and for the robot driven like one.
#[derive(Clone, Copy, Debug)]
pub enum CrowdModel<'a> {
    /// ORCA.
    Orca(&'a OrcaParams),
    /// The social force model.
    Sfm(&'a SfmParams),
}

impl CrowdModel<'_> {
    /// The walker's next velocity among `neighbours` and the static `obstacle_points` over a
    /// step of `dt_s` (`scratch`: ORCA's reused buffers).
    pub fn velocity(
        &self,
        walker: &Walker,
        neighbours: &[Neighbour],
        obstacle_points: &[Vec2],
        dt_s: f64,
        scratch: &mut OrcaScratch,
    ) -> Vec2 {
        let w = walker;
        match self {
            CrowdModel::Orca(p) => orca::orca_velocity(
                p,
                w.position,
                w.velocity,
                w.radius_m,
                w.preferred_velocity,
                w.preferred_speed_mps * p.max_speed_factor,
                neighbours,
                obstacle_points,
                dt_s,
                scratch,
            ),
            CrowdModel::Sfm(p) => p.step_velocity(
                w.position,
                w.velocity,
                w.preferred_velocity,
                w.preferred_speed_mps,
                neighbours,
                obstacle_points,
                dt_s,
            ),
        }
    }
}
