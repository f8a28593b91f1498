//! The TEB optimisation: weighted least-squares soft constraints over the band, solved by
//! Levenberg–Marquardt on the normal equations (`levenberg_marquardt.rs`; `normal_solver.rs`).
//! Every term touches at most three consecutive poses and their intervals, except the start
//! time of a segment, which the pedestrian terms read: by the intervals (the default) that
//! couples each segment with every interval before it, and the matrix is far from banded. By
//! the cumulative times (the time at each pose, `cumulative_times.rs`) every term reads
//! consecutive times, so the default's step is solved by them, damped as by the intervals
//! (the same step; `levenberg_marquardt.rs`). With `time_variables = "cumulative"` the steps
//! themselves are by the times; with `fix_pedestrian_times` (teb_local_planner's way: the
//! start times taken when an outer iteration builds its terms) the intervals' matrix is
//! banded as it is. Each is solved banded.
//!
//! Terms (residuals, each multiplied by √weight): via-points of the local plan; static
//! clearance `max(0, min_obstacle_dist − (d − r))` at each pose and each segment's midpoint,
//! `d` the distance field interpolated bilinearly (so it has a gradient); pedestrian
//! clearance `max(0, dynamic_obstacle_dist − (closest − r − r_j))`, `closest` the smallest
//! distance between the robot and person `j` while both move along segment `k` over its time
//! `[t_k, t_k + ΔT_k]` (continuous, so a long interval cannot step over someone); speed and
//! turn-rate limits; acceleration limits (from the robot's current velocity at the start);
//! non-holonomic kinematics `(cos θ_k + cos θ_{k+1})·Δy − (sin θ_k + sin θ_{k+1})·Δx`; forward
//! driving; and time optimality `ΔT_k`. The first pose (the robot) and the last (the local
//! goal) are fixed. Each term's derivatives are central differences over the few variables
//! it touches (`central_differences.rs`, the default) or analytic (`jacobian.rs`, faster; the
//! `derivatives` parameter chooses).

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::geometry::beyond_reach;
use socnav_core::{normalize_angle, Forecast, Pose2, Vec2};

use crate::band::Band;
use crate::normal_solver::{BandedMatrix, NormalSolver};
use crate::params::TebParams;
use crate::variables::{dt_var, pose_var};

mod band_cost;
mod central_differences;
mod cumulative_times;
mod forecast_box;
mod jacobian;
mod levenberg_marquardt;
#[cfg(test)]
mod test_scenes;

use band_cost::{is_far, Scratch};
pub use forecast_box::ForecastBox;

/// Everything the terms are evaluated against.
pub struct Scene<'a> {
    /// Parameters.
    pub p: &'a TebParams,
    /// Static clearance.
    pub field: &'a DistanceField,
    /// Pedestrians.
    pub forecast: &'a Forecast,
    /// The robot state's time, s: the band's times count from it.
    pub now_s: f64,
    /// Indices of the pedestrians worth considering.
    pub relevant: &'a [usize],
    /// Each pedestrian's [`ForecastBox`], by index (an index past the end: no box, so the
    /// term is always computed).
    pub boxes: &'a [ForecastBox],
    /// Robot radius, m.
    pub radius_m: f64,
    /// The robot's current forward speed and turn rate.
    pub start_velocity: (f64, f64),
    /// Via-points, one per interior pose (same fraction along the plan).
    pub via: &'a [Vec2],
    /// A holonomic base: no non-holonomic or forward-driving terms, speed limits on the
    /// speed in any direction.
    pub holonomic: bool,
}

/// The closest approach between a robot moving from `a0` to `a1` and a person moving from
/// `q0` to `q1` over the same interval (both at constant velocity): the instant, as a fraction
/// `s` of the interval, and the robot's offset from the person then, whose length is the
/// smallest distance. The band is checked continuously, so a long interval cannot step over a
/// person between two poses.
fn closest_apart(a0: Vec2, a1: Vec2, q0: Vec2, q1: Vec2) -> (f64, Vec2) {
    let r0 = a0 - q0;
    let dr = (a1 - a0) - (q1 - q0);
    let dd = dr.dot(dr);
    let s = if dd > 1e-12 { (-r0.dot(dr) / dd).clamp(0.0, 1.0) } else { 0.0 };
    (s, r0 + dr * s)
}

/// The heading a segment from `a` is driven by: `a`'s own for a base that has one (a
/// holonomic base's is never read).
fn travel_heading(a: Pose2, holonomic: bool) -> Vec2 {
    if holonomic {
        Vec2::ZERO
    } else {
        a.heading()
    }
}

/// A segment's displacement and its direction of travel along it (+1 forwards, −1 backwards
/// for a base that has a heading).
fn segment_direction(a: Pose2, b: Pose2, holonomic: bool) -> (Vec2, f64) {
    segment_direction_by(a, b, travel_heading(a, holonomic), holonomic)
}

/// [`segment_direction`] with `a`'s [`travel_heading`] given.
fn segment_direction_by(a: Pose2, b: Pose2, heading: Vec2, holonomic: bool) -> (Vec2, f64) {
    let d = b.position - a.position;
    (d, if holonomic || d.dot(heading) >= 0.0 { 1.0 } else { -1.0 })
}

fn segment_velocity(a: Pose2, b: Pose2, dt: f64, holonomic: bool) -> (f64, f64) {
    segment_velocity_by(a, b, dt, travel_heading(a, holonomic), holonomic)
}

/// [`segment_velocity`] with `a`'s [`travel_heading`] given.
fn segment_velocity_by(a: Pose2, b: Pose2, dt: f64, heading: Vec2, holonomic: bool) -> (f64, f64) {
    let (d, dir) = segment_direction_by(a, b, heading, holonomic);
    (dir * d.norm() / dt.max(1e-3), normalize_angle(b.theta_rad - a.theta_rad) / dt.max(1e-3))
}

/// The terms of a band and the variables each reads, flat, so that rebuilding them for
/// another band reuses the same memory.
#[derive(Clone, Debug, Default)]
struct TermList {
    terms: Vec<(Term, std::ops::Range<usize>)>,
    vars: Vec<usize>,
}

impl TermList {
    fn clear(&mut self) {
        self.terms.clear();
        self.vars.clear();
    }

    fn push(&mut self, term: Term, vars: impl IntoIterator<Item = usize>) {
        let start = self.vars.len();
        self.vars.extend(vars);
        self.terms.push((term, start..self.vars.len()));
    }
}

/// Buffers [`Scene::optimize`] reuses from call to call (the planner keeps one), so that a
/// cycle does not allocate them anew for every band and iteration.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    list: TermList,
    jac: Vec<(usize, [f64; 2])>,
    grad: Vec<f64>,
    matrix: BandedMatrix,
    solver: NormalSolver,
    step: Vec<f64>,
    trial: Band,
    /// Scratch for a term's derivatives by the intervals (cumulative times).
    intervals: Vec<(usize, [f64; 2])>,
    /// The diagonal of the normal equations by the intervals, which damps them.
    interval_diagonal: Vec<f64>,
    scratch: Scratch,
}

/// One group of residuals and the variables it reads.
#[derive(Clone, Debug)]
enum Term {
    Via(usize),
    Obstacle(usize),
    ObstacleBetween(usize),
    /// Segment `k` against person `j`; with the segment's start time when it is fixed for the
    /// outer iteration (`fix_pedestrian_times`), else read from the band's intervals.
    Pedestrian(usize, usize, Option<f64>),
    Velocity(usize),
    Acceleration(usize),
    StartAcceleration,
    Kinematics(usize),
    Time(usize),
}

impl Term {
    /// Residuals of the form `max(0, ·)`: zero while the constraint holds.
    fn is_hinge(&self) -> bool {
        !matches!(self, Term::Via(_) | Term::Kinematics(_) | Term::Time(_))
    }
}

impl Scene<'_> {
    fn terms(&self, band: &Band, out: &mut TermList) {
        let n = band.poses.len();
        out.clear();
        let pv = |i: usize| (0..3).filter_map(move |c| pose_var(n, i, c));
        for i in 1..n - 1 {
            // (A via-point reads the pose's position, not its heading.)
            out.push(Term::Via(i), pv(i).take(2));
            if self.field.has_obstacles() {
                out.push(Term::Obstacle(i), pv(i).take(2));
            }
        }
        if self.field.has_obstacles() {
            for k in 0..n - 1 {
                out.push(Term::ObstacleBetween(k), pv(k).take(2).chain(pv(k + 1).take(2)));
            }
        }
        for k in 0..n - 1 {
            // Fixed as teb_local_planner's dynamic obstacle edges fix it, the segment's start
            // time is taken now and the term reads its own interval only; else every one
            // before it too, through their sum: the first of them stands for them all
            // ([`shared_start`]).
            let start_s = self.p.fix_pedestrian_times.then(|| band.time_of(k));
            let shared = (start_s.is_none() && k > 0).then(|| dt_var(n, 0));
            for &j in self.relevant {
                out.push(
                    Term::Pedestrian(k, j, start_s),
                    pv(k).take(2).chain(pv(k + 1).take(2)).chain(shared).chain([dt_var(n, k)]),
                );
            }
        }
        for k in 0..n - 1 {
            out.push(Term::Velocity(k), pv(k).chain(pv(k + 1)).chain([dt_var(n, k)]));
            if !self.holonomic {
                // (The kinematics read both poses, not the interval.)
                out.push(Term::Kinematics(k), pv(k).chain(pv(k + 1)));
            }
            out.push(Term::Time(k), [dt_var(n, k)]);
        }
        for k in 0..n.saturating_sub(2) {
            out.push(
                Term::Acceleration(k),
                pv(k).chain(pv(k + 1)).chain(pv(k + 2)).chain([dt_var(n, k), dt_var(n, k + 1)]),
            );
        }
        out.push(Term::StartAcceleration, pv(1).chain([dt_var(n, 0)]));
    }

    /// Where person `j` is forecast at the start and the end of band segment `k` (its start
    /// time fixed, or read from the band's intervals).
    fn forecast_over(&self, k: usize, j: usize, start_s: Option<f64>, b: &Band) -> (Vec2, Vec2) {
        let t0 = start_s.unwrap_or_else(|| b.time_of(k));
        let q0 = self.forecast.at_time(j, self.now_s, t0).position;
        let q1 = self.forecast.at_time(j, self.now_s, t0 + b.dts[k]).position;
        (q0, q1)
    }

    /// The clearance residual of person `j` against the robot moving from `a0` to `a1`, the
    /// person from `forecast().0` to `forecast().1` over the same time (read only when the
    /// boxes leave it in doubt; central differences by a position reuse them).
    fn pedestrian_residual(
        &self,
        j: usize,
        a0: Vec2,
        a1: Vec2,
        forecast: impl FnOnce() -> (Vec2, Vec2),
    ) -> f64 {
        let p = self.p;
        let a = &self.forecast.agents[j];
        // Most people are far from most segments: a closest approach beyond the hinge's reach
        // by more than rounding could blur gives the hinge's zero, as the full computation
        // below would. First the boxes (no forecast reading), then the approach compared
        // squared (no root).
        let reach = p.dynamic_obstacle_dist + self.radius_m + a.radius_m;
        let beyond = |distance_sq: f64| beyond_reach(distance_sq, reach);
        if self.boxes.get(j).is_some_and(|bx| beyond(bx.distance_sq_to_segment_box(a0, a1))) {
            return 0.0;
        }
        let (q0, q1) = forecast();
        let (_, apart) = closest_apart(a0, a1, q0, q1);
        if beyond(apart.norm_squared()) {
            return 0.0;
        }
        let gap = apart.norm() - self.radius_m - a.radius_m;
        p.weight_dynamic_obstacle.sqrt() * (p.dynamic_obstacle_dist - gap).max(0.0)
    }

    /// The speed, turn-rate and acceleration limits' residuals of a [`Term::Velocity`],
    /// [`Term::Acceleration`] or [`Term::StartAcceleration`] into `r`, pose `i`'s
    /// [`travel_heading`] given by `heading(i)` (central differences reuse the headings a step
    /// leaves as they are).
    fn motion_residuals(&self, t: &Term, b: &Band, heading: impl Fn(usize) -> Vec2, r: &mut [f64; 2]) {
        let p = self.p;
        let hinge = |x: f64| x.max(0.0);
        let velocity =
            |i: usize| segment_velocity_by(b.poses[i], b.poses[i + 1], b.dts[i], heading(i), self.holonomic);
        match *t {
            Term::Velocity(k) => {
                let (v, w) = velocity(k);
                r[0] =
                    p.weight_max_vel_x.sqrt() * (hinge(v - p.max_vel_x) + hinge(-v - p.max_vel_x_backwards));
                r[1] = p.weight_max_vel_theta.sqrt() * hinge(w.abs() - p.max_vel_theta);
            }
            Term::Acceleration(k) => {
                let (v0, w0) = velocity(k);
                let (v1, w1) = velocity(k + 1);
                let dt = 0.5 * (b.dts[k] + b.dts[k + 1]).max(1e-3);
                r[0] = p.weight_acc_lim_x.sqrt() * hinge(((v1 - v0) / dt).abs() - p.acc_lim_x);
                r[1] = p.weight_acc_lim_theta.sqrt() * hinge(((w1 - w0) / dt).abs() - p.acc_lim_theta);
            }
            Term::StartAcceleration => {
                let (v, w) = velocity(0);
                let dt = b.dts[0].max(1e-3);
                r[0] =
                    p.weight_acc_lim_x.sqrt() * hinge(((v - self.start_velocity.0) / dt).abs() - p.acc_lim_x);
                r[1] = p.weight_acc_lim_theta.sqrt()
                    * hinge(((w - self.start_velocity.1) / dt).abs() - p.acc_lim_theta);
            }
            _ => unreachable!("motion_residuals of {t:?}"),
        }
    }

    fn eval(&self, t: &Term, b: &Band, r: &mut [f64; 2]) -> usize {
        self.eval_with(t, b, |i| b.poses[i].theta_rad.sin_cos(), r)
    }

    /// [`Self::eval`] with pose `i`'s heading's `(sin, cos)` given by `trig(i)` (a band's
    /// evaluations take each once: [`Scratch::headings`]).
    fn eval_with(&self, t: &Term, b: &Band, trig: impl Fn(usize) -> (f64, f64), r: &mut [f64; 2]) -> usize {
        let p = self.p;
        let hinge = |x: f64| x.max(0.0);
        match *t {
            Term::Via(i) => {
                let w = p.weight_viapoint.sqrt();
                let d = b.poses[i].position - self.via[i.min(self.via.len() - 1)];
                *r = [w * d.x, w * d.y];
                2
            }
            Term::Obstacle(i) => {
                let d = self.field.interpolated_distance_m(b.poses[i].position) - self.radius_m;
                r[0] = p.weight_obstacle.sqrt() * hinge(p.min_obstacle_dist - d);
                1
            }
            Term::ObstacleBetween(k) => {
                let mid = b.poses[k].position.lerp(b.poses[k + 1].position, 0.5);
                let d = self.field.interpolated_distance_m(mid) - self.radius_m;
                r[0] = p.weight_obstacle.sqrt() * hinge(p.min_obstacle_dist - d);
                1
            }
            Term::Pedestrian(k, j, start_s) => {
                let (a0, a1) = (b.poses[k].position, b.poses[k + 1].position);
                r[0] = self.pedestrian_residual(j, a0, a1, || self.forecast_over(k, j, start_s, b));
                1
            }
            Term::Velocity(_) | Term::Acceleration(_) | Term::StartAcceleration => {
                // A holonomic base's travel heading is never read (`travel_heading`).
                let heading = |i: usize| {
                    if self.holonomic {
                        Vec2::ZERO
                    } else {
                        let (sin, cos) = trig(i);
                        Vec2::new(cos, sin)
                    }
                };
                self.motion_residuals(t, b, heading, r);
                2
            }
            Term::Kinematics(k) => {
                let (a, c) = (b.poses[k], b.poses[k + 1]);
                *r = kinematics_residuals(p, a, c, trig(k), trig(k + 1));
                2
            }
            Term::Time(k) => {
                r[0] = p.weight_optimaltime.sqrt() * b.dts[k];
                1
            }
        }
    }
}

/// The kinematics term of the segment from `a` to `c`, given `(sin, cos)` of each heading:
/// the non-holonomic residual `(cos θ_a + cos θ_c)·Δy − (sin θ_a + sin θ_c)·Δx` and forward
/// driving `max(0, −Δ·heading_a)`. (Central differences by a position reuse the headings'.)
fn kinematics_residuals(
    p: &TebParams,
    a: Pose2,
    c: Pose2,
    (sa, ca): (f64, f64),
    (sc, cc): (f64, f64),
) -> [f64; 2] {
    let d = c.position - a.position;
    let nh = (ca + cc) * d.y - (sa + sc) * d.x;
    let forward = (-d.dot(Vec2::new(ca, sa))).max(0.0);
    [p.weight_kinematics_nh.sqrt() * nh, p.weight_kinematics_forward_drive.sqrt() * forward * 10.0]
}

/// The segment of a pedestrian term whose start time is read from the band's intervals, if
/// it has intervals before it: its derivatives (central differences and analytic alike) list
/// the first interval, `ΔT_0`, for every interval before the segment, since the term reads
/// them only through their sum and its derivative by each of them is one and the same.
/// `cumulative_times.rs` writes them out or turns them into the times.
fn shared_start(t: &Term) -> Option<usize> {
    match *t {
        Term::Pedestrian(k, _, None) if k > 0 => Some(k),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
