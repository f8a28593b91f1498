//! `[robot]`: the robot's start, goal, footprint and base limits.

use serde::{Deserialize, Serialize};
use socnav_core::{ConfigError, Kinematics};

use super::checks::Checks;

/// `[robot]`: start, goal, footprint and base limits.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Start position, m.
    pub start: [f64; 2],
    /// Goal position, m.
    pub goal: [f64; 2],
    /// Half-width of the uniform jitter added to the start per seed, m.
    #[serde(default)]
    pub start_jitter_m: f64,
    /// Half-width of the uniform jitter added to the goal per seed, m.
    #[serde(default)]
    pub goal_jitter_m: f64,
    /// Initial heading; by default the robot faces its goal, rad.
    #[serde(default)]
    pub start_yaw_rad: Option<f64>,
    /// Footprint radius, m.
    #[serde(default = "d_radius")]
    pub radius_m: f64,
    /// Base kinematics.
    #[serde(default)]
    pub kinematics: Kinematics,
    /// Largest forward speed, m/s.
    #[serde(default = "d_speed")]
    pub max_speed_mps: f64,
    /// Largest reverse speed (≥ 0), m/s.
    #[serde(default)]
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    #[serde(default = "d_omega")]
    pub max_omega_rad_s: f64,
    /// Largest linear acceleration, m/s².
    #[serde(default = "d_accel")]
    pub max_accel_mps2: f64,
    /// Largest angular acceleration, rad/s².
    #[serde(default = "d_alpha")]
    pub max_alpha_rad_s2: f64,
    /// The goal counts as reached within this distance of the robot's centre, m.
    #[serde(default = "d_goal_tol")]
    pub goal_tolerance_m: f64,
}

impl RobotSpec {
    pub(crate) fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.positive_length("robot.radius_m", self.radius_m)?;
        c.positive("robot.max_speed_mps", self.max_speed_mps)?;
        c.positive("robot.max_omega_rad_s", self.max_omega_rad_s)?;
        c.positive("robot.max_accel_mps2", self.max_accel_mps2)?;
        c.positive("robot.max_alpha_rad_s2", self.max_alpha_rad_s2)?;
        c.positive("robot.goal_tolerance_m", self.goal_tolerance_m)?;
        c.non_negative("robot.max_reverse_mps", self.max_reverse_mps)?;
        c.length("robot.start_jitter_m", self.start_jitter_m)?;
        c.length("robot.goal_jitter_m", self.goal_jitter_m)?;
        c.point("robot.start", &self.start)?;
        c.point("robot.goal", &self.goal)
    }
}

fn d_radius() -> f64 {
    0.3
}
fn d_speed() -> f64 {
    1.0
}
fn d_omega() -> f64 {
    2.0
}
fn d_accel() -> f64 {
    1.5
}
fn d_alpha() -> f64 {
    4.0
}
fn d_goal_tol() -> f64 {
    0.3
}
