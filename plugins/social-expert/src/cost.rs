//! The expert's cost terms, each a pure function of one roll-out step, summed over the
//! roll-out by [`crate::rollout`]. Lower is better; a collision dominates everything else.

use socnav_core::geometry::time_to_collision;
use socnav_core::{TrackedAgent, Vec2};

use crate::params::ExpertParams;
use crate::route::Route;

/// Hall's intimate-space radius, m (edge to edge).
pub const INTIMATE_M: f64 = 0.45;
/// Hall's personal-space radius, m (edge to edge).
pub const PERSONAL_M: f64 = 1.2;

/// `(1 − x / limit)²` for `x < limit`, else 0: 1 at contact, 0 at the limit.
pub fn falloff(x: f64, limit: f64) -> f64 {
    if x >= limit {
        0.0
    } else {
        let u = 1.0 - x.max(0.0) / limit;
        u * u
    }
}

/// The robot at one roll-out step.
#[derive(Clone, Copy, Debug)]
pub struct RobotAt {
    /// Position, m.
    pub position: Vec2,
    /// World velocity, m/s.
    pub velocity: Vec2,
    /// Unit heading.
    pub heading: Vec2,
    /// Footprint radius, m.
    pub radius_m: f64,
}

/// The cost rate (per second) of Hall's intimate and personal space at edge distance `edge_m`.
fn space_cost_rate(p: &ExpertParams, edge_m: f64) -> f64 {
    p.w_intimate * falloff(edge_m, INTIMATE_M) + p.w_personal * falloff(edge_m, PERSONAL_M)
}

/// The social cost rate (per second) of one person: personal and intimate space, time to
/// collision, and the passing side. Also returns the edge distance (negative: contact).
pub fn person_cost_rate(p: &ExpertParams, robot: &RobotAt, person: &TrackedAgent) -> (f64, f64) {
    let rel = person.position - robot.position;
    let edge_m = rel.norm() - robot.radius_m - person.radius_m;
    let mut rate = space_cost_rate(p, edge_m);
    let radii = robot.radius_m + person.radius_m;
    if let Some(ttc) = time_to_collision(rel, person.velocity - robot.velocity, radii) {
        rate += p.w_ttc * falloff(ttc, p.ttc_threshold_s);
    }
    // Passing side: an oncoming person ahead on the robot's right means the robot is passing
    // them on the wrong side (keep right, pass people on your left).
    let along = rel.dot(robot.heading);
    let left = robot.heading.cross(rel);
    let oncoming = person.velocity.dot(robot.heading) < -0.3;
    if oncoming && along > 0.0 && along < 4.0 && left < 0.0 && left > -2.5 {
        rate += p.w_side;
    }
    (rate, edge_m)
}

/// Below this speed a person is taken to be standing (at their goal, waiting), m/s.
pub const STANDING_MPS: f64 = 0.2;
/// Spacing of the route points [`standing_cost_to_go`] scores, m.
const COST_TO_GO_STEP_M: f64 = 0.1;

/// What the rest of the way costs among the people standing at the end of a roll-out: Hall's
/// intimate and personal space along the route from `from_arc_m` to the goal, each point for
/// the time it takes at `speed_mps`. People who stand will still be there, so a roll-out that
/// stops short of them has not avoided their cost, only put it off (the whole rest of the way
/// counts: a window of fixed length would make every step forward look dearer):
/// without this term waiting short of a goal beside someone standing looks cheaper than
/// arriving, and the robot waits for ever (circle and square crossing, people at their goals).
pub fn standing_cost_to_go(
    p: &ExpertParams,
    route: &Route,
    from_arc_m: f64,
    radius_m: f64,
    speed_mps: f64,
    people: &[TrackedAgent],
) -> f64 {
    if speed_mps <= 0.0 || !people.iter().any(|a| a.velocity.norm() < STANDING_MPS) {
        return 0.0;
    }
    let end = route.length_m();
    let dt = COST_TO_GO_STEP_M / speed_mps;
    let mut cost = 0.0;
    let mut s = from_arc_m + COST_TO_GO_STEP_M;
    while s <= end + 1e-9 {
        let at = route.at(s).0;
        for person in people.iter().filter(|a| a.velocity.norm() < STANDING_MPS) {
            let edge_m = person.position.distance(at) - radius_m - person.radius_m;
            cost += dt * space_cost_rate(p, edge_m);
        }
        s += COST_TO_GO_STEP_M;
    }
    cost
}

/// The cost rate of a wall at `clearance_m` from the robot's centre.
pub fn wall_cost_rate(p: &ExpertParams, clearance_m: f64, radius_m: f64) -> f64 {
    p.w_wall * falloff(clearance_m - radius_m, p.wall_margin_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(x: f64, y: f64, vx: f64, vy: f64) -> TrackedAgent {
        TrackedAgent {
            id: 1,
            _reserved: 0,
            position: Vec2::new(x, y),
            velocity: Vec2::new(vx, vy),
            radius_m: 0.3,
            position_cov_m2: [0.0; 4],
        }
    }

    fn robot() -> RobotAt {
        RobotAt {
            position: Vec2::ZERO,
            velocity: Vec2::new(1.0, 0.0),
            heading: Vec2::new(1.0, 0.0),
            radius_m: 0.3,
        }
    }

    #[test]
    fn falloff_and_ttc_by_hand() {
        assert_eq!(falloff(0.0, 1.2), 1.0);
        assert_eq!(falloff(-0.1, 1.2), 1.0);
        assert!((falloff(0.6, 1.2) - 0.25).abs() < 1e-12);
        assert_eq!(falloff(1.2, 1.2), 0.0);
        // 4 m apart edge to edge… centres 4.6 m, closing at 2 m/s: 2 s.
        let t = time_to_collision(Vec2::new(4.6, 0.0), Vec2::new(-2.0, 0.0), 0.6).unwrap();
        assert!((t - 2.0).abs() < 1e-12);
        assert_eq!(time_to_collision(Vec2::new(4.6, 0.0), Vec2::new(2.0, 0.0), 0.6), None);
    }

    #[test]
    fn an_oncoming_person_costs_more_on_the_right_than_on_the_left() {
        let p = ExpertParams { w_intimate: 0.0, w_personal: 0.0, w_ttc: 0.0, ..Default::default() };
        let (right, _) = person_cost_rate(&p, &robot(), &person(3.0, -0.8, -1.0, 0.0));
        let (left, _) = person_cost_rate(&p, &robot(), &person(3.0, 0.8, -1.0, 0.0));
        assert_eq!((right, left), (p.w_side, 0.0));
        // Someone walking the same way is not "passed on the wrong side".
        let (same, _) = person_cost_rate(&p, &robot(), &person(3.0, -0.8, 1.0, 0.0));
        assert_eq!(same, 0.0);
    }

    #[test]
    fn a_threat_costs_more_the_sooner_it_would_hit() {
        let p = ExpertParams::default();
        let (near, edge) = person_cost_rate(&p, &robot(), &person(2.0, 0.0, -1.0, 0.0));
        assert!((edge - 1.4).abs() < 1e-12);
        let (far, _) = person_cost_rate(&p, &robot(), &person(6.0, 0.0, -1.0, 0.0));
        let (aside, _) = person_cost_rate(&p, &robot(), &person(6.0, 3.0, -1.0, 0.0));
        assert!(near > far && far > aside, "{near} {far} {aside}");
        assert_eq!(aside, 0.0);
    }

    #[test]
    fn waiting_short_of_someone_standing_by_the_route_does_not_avoid_their_cost() {
        let p = ExpertParams::default();
        let mut route = Route::default();
        route.rebuild(Vec2::ZERO, &[Vec2::new(8.0, 0.0)]);
        // Someone standing 0.9 m beside the route near its end (edge gap 0.3 m).
        let standing = [person(7.0, 0.9, 0.0, 0.0)];
        let from_start = standing_cost_to_go(&p, &route, 0.0, 0.3, 1.0, &standing);
        let from_halfway = standing_cost_to_go(&p, &route, 4.0, 0.3, 1.0, &standing);
        let from_past_them = standing_cost_to_go(&p, &route, 7.9, 0.3, 1.0, &standing);
        assert!(from_start > 0.0, "{from_start}");
        // Stopping earlier leaves the whole stretch beside them still to drive.
        assert!((from_start - from_halfway).abs() < 1e-9, "{from_start} {from_halfway}");
        assert!(from_past_them < 0.1 * from_start, "{from_past_them}");
        // By hand at the point beside them: intimate and personal space for 0.1 s.
        let beside = standing_cost_to_go(&p, &route, 6.9, 0.3, 1.0, &standing)
            - standing_cost_to_go(&p, &route, 7.0, 0.3, 1.0, &standing);
        let by_hand =
            0.1 * (p.w_intimate * falloff(0.3, INTIMATE_M) + p.w_personal * falloff(0.3, PERSONAL_M));
        assert!((beside - by_hand).abs() < 1e-9, "{beside} {by_hand}");
        // People walking are the roll-out's business, not the cost to go's; and slower costs more.
        assert_eq!(standing_cost_to_go(&p, &route, 0.0, 0.3, 1.0, &[person(7.0, 0.9, 1.0, 0.0)]), 0.0);
        assert!((standing_cost_to_go(&p, &route, 0.0, 0.3, 0.5, &standing) - 2.0 * from_start).abs() < 1e-9);
    }
}
