//! [`walk_route`]: a timed local plan walking a route at a given speed.

use socnav_core::{CapacityError, LocalPlan, PlanPoint, RobotState, Vec2};

/// Writes `out`: the polyline robot → `route[0]` → … walked at `speed_mps`, one point per
/// time in `times_s` (s after now), each with σ `sigma_m`; past the route's end the plan
/// stays at its last point. The `goal` planner's plan, and the `cnn-cnp` planner's fallback.
pub fn walk_route(
    robot: &RobotState,
    route: &[Vec2],
    speed_mps: f64,
    times_s: impl IntoIterator<Item = f64>,
    sigma_m: f64,
    out: &mut LocalPlan,
) -> Result<(), CapacityError> {
    let from = robot.pose.position;
    out.clear();
    out.time_s = robot.time_s;
    // Walk the polyline from → route[0] → … at speed_mps.
    let mut seg_start = from;
    let mut seg = 0;
    let mut walked_before_seg = 0.0;
    for t_s in times_s {
        let s = speed_mps * t_s;
        while seg < route.len() && walked_before_seg + seg_start.distance(route[seg]) < s {
            walked_before_seg += seg_start.distance(route[seg]);
            seg_start = route[seg];
            seg += 1;
        }
        let (position, heading_rad) = match route.get(seg) {
            Some(&end) => {
                let len = seg_start.distance(end);
                let frac = if len > 1e-12 { ((s - walked_before_seg) / len).clamp(0.0, 1.0) } else { 1.0 };
                let dir = end - seg_start;
                let heading = if len > 1e-9 { dir.angle() } else { robot.pose.theta_rad };
                (seg_start.lerp(end, frac), heading)
            }
            None => {
                let last = *route.last().unwrap_or(&robot.goal);
                let before = if route.len() >= 2 { route[route.len() - 2] } else { from };
                let heading =
                    if last.distance(before) > 1e-9 { (last - before).angle() } else { robot.pose.theta_rad };
                (last, heading)
            }
        };
        out.push(PlanPoint { t_s, position, heading_rad, sigma_m })?;
    }
    Ok(())
}
