//! [`Frame`]: the world at one simulation step as a recording stores it — the robot, every
//! person present, the command and any fault — which the scoring rules and the metrics read.

use serde::{Deserialize, Serialize};

/// The robot in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotFrame {
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
    /// World velocity x, m/s.
    pub vx: f64,
    /// World velocity y, m/s.
    pub vy: f64,
    /// Turn rate, rad/s.
    pub omega: f64,
}

/// One pedestrian in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PedestrianFrame {
    /// Identity.
    pub id: u32,
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Whether the crowd model lets this person react to the robot now (see
    /// [`crate::pedestrians::Crowd::sees_robot`]); absent in a file (and left out when
    /// writing): true.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub sees_robot: bool,
}

#[cfg(test)]
impl PedestrianFrame {
    /// Someone standing at (x, y), 0.3 m in radius, who sees the robot (the tests' fixture).
    pub(crate) fn standing(id: u32, x: f64, y: f64) -> Self {
        PedestrianFrame { id, x, y, vx: 0.0, vy: 0.0, radius_m: 0.3, sees_robot: true }
    }
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// The state after one simulation step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Robot state.
    pub robot: RobotFrame,
    /// The command being applied (vx, vy, ω).
    pub cmd: [f64; 3],
    /// Pedestrians in the scene.
    pub pedestrians: Vec<PedestrianFrame>,
    /// A stage fault reported at this step, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
    /// What the pipeline's stages produced when it ticked at this frame's time, when the
    /// episode was run with [`crate::episode::RecordDetail::Stages`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stages: Option<Box<crate::stage_frame::StageFrame>>,
}
