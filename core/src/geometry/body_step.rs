//! [`BodyStep`]: one step of a constant body velocity and turn rate along its arc, and
//! [`integrate_body_velocity`], defined by it.

use super::{normalize_angle, Pose2, Vec2};

/// One step of a constant body velocity and turn rate, its arc computed once: a roll-out that
/// steps a pose many times with the same velocity and step (DWA's) takes the arc's sine and
/// cosine once instead of at every step. `BodyStep::new(v, ω, dt).apply(pose)` is bit for bit
/// [`integrate_body_velocity`]`(pose, v, ω, dt)`, which is defined by it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyStep {
    /// The displacement over the step in the frame of its start pose, m.
    local: Vec2,
    /// The turn over the step, rad.
    dth: f64,
}

impl BodyStep {
    /// The step of `body_velocity` (in the body frame) and `omega_rad_s` over `dt_s`.
    pub fn new(body_velocity: Vec2, omega_rad_s: f64, dt_s: f64) -> Self {
        let dth = omega_rad_s * dt_s;
        // Displacement in the start frame of a body moving at constant (vx, vy, w):
        // ∫ R(w t) v dt = [sin(dth)/w, (cos(dth)-1)/w; (1-cos(dth))/w, sin(dth)/w] v.
        let (a, b) = if dth.abs() < 1e-9 {
            (dt_s, 0.0)
        } else {
            (dth.sin() / omega_rad_s, (1.0 - dth.cos()) / omega_rad_s)
        };
        let local =
            Vec2::new(a * body_velocity.x - b * body_velocity.y, b * body_velocity.x + a * body_velocity.y);
        Self { local, dth }
    }

    /// `pose` after the step.
    pub fn apply(self, pose: Pose2) -> Pose2 {
        let th = pose.theta_rad;
        let d = self.local.rotated(th);
        Pose2 { position: pose.position + d, theta_rad: normalize_angle(th + self.dth) }
    }
}

/// Integrates a constant body velocity and turn rate for `dt_s`, exactly (along the arc).
pub fn integrate_body_velocity(pose: Pose2, body_velocity: Vec2, omega_rad_s: f64, dt_s: f64) -> Pose2 {
    BodyStep::new(body_velocity, omega_rad_s, dt_s).apply(pose)
}
