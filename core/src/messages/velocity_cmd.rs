//! [`VelocityCmd`]: what the kinematic planner asks the base to do.

use super::check::all_finite;
use super::{CheckMessage, MessageFault};

/// A body-frame velocity command (ROS `Twist` in the plane).
///
/// A unicycle base uses `vx_mps` and `omega_rad_s` and ignores `vy_mps`; a holonomic base uses
/// all three.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityCmd {
    /// Forward speed along the robot's heading, m/s.
    pub vx_mps: f64,
    /// Lateral speed to the robot's left, m/s (holonomic bases only).
    pub vy_mps: f64,
    /// Turn rate, rad/s, counter-clockwise positive.
    pub omega_rad_s: f64,
}

impl VelocityCmd {
    /// The stop command.
    pub const ZERO: VelocityCmd = VelocityCmd { vx_mps: 0.0, vy_mps: 0.0, omega_rad_s: 0.0 };

    /// A unicycle command: forward speed `v` and turn rate `omega`.
    pub const fn unicycle(v_mps: f64, omega_rad_s: f64) -> Self {
        Self { vx_mps: v_mps, vy_mps: 0.0, omega_rad_s }
    }
}

impl CheckMessage for VelocityCmd {
    fn check(&self) -> Result<(), MessageFault> {
        all_finite("cmd", &[self.vx_mps, self.vy_mps, self.omega_rad_s])
    }
}
