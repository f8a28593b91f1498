//! [`RobotState`]: what the robot knows about itself at one instant.

use super::{CheckMessage, MessageFault};
use crate::geometry::{Pose2, Vec2};

/// Which velocity commands the robot's base can follow.
#[repr(u32)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kinematics {
    /// Differential drive: forward speed and turn rate only.
    #[default]
    Unicycle = 0,
    /// Omnidirectional: forward, lateral speed and turn rate.
    Holonomic = 1,
}

/// What the robot's base can do: the limits every planner plans within. The base states them
/// (the simulator from the scenario's `[robot]`, a robot's driver from its configuration); a
/// pipeline's planner parameters may only narrow them. A limit not stated is `+∞`
/// ([`Self::UNSTATED`]): then the planner's own parameter alone applies.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BaseLimits {
    /// Largest forward speed, m/s.
    pub max_speed_mps: f64,
    /// Largest reverse speed (≥ 0), m/s.
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_omega_rad_s: f64,
    /// Largest linear acceleration, m/s².
    pub max_accel_mps2: f64,
    /// Largest angular acceleration, rad/s².
    pub max_alpha_rad_s2: f64,
}

impl BaseLimits {
    /// No limit stated.
    pub const UNSTATED: Self = Self {
        max_speed_mps: f64::INFINITY,
        max_reverse_mps: f64::INFINITY,
        max_omega_rad_s: f64::INFINITY,
        max_accel_mps2: f64::INFINITY,
        max_alpha_rad_s2: f64::INFINITY,
    };

    /// The first limit that is NaN or negative (+∞ is a limit not stated), with its value.
    fn first_invalid(&self) -> Option<(&'static str, f64)> {
        [
            ("robot.limits.max_speed_mps", self.max_speed_mps),
            ("robot.limits.max_reverse_mps", self.max_reverse_mps),
            ("robot.limits.max_omega_rad_s", self.max_omega_rad_s),
            ("robot.limits.max_accel_mps2", self.max_accel_mps2),
            ("robot.limits.max_alpha_rad_s2", self.max_alpha_rad_s2),
        ]
        .into_iter()
        .find(|(_, v)| v.is_nan() || *v < 0.0)
    }
}

impl BaseLimits {
    /// `Err` naming the first of a planner's limits, narrowed to the base's, that is still
    /// `+∞`: left to a base that states no such limit.
    pub fn require_stated(narrowed: &[(&str, f64)]) -> Result<(), crate::StageError> {
        match narrowed.iter().find(|(_, v)| !v.is_finite()) {
            Some((key, _)) => Err(crate::StageError::InvalidInput(format!(
                "`{key}` is left to the base, and the robot states no such limit (RobotState::limits)"
            ))),
            None => Ok(()),
        }
    }
}

impl Default for BaseLimits {
    fn default() -> Self {
        Self::UNSTATED
    }
}

/// The robot's state, goal and footprint at `time_s`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotState {
    /// Simulation or wall time of this state, seconds since the episode start.
    pub time_s: f64,
    /// Pose in the world frame.
    pub pose: Pose2,
    /// Linear velocity in the world frame, m/s.
    pub velocity: Vec2,
    /// Turn rate, rad/s (counter-clockwise positive).
    pub omega_rad_s: f64,
    /// Navigation goal in the world frame.
    pub goal: Vec2,
    /// Radius of the circular footprint, m.
    pub radius_m: f64,
    /// Base kinematics.
    pub kinematics: Kinematics,
    /// What the base can do.
    pub limits: BaseLimits,
}

impl RobotState {
    /// Speed along the heading (negative when reversing), m/s.
    pub fn forward_speed_mps(&self) -> f64 {
        self.velocity.dot(self.pose.heading())
    }

    /// Straight-line distance to the goal, m.
    pub fn distance_to_goal_m(&self) -> f64 {
        self.pose.position.distance(self.goal)
    }
}

impl CheckMessage for RobotState {
    fn check(&self) -> Result<(), MessageFault> {
        let field = if !self.time_s.is_finite() {
            "robot.time_s"
        } else if !self.pose.is_finite() {
            "robot.pose"
        } else if !self.velocity.is_finite() || !self.omega_rad_s.is_finite() {
            "robot.velocity"
        } else if !self.goal.is_finite() {
            "robot.goal"
        } else if !self.radius_m.is_finite() {
            "robot.radius_m"
        } else if let Some((field, value)) = self.limits.first_invalid() {
            return Err(MessageFault::OutOfRange { field, value, expected: "≥ 0 (+∞: not stated)" });
        } else {
            return Ok(());
        };
        Err(MessageFault::NonFinite(field))
    }
}
