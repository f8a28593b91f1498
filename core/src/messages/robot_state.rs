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
        } else {
            return Ok(());
        };
        Err(MessageFault::NonFinite(field))
    }
}
