//! One candidate rolled forward in the copied world: a tracking controller drives the copy's
//! robot along the candidate path at the candidate's speed profile (within the base's limits,
//! people reacting as they would), and every step is scored with [`crate::cost`].

use socnav_core::{normalize_angle, Kinematics, SimulationFork, Tracks, Vec2, VelocityCmd};

use crate::cost::{person_cost_rate, wall_cost_rate, RobotAt};
use crate::params::ExpertParams;
use crate::route::Route;

/// Where a candidate goes: a lateral offset from the route and a cruise speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Offset to the left of the route (negative: right), m.
    pub offset_m: f64,
    /// Cruise speed, m/s.
    pub speed_mps: f64,
}

/// A pose of the rolled-out robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RolledPose {
    /// Position, m.
    pub position: Vec2,
    /// Heading, rad.
    pub heading_rad: f64,
}

/// The roll-out of one candidate.
#[derive(Debug, Default)]
pub struct Rollout {
    /// The robot after each step (`poses[k]` at `(k + 1)·dt`).
    pub poses: Vec<RolledPose>,
    /// Total cost.
    pub cost: f64,
    /// Time of the first collision, if one happened, s.
    pub collision_s: Option<f64>,
}

/// Range (edge to edge) within which a change of a person's velocity is blamed on the robot, m.
const DISTURBANCE_RANGE_M: f64 = 3.0;

/// The people's velocities at every roll-out step in a copy where they cannot see the robot:
/// what they would do without it, the reference the disturbance term compares against.
#[derive(Debug, Default)]
pub struct Counterfactual {
    velocities: Vec<(u32, Vec2)>,
    step_ends: Vec<usize>,
}

impl Counterfactual {
    /// Rolls the people forward `horizon_s` with the robot hidden (the fork is rewound first).
    pub fn record(&mut self, p: &ExpertParams, fork: &mut dyn SimulationFork, people: &mut Tracks) {
        self.velocities.clear();
        self.step_ends.clear();
        fork.rewind();
        fork.set_robot_hidden(true);
        let steps = (p.horizon_s / fork.dt_s()).round().max(1.0) as usize;
        for _ in 0..steps {
            fork.step(&VelocityCmd::ZERO);
            fork.people(people);
            self.velocities.extend(people.as_slice().iter().map(|a| (a.id, a.velocity)));
            self.step_ends.push(self.velocities.len());
        }
        fork.set_robot_hidden(false);
    }

    /// The undisturbed velocities after step `k` (empty past the horizon).
    pub fn step(&self, k: usize) -> &[(u32, Vec2)] {
        let Some(&end) = self.step_ends.get(k) else { return &[] };
        let start = if k == 0 { 0 } else { self.step_ends[k - 1] };
        &self.velocities[start..end]
    }
}

/// Distance at which a roll-out counts the goal as reached, m.
const AT_GOAL_M: f64 = 0.15;

fn approach(current: f64, target: f64, max_delta: f64) -> f64 {
    current + (target - current).clamp(-max_delta, max_delta)
}

/// The command that drives the robot at `pose` towards `carrot` at up to `speed_mps`.
fn track(
    p: &ExpertParams,
    kinematics: Kinematics,
    pose: RolledPose,
    carrot: Vec2,
    speed_mps: f64,
) -> VelocityCmd {
    let to = carrot - pose.position;
    let dist = to.norm();
    if dist < 1e-3 {
        return VelocityCmd::ZERO;
    }
    let v = speed_mps.min(dist / p.lookahead_s).min(p.max_speed_mps);
    let err = normalize_angle(to.angle() - pose.heading_rad);
    let omega = (3.0 * err).clamp(-p.max_omega_rad_s, p.max_omega_rad_s);
    match kinematics {
        Kinematics::Unicycle => {
            let forward = if err.abs() < std::f64::consts::FRAC_PI_2 { v * err.cos() } else { 0.0 };
            VelocityCmd::unicycle(forward, omega)
        }
        Kinematics::Holonomic => {
            let body = (to / dist * v).rotated(-pose.heading_rad);
            VelocityCmd { vx_mps: body.x, vy_mps: body.y, omega_rad_s: omega }
        }
    }
}

/// The candidate's point at arc length `s`, its offset shrunk (bisection) until the point
/// keeps the robot's radius plus half the wall margin from every wall: an offset towards a
/// wall becomes "as close to the wall as is safe" instead of a path into it.
fn clear_carrot(
    p: &ExpertParams,
    fork: &dyn SimulationFork,
    route: &Route,
    s: f64,
    offset_m: f64,
    ramp_m: f64,
    radius_m: f64,
) -> Vec2 {
    let needed = radius_m + 0.5 * p.wall_margin_m;
    let full = route.offset_point(s, offset_m, ramp_m);
    if offset_m == 0.0 || fork.static_clearance_m(full) >= needed {
        return full;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..6 {
        let mid = 0.5 * (lo + hi);
        if fork.static_clearance_m(route.offset_point(s, offset_m * mid, ramp_m)) >= needed {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    route.offset_point(s, offset_m * lo, ramp_m)
}

/// Rolls `candidate` forward from the fork's start (the fork is rewound first) and scores it;
/// `consistency(poses)` adds the cost of straying from last tick's plan.
pub fn roll_out(
    p: &ExpertParams,
    fork: &mut dyn SimulationFork,
    route: &Route,
    candidate: Candidate,
    counterfactual: &Counterfactual,
    people: &mut Tracks,
    out: &mut Rollout,
) {
    fork.rewind();
    out.poses.clear();
    out.cost = 0.0;
    out.collision_s = None;
    let dt = fork.dt_s();
    let steps = (p.horizon_s / dt).round().max(1.0) as usize;
    let start = fork.robot();
    let goal = start.goal;
    let ramp_m = (2.5 * candidate.offset_m.abs()).max(1.5);
    let mut path_speed = start.forward_speed_mps().max(0.0);
    let mut s = 0.0;
    let mut pose = RolledPose { position: start.pose.position, heading_rad: start.pose.theta_rad };
    let mut reached = start.pose.position.distance(goal) <= AT_GOAL_M;
    for k in 0..steps {
        if reached {
            out.poses.push(pose);
            continue;
        }
        path_speed = approach(path_speed, candidate.speed_mps, p.max_accel_mps2 * dt);
        s += path_speed * dt;
        let ahead = s + path_speed.max(0.2) * p.lookahead_s;
        let carrot = clear_carrot(p, fork, route, ahead, candidate.offset_m, ramp_m, start.radius_m);
        // A little faster than the reference lets a lagging robot catch up; the carrot's distance
        // caps it when the robot is on the reference.
        let cmd = track(p, start.kinematics, pose, carrot, path_speed + 0.3);
        fork.step(&cmd);
        let now = fork.robot();
        pose = RolledPose { position: now.pose.position, heading_rad: now.pose.theta_rad };
        out.poses.push(pose);
        let at = RobotAt {
            position: now.pose.position,
            velocity: now.velocity,
            heading: Vec2::new(now.pose.theta_rad.cos(), now.pose.theta_rad.sin()),
            radius_m: now.radius_m,
        };
        let clearance = fork.static_clearance_m(at.position);
        let mut rate = wall_cost_rate(p, clearance, at.radius_m);
        let mut hit = clearance < at.radius_m;
        fork.people(people);
        let undisturbed = counterfactual.step(k);
        for person in people.as_slice() {
            let (r, edge_m) = person_cost_rate(p, &at, person);
            rate += r;
            hit |= edge_m < 0.0;
            if edge_m < DISTURBANCE_RANGE_M {
                if let Some((_, alone)) = undisturbed.iter().find(|(id, _)| *id == person.id) {
                    rate += p.w_disturbance * (person.velocity - *alone).norm();
                }
            }
        }
        out.cost += rate * dt;
        if hit {
            let t = (k + 1) as f64 * dt;
            out.collision_s = Some(t);
            out.cost += p.w_collision * (2.0 - t / p.horizon_s);
            while out.poses.len() < steps {
                out.poses.push(pose);
            }
            break;
        }
        reached = at.position.distance(goal) <= AT_GOAL_M;
    }
    let end = out.poses.last().map_or(start.pose.position, |q| q.position);
    let remaining = if reached { 0.0 } else { route.remaining_m(end, p.lateral_progress_weight) };
    out.cost += p.w_progress * remaining + p.w_offset * candidate.offset_m.abs();
}
