//! The two metrics of the paper's claim, *early* social maneuvers, from a recording.
//!
//! The lateral offset `ℓ_k` is the robot's distance from the straight line start → goal at
//! frame `k`. The threat at frame `k` is the smallest time to collision, at constant
//! velocities, between any person and the robot *as it would be on that line*: at the robot's
//! progress along the line (its position projected onto it), moving along it at the robot's
//! speed. Measured against the line rather than the robot itself, a robot that moved aside so
//! early that it was never on a collision course still has a moment at which the threat
//! appeared, and is credited for its offset then.
//!
//! | metric | definition |
//! |---|---|
//! | `early_deviation_m` | `ℓ_k` at the first frame whose threat drops below [`THREAT_TTC_S`] (NaN when it never does: nobody ever crossed the line's way) |
//! | `maneuver_lead_s` | time from the first frame with `ℓ_k` > [`DEVIATION_M`] to the frame of closest approach to any person; 0 when the robot had not deviated by then (NaN without people) |
//!
//! A robot that swerves at the last moment has `early_deviation_m ≈ 0` and a small lead; one
//! that moves aside as soon as it sees the conflict coming has both large. Both read the
//! straight line as the reference path, so in scenarios whose route must bend around walls
//! (a blind corner) they include that bend.

use socnav_core::Vec2;

use super::social::time_to_collision;
use crate::recording::Recording;

/// Time to collision below which a person counts as a threat, s.
pub const THREAT_TTC_S: f64 = 4.0;
/// Lateral offset that counts as a maneuver, m.
pub const DEVIATION_M: f64 = 0.2;

/// `(early_deviation_m, maneuver_lead_s)` of `rec` (a recording ends at the goal), given
/// each frame's lengths: `distances`, the robot's distance to each person (frame after frame,
/// in each frame's order of people), and `speeds`, the robot's speed in each frame.
pub fn early_maneuver(rec: &Recording, distances: &[f64], speeds: &[f64]) -> (f64, f64) {
    let h = &rec.header;
    let (start, goal) = (Vec2::from(h.robot_start), Vec2::from(h.goal));
    let dir = (goal - start).normalized_or_zero();
    let r = h.robot_radius_m;
    let offset = |p: Vec2| dir.cross(p - start).abs();
    let mut early = f64::NAN;
    let mut first_deviation_s = None;
    let mut closest: Option<(f64, f64)> = None; // (edge distance, time)
    let mut distances = distances.iter();
    for (f, &speed) in rec.frames.iter().zip(speeds) {
        let p = Vec2::new(f.robot.x, f.robot.y);
        let l = offset(p);
        if first_deviation_s.is_none() && l > DEVIATION_M {
            first_deviation_s = Some(f.t_s);
        }
        // The robot on the straight line, moving along it at its speed (taken once a frame,
        // and only while no threat has been seen).
        let on_line_moving = early.is_nan().then(|| (start + dir * (p - start).dot(dir), dir * speed));
        for (ped, &distance) in f.pedestrians.iter().zip(distances.by_ref()) {
            let q = Vec2::new(ped.x, ped.y);
            let edge = distance - r - ped.radius_m;
            if closest.is_none_or(|(d, _)| edge < d) {
                closest = Some((edge, f.t_s));
            }
            if let Some((on_line, along)) = on_line_moving.filter(|_| early.is_nan()) {
                let ttc = time_to_collision(q - on_line, Vec2::new(ped.vx, ped.vy) - along, r + ped.radius_m);
                if ttc.is_some_and(|t| t < THREAT_TTC_S) {
                    early = l;
                }
            }
        }
    }
    let lead = match (closest, first_deviation_s) {
        (None, _) => f64::NAN,
        (Some((_, t_close)), Some(t_dev)) if t_dev <= t_close => t_close - t_dev,
        (Some(_), _) => 0.0,
    };
    (early, lead)
}
