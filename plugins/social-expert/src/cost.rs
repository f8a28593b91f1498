//! The expert's cost terms, each a pure function of one roll-out step, summed over the
//! roll-out by [`crate::rollout`]. Lower is better; a collision dominates everything else.

use socnav_core::geometry::time_to_collision;
use socnav_core::{TrackedAgent, Vec2};

use crate::params::ExpertParams;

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

/// The social cost rate (per second) of one person: personal and intimate space, time to
/// collision, and the passing side. Also returns the edge distance (negative: contact).
pub fn person_cost_rate(p: &ExpertParams, robot: &RobotAt, person: &TrackedAgent) -> (f64, f64) {
    let rel = person.position - robot.position;
    let edge_m = rel.norm() - robot.radius_m - person.radius_m;
    let mut rate = p.w_intimate * falloff(edge_m, INTIMATE_M) + p.w_personal * falloff(edge_m, PERSONAL_M);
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
}
