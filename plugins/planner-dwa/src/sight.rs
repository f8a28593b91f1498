//! Speed within sight: with `sight_stop_margin_m` set, the robot never plans faster than it
//! could stop (at `acc_lim_x`, after `sight_reaction_s`) before meeting someone who steps out,
//! at `sight_person_speed_mps` towards it, from the first point of its local plan that the
//! scan shows hidden behind something other than a tracked person — a wall's corner, a door
//! jamb — with `sight_stop_margin_m` to spare. So it rounds a blind corner slowly enough to
//! stop for whoever comes round it; where the whole plan is in sight (a straight hallway) it is
//! not slowed at all. A speed floor, `sight_creep_mps`, keeps it moving to where it can see.
//!
//! With the robot at `v` (braking `a`, reacting after `t`) and the person at `u`, the two
//! close `v·t + v²/(2a)` and `u·(t + v/a)` before the robot stands: the largest `v` for which
//! their sum stays within the visible distance less the margin is the positive root of
//! `v²/(2a) + v·(t + u/a) + u·t − D = 0`.
//!
//! A plan point at distance `d` and bearing `θ` is hidden when the scan's beam nearest `θ`
//! ends more than `SEE_PAST_M` short of it on something that is not a tracked person (within
//! their radius plus `PERSON_MARGIN_M`). A beam without a return (NaN, or at the range
//! limit) sees everything along it.

use socnav_core::{LaserScan, LocalPlan, RobotState, Tracks, Vec2};

/// A return this much short of a plan point still counts as reaching it, m (the beam's
/// spacing and the footprint of what it hits).
const SEE_PAST_M: f64 = 0.3;
/// A return within a tracked person's radius plus this is the person, not an occluder, m.
const PERSON_MARGIN_M: f64 = 0.3;
/// Plan segments are checked every this many metres.
const STEP_M: f64 = 0.2;

/// Length along the plan (from the robot) to its first hidden point, m; `∞` when every
/// checked point is in sight (or there is no scan).
pub fn visible_along_plan_m(robot: &RobotState, plan: &LocalPlan, scan: &LaserScan, tracks: &Tracks) -> f64 {
    let from = robot.pose.position;
    let mut walked_m = 0.0;
    let mut last = from;
    for point in plan.as_slice() {
        let segment_m = last.distance(point.position);
        let steps = (segment_m / STEP_M).ceil().max(1.0) as usize;
        for k in 1..=steps {
            let q = last.lerp(point.position, k as f64 / steps as f64);
            if hidden(robot, scan, tracks, q) {
                return walked_m + segment_m * (k - 1) as f64 / steps as f64;
            }
        }
        walked_m += segment_m;
        last = point.position;
    }
    f64::INFINITY
}

fn hidden(robot: &RobotState, scan: &LaserScan, tracks: &Tracks, q: Vec2) -> bool {
    let to = q - robot.pose.position;
    let d = to.norm();
    if d <= SEE_PAST_M {
        return false;
    }
    let Some(beam) = scan.beam_towards(to.y.atan2(to.x) - robot.pose.theta_rad) else {
        return false; // no beam that way: nothing seen to hide it
    };
    let r = f64::from(scan.ranges_m[beam]);
    if !r.is_finite() || r >= scan.range_max_m || r + SEE_PAST_M >= d {
        return false;
    }
    let hit = robot.pose.position + to * (r / d);
    !tracks.as_slice().iter().any(|a| a.position.distance(hit) <= a.radius_m + PERSON_MARGIN_M)
}

/// How the robot must be able to stop within sight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SightRule {
    /// Distance kept to spare, m.
    pub margin_m: f64,
    /// The robot's braking, m/s².
    pub accel_mps2: f64,
    /// The robot's reaction time, s.
    pub reaction_s: f64,
    /// How fast someone hidden may come out towards the robot, m/s.
    pub person_speed_mps: f64,
    /// The slowest speed allowed, m/s.
    pub creep_mps: f64,
}

impl SightRule {
    /// The fastest forward speed from which the robot stops before meeting someone coming
    /// out at the first hidden point, `visible_m` along its plan (see the module doc).
    pub fn speed_mps(&self, visible_m: f64) -> f64 {
        if !visible_m.is_finite() {
            return f64::INFINITY;
        }
        let Self { margin_m, accel_mps2: a, reaction_s: t, person_speed_mps: u, creep_mps } = *self;
        let d = (visible_m - margin_m).max(0.0);
        // v²/(2a) + v·(t + u/a) + (u·t − d) = 0.
        let (qa, qb, qc) = (0.5 / a, t + u / a, u * t - d);
        let v = if qc >= 0.0 { 0.0 } else { (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa) };
        v.max(creep_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::{PlanPoint, Pose2, TrackedAgent};

    fn scan_with(range: impl Fn(f64) -> f32) -> LaserScan {
        let mut s = LaserScan::EMPTY;
        s.set_count(360).unwrap();
        s.angle_min_rad = -std::f64::consts::PI;
        s.angle_increment_rad = std::f64::consts::TAU / 360.0;
        s.range_max_m = 10.0;
        for i in 0..360 {
            let a = s.beam_angle_rad(i);
            s.ranges_m[i] = range(a);
        }
        s
    }

    fn straight_plan(to: Vec2) -> LocalPlan {
        let mut plan = LocalPlan::EMPTY;
        for k in 1..=10 {
            let position = Vec2::ZERO.lerp(to, k as f64 / 10.0);
            plan.push(PlanPoint { t_s: 0.3 * k as f64, position, heading_rad: 0.0, sigma_m: 0.0 }).unwrap();
        }
        plan
    }

    #[test]
    fn a_wall_across_the_plan_hides_what_is_behind_it_and_a_person_does_not() {
        let robot = RobotState { pose: Pose2::new(0.0, 0.0, 0.0), ..Default::default() };
        let plan = straight_plan(Vec2::new(4.0, 0.0));
        // Open space: all in sight.
        let open = scan_with(|_| f32::NAN);
        assert_eq!(visible_along_plan_m(&robot, &plan, &open, &Tracks::EMPTY), f64::INFINITY);
        // Something 2 m ahead: hidden from about 2.3 m on.
        let blocked = scan_with(|a| if a.abs() < 0.2 { 2.0 } else { f32::NAN });
        let seen = visible_along_plan_m(&robot, &plan, &blocked, &Tracks::EMPTY);
        assert!((2.0..=2.4).contains(&seen), "{seen}");
        // The same return is a tracked person: nothing is hidden.
        let mut tracks = Tracks::EMPTY;
        tracks
            .push(TrackedAgent { position: Vec2::new(2.2, 0.0), radius_m: 0.3, ..Default::default() })
            .unwrap();
        assert_eq!(visible_along_plan_m(&robot, &plan, &blocked, &tracks), f64::INFINITY);
        // Standing people (u = 0), no reaction time: the plain stopping distance v²/(2a).
        let standing = SightRule {
            margin_m: 0.5,
            accel_mps2: 1.5,
            reaction_s: 0.0,
            person_speed_mps: 0.0,
            creep_mps: 0.2,
        };
        assert!((standing.speed_mps(2.3) - (2.0 * 1.5 * 1.8f64).sqrt()).abs() < 1e-12);
        assert_eq!(standing.speed_mps(0.1), 0.2);
        // Someone walking out at 1.3 m/s, 0.3 s to react: the robot and they close exactly the
        // visible distance less the margin before it stands.
        let walking = SightRule { reaction_s: 0.3, person_speed_mps: 1.3, ..standing };
        let v = walking.speed_mps(2.0);
        let closed = v * 0.3 + v * v / 3.0 + 1.3 * (0.3 + v / 1.5);
        assert!((closed - 1.5).abs() < 1e-9 && v < standing.speed_mps(2.0), "{v} {closed}");
    }
}
