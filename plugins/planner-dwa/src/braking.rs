//! The robot braking to a stop after its trajectory: DWA checks people against it until
//! `ped_horizon_s` (Fox et al.'s admissibility, for moving people), on the times
//! [`braking_times`] spaces, at the points [`BrakingPath`] gives; the people grids, the roll-out
//! and the intrusion bound all read them from here.

use socnav_core::{Pose2, Vec2};

use crate::params::DwaParams;

/// The braking checks after a trajectory that ran `steps` of `dt` (as `Scene::score` spaces
/// them): the end time, the time after it to cover, and how many checks.
pub fn braking_times(p: &DwaParams, simulated: usize, dt: f64) -> (f64, f64, usize) {
    let end_time = simulated as f64 * dt;
    let extra = p.ped_horizon_s - end_time;
    let extra_steps = if extra > 0.0 { (extra / 0.1).ceil().max(1.0) as usize } else { 0 };
    (end_time, extra, extra_steps)
}

/// A robot braking straight on at `acc_lim_x` to a stop from the end of its trajectory, as
/// `Scene::score` checks people against it after `sim_time` (and its bound likewise).
pub(crate) struct BrakingPath {
    from: Vec2,
    speed_mps: f64,
    direction: Vec2,
}

impl BrakingPath {
    /// Braking from `end`, moving at `body` (the robot's frame).
    pub(crate) fn new(end: Pose2, body: Vec2) -> Self {
        let v_world = body.rotated(end.theta_rad);
        Self { from: end.position, speed_mps: v_world.norm(), direction: v_world.normalized_or_zero() }
    }

    /// Where the robot is `tau_s` after it began to brake, and how far it braked, m.
    pub(crate) fn at(&self, p: &DwaParams, tau_s: f64) -> (Vec2, f64) {
        let t_stop = self.speed_mps / p.acc_lim_x;
        let tb = tau_s.min(t_stop);
        let travelled_m = self.speed_mps * tb - 0.5 * p.acc_lim_x * tb * tb;
        (self.from + self.direction * travelled_m, travelled_m)
    }
}
