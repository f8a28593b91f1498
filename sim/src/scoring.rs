//! `[scoring]`: how an episode's collisions are detected, and whether one ends the episode.
//!
//! - `collision = "swept"` (the default): over the whole step, the robot and each person
//!   moving in straight lines between their positions at its start and end — CrowdNav's rule
//!   (the closest point of the relative motion's segment to the origin,
//!   `point_to_segment_dist`); walls likewise along the robot's segment. A graze in the middle
//!   of a step is a collision, as it would be for a real robot.
//! - `collision = "end_of_step"`: the robot touches a person when, at the end of a step, their
//!   centres are closer than the two radii; a wall when its centre is within its radius of
//!   one. A pass through someone within one step goes unseen; recordings from before the
//!   default changed (they carry no rule) are scored this way.
//! - `terminate_on_collision = true`: the episode ends at the step of the first collision
//!   (CrowdNav's `Collision()`); by default it goes on, and every new contact counts.
//!
//! The rule travels in the recording's header, so `socnav render` and the metrics of a saved
//! recording score it as the episode was scored.

use serde::{Deserialize, Serialize};
use socnav_core::geometry::{closer_than, closest_offset_over_step};
use socnav_core::Vec2;

use crate::frame::Frame;
use crate::map::StaticMap;

/// How a contact is detected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionCheck {
    /// Positions at the end of each step.
    EndOfStep,
    /// The whole step, everyone moving in a straight line.
    #[default]
    Swept,
}

/// `[scoring]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScoringSpec {
    /// How a contact is detected.
    #[serde(default)]
    pub collision: CollisionCheck,
    /// The episode ends at its first collision.
    #[serde(default)]
    pub terminate_on_collision: bool,
}

impl ScoringSpec {
    /// What a recording that carries no rule was scored by: it was written before swept
    /// collisions became the default.
    pub fn before_swept_default() -> Self {
        Self { collision: CollisionCheck::EndOfStep, terminate_on_collision: false }
    }
}

/// Smallest distance between two points over one step, each moving in a straight line: `a`
/// from `a0` to `a1`, `b` from `b0` to `b1`, at constant speeds.
pub fn closest_approach_m(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    closest_offset_over_step(a0, a1, b0, b1).norm()
}

/// Smallest distance from the walls to the robot's centre moving from `p0` to `p1`, sampled
/// every tenth of `radius_m` along the way (ends included).
fn wall_clearance_m(map: &StaticMap, p0: Vec2, p1: Vec2, radius_m: f64) -> f64 {
    let samples = ((p1.distance(p0) / (0.1 * radius_m).max(1e-3)).ceil() as usize).clamp(1, 1000);
    (0..=samples)
        .map(|k| map.distance(p0 + (p1 - p0) * (k as f64 / samples as f64)))
        .fold(f64::INFINITY, f64::min)
}

/// What the robot (radius `radius_m`) touches in the step that ends at `frame` (`previous` is
/// the frame before it, `None` at the start): the people it touches, pushed to `people` by
/// id, and whether it touches a wall.
pub fn contacts(
    check: CollisionCheck,
    map: &StaticMap,
    radius_m: f64,
    previous: Option<&Frame>,
    frame: &Frame,
    people: &mut Vec<u32>,
) -> bool {
    people.clear();
    let p1 = Vec2::new(frame.robot.x, frame.robot.y);
    let swept_from = match (check, previous) {
        (CollisionCheck::Swept, Some(prev)) => Some((prev, Vec2::new(prev.robot.x, prev.robot.y))),
        _ => None,
    };
    for ped in &frame.pedestrians {
        let q1 = Vec2::new(ped.x, ped.y);
        let before = swept_from
            .and_then(|(prev, p0)| prev.pedestrians.iter().find(|o| o.id == ped.id).map(|o| (p0, o)));
        let offset = match before {
            Some((p0, o)) => closest_offset_over_step(p0, p1, Vec2::new(o.x, o.y), q1),
            None => p1 - q1,
        };
        if closer_than(offset, radius_m + ped.radius_m) {
            people.push(ped.id);
        }
    }
    let wall = match swept_from {
        Some((_, p0)) => wall_clearance_m(map, p0, p1, radius_m),
        None => map.distance(p1),
    };
    wall < radius_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{PedestrianFrame, RobotFrame};
    use crate::map::ObstacleSpec;

    fn frame(robot_x: f64, peds: &[(u32, f64, f64)]) -> Frame {
        Frame {
            t_s: 0.0,
            robot: RobotFrame { x: robot_x, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0 },
            cmd: [0.0; 3],
            pedestrians: peds.iter().map(|&(id, x, y)| PedestrianFrame::standing(id, x, y)).collect(),
            fault: None,
            stages: None,
        }
    }

    #[test]
    fn closest_approach_hand_computed() {
        // Head-on, passing 1 m apart sideways: closest at mid-step, 1 m.
        let d = closest_approach_m(
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(0.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        // Moving apart: the start is closest.
        let d =
            closest_approach_m(Vec2::ZERO, Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0));
        assert!((d - 1.0).abs() < 1e-12);
        // Standing still: the distance.
        assert!(
            (closest_approach_m(Vec2::ZERO, Vec2::ZERO, Vec2::new(3.0, 4.0), Vec2::new(3.0, 4.0)) - 5.0)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn a_person_passed_through_within_one_step_is_a_collision_only_when_swept() {
        // The robot jumps from x = 0 to x = 2 while a person stands at x = 1: both ends are
        // 1 m clear, the middle of the step is not.
        let map = StaticMap::new(&[]);
        let (before, after) = (frame(0.0, &[(7, 1.0, 0.0)]), frame(2.0, &[(7, 1.0, 0.0)]));
        let mut people = Vec::new();
        contacts(CollisionCheck::EndOfStep, &map, 0.3, Some(&before), &after, &mut people);
        assert!(people.is_empty());
        contacts(CollisionCheck::Swept, &map, 0.3, Some(&before), &after, &mut people);
        assert_eq!(people, vec![7]);
    }

    #[test]
    fn a_wall_crossed_within_one_step_is_a_collision_only_when_swept() {
        let map = StaticMap::new(&[ObstacleSpec::Segment { a: [1.0, -1.0], b: [1.0, 1.0] }]);
        let (before, after) = (frame(0.0, &[]), frame(2.0, &[]));
        let mut people = Vec::new();
        assert!(!contacts(CollisionCheck::EndOfStep, &map, 0.3, Some(&before), &after, &mut people));
        assert!(contacts(CollisionCheck::Swept, &map, 0.3, Some(&before), &after, &mut people));
        // Swept with no previous frame (the start): the position alone.
        assert!(!contacts(CollisionCheck::Swept, &map, 0.3, None, &after, &mut people));
    }
}
