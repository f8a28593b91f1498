//! The distance from a point to the local plan beyond the nearest waypoint's σ, DWA's path
//! term, and a lower bound of it near a point (for ruling samples out before their roll-out).

use socnav_core::geometry::nearest_point_on_segment;
use socnav_core::{LocalPlan, Vec2};

/// Distance from `q` to the plan polyline (starting at the robot), less the σ of the
/// nearest waypoint, never negative.
///
/// The nearest segment is the first whose distance is least. Squared distances (no root)
/// find the few that can be: a segment whose square exceeds the least square by more than a
/// relative 1e-9 (and an absolute `f64::MIN_POSITIVE`, for squares that underflow) is
/// farther by far more than the distances' rounding; only the others get their distance,
/// in order, compared as before — the same segment, distance and σ, bit for bit, as taking
/// every segment's distance (`plan_deviation_is_the_nearest_segments_bit_for_bit`).
pub fn plan_deviation(start: Vec2, plan: &LocalPlan, q: Vec2) -> f64 {
    let pts = plan.as_slice();
    if pts.is_empty() {
        return 0.0;
    }
    // From `q` to each segment's nearest point: its square picks the candidates, its
    // length (`closest_point_on_segment`'s distance, the same expression) decides.
    let mut offsets = [Vec2::ZERO; socnav_core::MAX_PLAN_POINTS];
    let least = segment_offsets(start, plan, q, &mut offsets);
    let candidate = least * (1.0 + 1e-9) + f64::MIN_POSITIVE;
    let mut best = (f64::INFINITY, 0.0);
    for (offset, wp) in offsets.iter().zip(pts) {
        if offset.norm_squared() <= candidate {
            let d = offset.norm();
            if d < best.0 {
                best = (d, wp.sigma_m);
            }
        }
    }
    (best.0 - best.1).max(0.0)
}

/// A lower bound of [`plan_deviation`] at any point within `slack_m` of `q` (with
/// rounding to spare): each segment's distance moves by at most `slack_m`, so the nearest
/// segment there is one of those within `2·slack_m` of the nearest here, and its σ is
/// taken off.
pub fn plan_deviation_at_least(start: Vec2, plan: &LocalPlan, q: Vec2, slack_m: f64) -> f64 {
    let pts = plan.as_slice();
    if pts.is_empty() {
        return 0.0;
    }
    let mut offsets = [Vec2::ZERO; socnav_core::MAX_PLAN_POINTS];
    let least = segment_offsets(start, plan, q, &mut offsets).sqrt();
    let mut bound = f64::INFINITY;
    for (offset, wp) in offsets.iter().zip(pts) {
        let d = offset.norm_squared().sqrt();
        if d <= least + 2.0 * slack_m {
            bound = bound.min(d - slack_m - wp.sigma_m);
        }
    }
    bound.max(0.0)
}

/// Writes into `offsets` the vector from each plan segment's nearest point to `q` (the plan
/// starting at `start`) and returns the least squared length.
fn segment_offsets(
    start: Vec2,
    plan: &LocalPlan,
    q: Vec2,
    offsets: &mut [Vec2; socnav_core::MAX_PLAN_POINTS],
) -> f64 {
    let mut least = f64::INFINITY;
    let mut prev = start;
    for (offset, wp) in offsets.iter_mut().zip(plan.as_slice()) {
        *offset = q - nearest_point_on_segment(q, prev, wp.position);
        least = least.min(offset.norm_squared());
        prev = wp.position;
    }
    least
}
