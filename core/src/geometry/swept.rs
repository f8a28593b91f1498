//! Where two bodies come closest within one step, each moving in a straight line at constant
//! speed between its positions at the step's start and end: the rule by which swept
//! collisions are scored (`socnav-sim`'s `[scoring] collision = "swept"`, CrowdNav's
//! `point_to_segment_dist`), and by which a planner that rolls the world forward must judge its
//! own roll-outs to agree with it.

use crate::Vec2;

/// `b`'s offset from `a` at their closest over one step, `a` moving from `a0` to `a1` and `b`
/// from `b0` to `b1`: the point of the relative motion's segment nearest the origin. Its
/// length is the smallest distance between them during the step (ends included).
pub fn closest_offset_over_step(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> Vec2 {
    let (d0, d1) = (b0 - a0, b1 - a1);
    let change = d1 - d0;
    let len2 = change.dot(change);
    let s = if len2 > 0.0 { (-d0.dot(change) / len2).clamp(0.0, 1.0) } else { 0.0 };
    d0 + change * s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_passing_a_metre_apart_is_closest_mid_step() {
        let o = closest_offset_over_step(
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(0.0, 1.0),
        );
        assert!((o - Vec2::new(0.0, 1.0)).norm() < 1e-12, "{o:?}");
    }

    #[test]
    fn moving_apart_the_start_is_closest_and_standing_the_distance() {
        let o = closest_offset_over_step(
            Vec2::ZERO,
            Vec2::new(-1.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
        );
        assert_eq!(o, Vec2::new(1.0, 0.0));
        let o = closest_offset_over_step(Vec2::ZERO, Vec2::ZERO, Vec2::new(3.0, 4.0), Vec2::new(3.0, 4.0));
        assert_eq!(o.norm(), 5.0);
    }
}
