//! One candidate rolled forward in the copied world: the expert's [`TrackingLaw`] drives the
//! copy's robot along the candidate's timed reference (within the base's limits, people
//! reacting as they would), and every step is scored with [`crate::cost`].

use socnav_core::geometry::{closer_than, closest_offset_over_step};
use socnav_core::{SimulationFork, TrackedAgent, Tracks, Vec2, VelocityCmd};

use crate::cost::{person_cost_rate, standing_cost_to_go, wall_cost_rate, RobotAt};
use crate::params::ExpertParams;
use crate::route::Route;
use crate::tracking::TrackingLaw;

/// Where a candidate goes: a lateral offset from the route and a cruise speed, and whether it
/// stops once it has moved aside (pulling over to let people by).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Offset to the left of the route (negative: right), m.
    pub offset_m: f64,
    /// Cruise speed, m/s.
    pub speed_mps: f64,
    /// Stop once the offset is reached (pull over and wait).
    pub pull_over: bool,
}

impl Candidate {
    /// Arc length over which the offset is eased in, m (gentler for larger offsets).
    pub fn ramp_m(&self) -> f64 {
        (2.5 * self.offset_m.abs()).max(1.5)
    }
}

/// The roll-out of one candidate.
#[derive(Debug, Default)]
pub struct Rollout {
    /// The timed reference the robot was driven along (`reference[k]` for `(k + 1)·dt`),
    /// `lookahead_s` longer than the roll-out: the plan the expert writes.
    pub reference: Vec<Vec2>,
    /// Total cost.
    pub cost: f64,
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

/// Least clearance between the robot's edge and a wall that a candidate path keeps, m.
const WALL_CLEARANCE_M: f64 = 0.05;

/// Distance at which a roll-out counts the goal as reached, m.
const AT_GOAL_M: f64 = 0.15;

fn approach(current: f64, target: f64, max_delta: f64) -> f64 {
    current + (target - current).clamp(-max_delta, max_delta)
}

/// The candidate's point at arc length `s`, its offset shrunk (bisection) until the point
/// keeps the robot's radius plus [`WALL_CLEARANCE_M`] from every wall: an offset towards a
/// wall becomes "as close to the wall as is safe" instead of a path into it.
fn clear_carrot(
    fork: &dyn SimulationFork,
    route: &Route,
    s: f64,
    offset_m: f64,
    ramp_m: f64,
    radius_m: f64,
) -> Vec2 {
    let needed = radius_m + WALL_CLEARANCE_M;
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

/// Steps a roll-out looks ahead: the horizon, and the tracker's lookahead beyond it.
pub fn steps(p: &ExpertParams, law: &TrackingLaw, dt_s: f64) -> (usize, usize) {
    ((p.horizon_s / dt_s).round().max(1.0) as usize, (law.lookahead_s / dt_s).round().max(1.0) as usize)
}

/// Writes `candidate`'s timed reference into `reference` (`reference[k]` is where the robot
/// should be at `(k + 1)·dt`, for the horizon plus the tracker's lookahead): the route eased
/// sideways, walked at the candidate's speed profile from the robot's speed now.
pub fn candidate_reference(
    p: &ExpertParams,
    law: &TrackingLaw,
    fork: &dyn SimulationFork,
    route: &Route,
    candidate: Candidate,
    reference: &mut Vec<Vec2>,
) {
    reference.clear();
    let dt = fork.dt_s();
    let (steps, lookahead_steps) = steps(p, law, dt);
    let start = fork.robot();
    let ramp_m = candidate.ramp_m();
    let mut path_speed = start.forward_speed_mps().max(0.0);
    // The speed profile's acceleration within the base's.
    let accel_mps2 = p.max_accel_mps2.min(start.limits.max_accel_mps2);
    let mut s = 0.0;
    for _ in 0..steps + lookahead_steps {
        let cruise = if candidate.pull_over && s >= ramp_m { 0.0 } else { candidate.speed_mps };
        path_speed = approach(path_speed, cruise, accel_mps2 * dt);
        s = (s + path_speed * dt).min(route.length_m());
        reference.push(clear_carrot(fork, route, s, candidate.offset_m, ramp_m, start.radius_m));
    }
}

/// Whether the robot, moving from `before` to `at` over the step of `dt_s` just taken, touched
/// `person` during it, both moving in straight lines: the simulator's swept collision rule
/// (its default), so that a roll-out that grazes someone between two steps counts the collision
/// the episode will. A person's start is their end less their velocity's step, as the crowd
/// moves them.
fn touched_during_step(before: Vec2, at: &RobotAt, person: &TrackedAgent, dt_s: f64) -> bool {
    let person_before = person.position - person.velocity * dt_s;
    let offset = closest_offset_over_step(before, at.position, person_before, person.position);
    closer_than(offset, at.radius_m + person.radius_m)
}

/// Rolls the timed reference already in `out.reference` forward from the fork's start (the
/// fork is rewound first) — the copy's robot driven along it by the [`TrackingLaw`] the
/// `plan-tracker` stage executes — and scores it; `offset_m` is the candidate's offset (its
/// own small cost).
#[allow(clippy::too_many_arguments)]
pub fn roll_out(
    p: &ExpertParams,
    law: &TrackingLaw,
    fork: &mut dyn SimulationFork,
    route: &Route,
    offset_m: f64,
    counterfactual: &Counterfactual,
    people: &mut Tracks,
    out: &mut Rollout,
) {
    fork.rewind();
    out.cost = 0.0;
    let dt = fork.dt_s();
    let (steps, lookahead_steps) = steps(p, law, dt);
    let start = fork.robot();
    let goal = start.goal;
    if out.reference.len() < steps + lookahead_steps {
        let last = out.reference.last().copied().unwrap_or(start.pose.position);
        out.reference.resize(steps + lookahead_steps, last);
    }
    let mut reached = start.pose.position.distance(goal) <= AT_GOAL_M;
    let mut end = start.pose.position;
    let mut hit_any = false;
    for k in 0..steps {
        if reached {
            break;
        }
        let carrot = out.reference[k + lookahead_steps - 1];
        let now = fork.robot();
        let before = now.pose.position;
        fork.step(&law.command(start.kinematics, now.pose, carrot));
        let now = fork.robot();
        end = now.pose.position;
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
            hit |= edge_m < 0.0 || touched_during_step(before, &at, person, dt);
            if edge_m < DISTURBANCE_RANGE_M {
                if let Some((_, alone)) = undisturbed.iter().find(|(id, _)| *id == person.id) {
                    rate += p.w_disturbance * (person.velocity - *alone).norm();
                }
            }
        }
        out.cost += rate * dt;
        if hit {
            hit_any = true;
            // The sooner the collision, the worse.
            let t = (k + 1) as f64 * dt;
            out.cost += p.w_collision * (2.0 - t / p.horizon_s);
            break;
        }
        reached = at.position.distance(goal) <= AT_GOAL_M;
    }
    let nearest = (!reached).then(|| route.nearest(end));
    let remaining = nearest.map_or(0.0, |n| route.remaining_from(n, p.lateral_progress_weight));
    out.cost += p.w_progress * remaining + p.w_offset * offset_m.abs();
    if let Some((arc_m, _)) = nearest.filter(|_| !hit_any) {
        let speed = law.max_speed_mps;
        out.cost += standing_cost_to_go(p, route, arc_m, start.radius_m, speed, people.as_slice());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(x: f64, y: f64, vx: f64) -> TrackedAgent {
        TrackedAgent {
            id: 1,
            _reserved: 0,
            position: Vec2::new(x, y),
            velocity: Vec2::new(vx, 0.0),
            radius_m: 0.3,
            position_cov_m2: [0.0; 4],
        }
    }

    #[test]
    fn a_person_walking_through_the_robot_within_a_step_is_a_touch_and_one_passing_clear_is_not() {
        let at = RobotAt {
            position: Vec2::ZERO,
            velocity: Vec2::ZERO,
            heading: Vec2::new(1.0, 0.0),
            radius_m: 0.3,
        };
        // 2.0 m/s over 0.4 s: from 0.4 m on one side to 0.4 m on the other, clear of the
        // robot's 0.6 m at both ends, through it mid-step.
        let crossing = person(-0.4, 0.65, 0.0);
        assert!(!touched_during_step(Vec2::ZERO, &at, &crossing, 0.4));
        let through = TrackedAgent { position: Vec2::new(0.7, 0.0), ..person(0.0, 0.0, 3.5) };
        let end_gap = through.position.norm() - 0.6;
        assert!(end_gap > 0.0 && touched_during_step(Vec2::ZERO, &at, &through, 0.4));
        // The robot moving into a standing person's disc and out of it again.
        let standing = person(0.5, 0.45, 0.0);
        let at_end = RobotAt { position: Vec2::new(1.0, 0.0), ..at };
        assert!((standing.position - at_end.position).norm() > 0.6);
        assert!(touched_during_step(Vec2::ZERO, &at_end, &standing, 0.1));
    }
}
