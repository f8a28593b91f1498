//! Analytic derivatives of every TEB term with respect to the variables it reads, as
//! teb_local_planner's edges have them: what the optimiser's Gauss–Newton model is built from,
//! in place of central differences (which evaluate each term twice per variable, forecast
//! readings and square roots included: about a fifth of a cycle at 20 people, `socnav bench
//! --planners`).
//!
//! Each derivative is that of the residual as [`Scene::eval`] computes it, piece by piece:
//! a hinge `max(0, x)` contributes `x`'s derivative where it is active (the optimiser skips
//! inactive hinge terms), `|x|` its sign times `x`'s, a `max(dt, 1e-3)` floor nothing while
//! it holds, `normalize_angle` 1 (away from its wrap), and a closest approach between two
//! moving discs the derivative of the distance at the closest instant (the envelope theorem:
//! moving the instant changes the distance only to second order, and at a clamped end not at
//! all). A forecast moves along its segments, so a person's position has the slope of the
//! segment the time falls in ([`Forecast::velocity_at_time`]). The tests compare every term
//! with central differences.
//!
//! [`Forecast::velocity_at_time`]: socnav_core::Forecast::velocity_at_time

use socnav_core::{Pose2, Vec2};

use super::{closest_apart, segment_direction, segment_velocity, Scene, Term};
use crate::band::Band;
use crate::variables::{dt_var, pose_var};

/// The derivatives of a term's two residuals (the second zero for a one-residual term).
type Pair = [f64; 2];

/// Where a term's derivatives go: `(variable, derivative)` for each variable it reads with a
/// non-zero derivative, fixed poses left out.
struct Out<'a> {
    n: usize,
    jac: &'a mut Vec<(usize, Pair)>,
}

impl Out<'_> {
    fn var(&mut self, var: usize, d: Pair) {
        if d[0] != 0.0 || d[1] != 0.0 {
            self.jac.push((var, d));
        }
    }

    /// Pose `i`'s (x, y, θ) derivatives, if the pose is free.
    fn pose(&mut self, i: usize, d: [Pair; 3]) {
        for (c, d) in d.into_iter().enumerate() {
            if let Some(var) = pose_var(self.n, i, c) {
                self.var(var, d);
            }
        }
    }

    fn dt(&mut self, k: usize, d: Pair) {
        let var = dt_var(self.n, k);
        self.var(var, d);
    }
}

/// The derivatives of a segment's speed `v` and turn rate `w` ([`segment_velocity`]).
#[derive(Clone, Copy, Default)]
struct SegmentDerivatives {
    /// ∂v/∂(x, y, θ) of the start pose and of the end pose, and ∂v/∂ΔT.
    v_start: [f64; 3],
    v_end: [f64; 3],
    v_dt: f64,
    /// The same of w.
    w_start: [f64; 3],
    w_end: [f64; 3],
    w_dt: f64,
}

/// [`segment_velocity`] and its derivatives: `v = dir·|Δp| / max(ΔT, 1e-3)` (the direction
/// sign constant between its flips), `w = normalize(θ_end − θ_start) / max(ΔT, 1e-3)`.
fn segment_velocity_derivatives(
    a: Pose2,
    b: Pose2,
    dt: f64,
    holonomic: bool,
) -> (f64, f64, SegmentDerivatives) {
    let (v, w) = segment_velocity(a, b, dt, holonomic);
    let (d, dir) = segment_direction(a, b, holonomic);
    let len = d.norm();
    let t = dt.max(1e-3);
    let floor_holds = dt > 1e-3;
    let u = if len > 0.0 { d / len } else { Vec2::ZERO };
    let dv_dp = u * (dir / t);
    let out = SegmentDerivatives {
        v_start: [-dv_dp.x, -dv_dp.y, 0.0],
        v_end: [dv_dp.x, dv_dp.y, 0.0],
        v_dt: if floor_holds { -v / t } else { 0.0 },
        w_start: [0.0, 0.0, -1.0 / t],
        w_end: [0.0, 0.0, 1.0 / t],
        w_dt: if floor_holds { -w / t } else { 0.0 },
    };
    (v, w, out)
}

/// The derivative factor of `weight · max(0, |x| − limit)` with respect to `x`: zero while
/// the hinge is inactive.
fn abs_hinge_slope(weight: f64, x: f64, limit: f64) -> f64 {
    if x.abs() - limit > 0.0 {
        weight * x.signum()
    } else {
        0.0
    }
}

fn scaled(d: [f64; 3], s: f64) -> [f64; 3] {
    [d[0] * s, d[1] * s, d[2] * s]
}

fn pairs(d0: [f64; 3], d1: [f64; 3]) -> [Pair; 3] {
    [[d0[0], d1[0]], [d0[1], d1[1]], [d0[2], d1[2]]]
}

impl Scene<'_> {
    /// Appends to `jac` the derivatives of term `t`'s residuals on band `b`: for each variable
    /// the term reads (in [`Scene::terms`]'s order) whose derivative is not zero.
    pub(super) fn jacobian(&self, t: &Term, b: &Band, jac: &mut Vec<(usize, Pair)>) {
        let p = self.p;
        let n = b.poses.len();
        let mut out = Out { n, jac };
        match *t {
            Term::Via(i) => {
                let w = p.weight_viapoint.sqrt();
                out.pose(i, [[w, 0.0], [0.0, w], [0.0, 0.0]]);
            }
            Term::Obstacle(i) => {
                let (d, gradient) = self.field.interpolated_distance_and_gradient(b.poses[i].position);
                if p.min_obstacle_dist - (d - self.radius_m) > 0.0 {
                    let g = gradient * -p.weight_obstacle.sqrt();
                    out.pose(i, [[g.x, 0.0], [g.y, 0.0], [0.0, 0.0]]);
                }
            }
            Term::ObstacleBetween(k) => {
                let mid = b.poses[k].position.lerp(b.poses[k + 1].position, 0.5);
                let (d, gradient) = self.field.interpolated_distance_and_gradient(mid);
                if p.min_obstacle_dist - (d - self.radius_m) > 0.0 {
                    let g = gradient * (-0.5 * p.weight_obstacle.sqrt());
                    out.pose(k, [[g.x, 0.0], [g.y, 0.0], [0.0, 0.0]]);
                    out.pose(k + 1, [[g.x, 0.0], [g.y, 0.0], [0.0, 0.0]]);
                }
            }
            Term::Pedestrian(k, j, start_s) => self.pedestrian_jacobian(k, j, start_s, b, &mut out),
            Term::Velocity(k) => {
                let (v, w, s) =
                    segment_velocity_derivatives(b.poses[k], b.poses[k + 1], b.dts[k], self.holonomic);
                let wv = p.weight_max_vel_x.sqrt();
                let forward = if v - p.max_vel_x > 0.0 { 1.0 } else { 0.0 };
                let backward = if -v - p.max_vel_x_backwards > 0.0 { 1.0 } else { 0.0 };
                let sv = wv * (forward - backward);
                let sw = abs_hinge_slope(p.weight_max_vel_theta.sqrt(), w, p.max_vel_theta);
                out.pose(k, pairs(scaled(s.v_start, sv), scaled(s.w_start, sw)));
                out.pose(k + 1, pairs(scaled(s.v_end, sv), scaled(s.w_end, sw)));
                out.dt(k, [s.v_dt * sv, s.w_dt * sw]);
            }
            Term::Acceleration(k) => {
                let (v0, w0, s0) =
                    segment_velocity_derivatives(b.poses[k], b.poses[k + 1], b.dts[k], self.holonomic);
                let (v1, w1, s1) = segment_velocity_derivatives(
                    b.poses[k + 1],
                    b.poses[k + 2],
                    b.dts[k + 1],
                    self.holonomic,
                );
                let sum = b.dts[k] + b.dts[k + 1];
                let dt = 0.5 * sum.max(1e-3);
                let ddt = if sum > 1e-3 { 0.5 } else { 0.0 };
                let (acc, alpha) = ((v1 - v0) / dt, (w1 - w0) / dt);
                let sa = abs_hinge_slope(p.weight_acc_lim_x.sqrt(), acc, p.acc_lim_x) / dt;
                let sw = abs_hinge_slope(p.weight_acc_lim_theta.sqrt(), alpha, p.acc_lim_theta) / dt;
                // ∂(Δv/T) = (∂v1 − ∂v0)/T − (Δv/T)·∂T/T: the 1/T is in sa and sw.
                out.pose(k, pairs(scaled(s0.v_start, -sa), scaled(s0.w_start, -sw)));
                let middle =
                    |a: [f64; 3], b: [f64; 3], s: f64| scaled([a[0] - b[0], a[1] - b[1], a[2] - b[2]], s);
                out.pose(k + 1, pairs(middle(s1.v_start, s0.v_end, sa), middle(s1.w_start, s0.w_end, sw)));
                out.pose(k + 2, pairs(scaled(s1.v_end, sa), scaled(s1.w_end, sw)));
                out.dt(k, [(-s0.v_dt - acc * ddt) * sa, (-s0.w_dt - alpha * ddt) * sw]);
                out.dt(k + 1, [(s1.v_dt - acc * ddt) * sa, (s1.w_dt - alpha * ddt) * sw]);
            }
            Term::StartAcceleration => {
                let (v, w, s) =
                    segment_velocity_derivatives(b.poses[0], b.poses[1], b.dts[0], self.holonomic);
                let dt = b.dts[0].max(1e-3);
                let ddt = if b.dts[0] > 1e-3 { 1.0 } else { 0.0 };
                let (acc, alpha) = ((v - self.start_velocity.0) / dt, (w - self.start_velocity.1) / dt);
                let sa = abs_hinge_slope(p.weight_acc_lim_x.sqrt(), acc, p.acc_lim_x) / dt;
                let sw = abs_hinge_slope(p.weight_acc_lim_theta.sqrt(), alpha, p.acc_lim_theta) / dt;
                out.pose(1, pairs(scaled(s.v_end, sa), scaled(s.w_end, sw)));
                out.dt(0, [(s.v_dt - acc * ddt) * sa, (s.w_dt - alpha * ddt) * sw]);
            }
            Term::Kinematics(k) => {
                let (a, c) = (b.poses[k], b.poses[k + 1]);
                let d = c.position - a.position;
                let (sa, ca) = a.theta_rad.sin_cos();
                let (sc, cc) = c.theta_rad.sin_cos();
                let wn = p.weight_kinematics_nh.sqrt();
                // nh = (cos θa + cos θc)·Δy − (sin θa + sin θc)·Δx.
                let (nx, ny) = (-(sa + sc) * wn, (ca + cc) * wn);
                let nth_a = (-sa * d.y - ca * d.x) * wn;
                let nth_c = (-sc * d.y - cc * d.x) * wn;
                // The forward drive: 10·w·max(0, −Δp·h_a).
                let heading = a.heading();
                let wf = if -d.dot(heading) > 0.0 {
                    -10.0 * p.weight_kinematics_forward_drive.sqrt()
                } else {
                    0.0
                };
                let fth_a = wf * d.dot(Vec2::new(-heading.y, heading.x));
                out.pose(k, [[-nx, -wf * heading.x], [-ny, -wf * heading.y], [nth_a, fth_a]]);
                out.pose(k + 1, [[nx, wf * heading.x], [ny, wf * heading.y], [nth_c, 0.0]]);
            }
            Term::Time(k) => out.dt(k, [p.weight_optimaltime.sqrt(), 0.0]),
        }
    }

    /// The pedestrian term's derivatives: through the band's two poses (the closest point's
    /// direction, shared in the ratio of the closest instant), the person's two positions,
    /// and so the segment's start time (every earlier interval alike) and its interval.
    fn pedestrian_jacobian(&self, k: usize, j: usize, start_s: Option<f64>, b: &Band, out: &mut Out<'_>) {
        let p = self.p;
        let a = &self.forecast.agents[j];
        let t0 = start_s.unwrap_or_else(|| b.time_of(k));
        let t1 = t0 + b.dts[k];
        let q0 = self.forecast.at_time(j, self.now_s, t0).position;
        let q1 = self.forecast.at_time(j, self.now_s, t1).position;
        let (s, apart) = closest_apart(b.poses[k].position, b.poses[k + 1].position, q0, q1);
        let closest = apart.norm();
        let gap = closest - self.radius_m - a.radius_m;
        if p.dynamic_obstacle_dist - gap <= 0.0 || closest <= 0.0 {
            return;
        }
        // r = w·(dist − gap): ∂r = −w·∂closest, ∂closest = u·∂(apart at the closest instant).
        let u = apart / closest * -p.weight_dynamic_obstacle.sqrt();
        let (start, end) = (u * (1.0 - s), u * s);
        out.pose(k, [[start.x, 0.0], [start.y, 0.0], [0.0, 0.0]]);
        out.pose(k + 1, [[end.x, 0.0], [end.y, 0.0], [0.0, 0.0]]);
        let v1 = self.forecast.velocity_at_time(j, self.now_s, t1);
        // The person's positions enter with the opposite sign of the robot's.
        let d_t1 = -end.dot(v1);
        // The intervals before the segment move its start, unless that is fixed: one and the
        // same derivative, listed once, by the first (`super::shared_start`).
        if start_s.is_none() && k > 0 {
            let v0 = self.forecast.velocity_at_time(j, self.now_s, t0);
            out.dt(0, [-start.dot(v0) + d_t1, 0.0]);
        }
        out.dt(k, [d_t1, 0.0]);
    }
}

#[cfg(test)]
mod tests;
