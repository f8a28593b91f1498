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
    // Walk the polyline from → route[0] → … at speed_mps. The segment being walked has its
    // length and heading taken once, not at every point on it (the same values, so the same
    // plan bit for bit as taking them at each point: `tests` holds it to that).
    let mut seg_start = from;
    let mut seg = 0;
    let mut walked_before_seg = 0.0;
    let mut seg_len = route.first().map_or(0.0, |&end| from.distance(end));
    let mut seg_heading: Option<f64> = None;
    for t_s in times_s {
        let s = speed_mps * t_s;
        while seg < route.len() && walked_before_seg + seg_len < s {
            walked_before_seg += seg_len;
            seg_start = route[seg];
            seg += 1;
            seg_len = route.get(seg).map_or(0.0, |&end| seg_start.distance(end));
            seg_heading = None;
        }
        let (position, heading_rad) = match route.get(seg) {
            Some(&end) => {
                let frac =
                    if seg_len > 1e-12 { ((s - walked_before_seg) / seg_len).clamp(0.0, 1.0) } else { 1.0 };
                let heading = *seg_heading.get_or_insert_with(|| {
                    if seg_len > 1e-9 {
                        (end - seg_start).angle()
                    } else {
                        robot.pose.theta_rad
                    }
                });
                (seg_start.lerp(end, frac), heading)
            }
            None => {
                let last = *route.last().unwrap_or(&robot.goal);
                let heading = *seg_heading.get_or_insert_with(|| {
                    let before = if route.len() >= 2 { route[route.len() - 2] } else { from };
                    if last.distance(before) > 1e-9 {
                        (last - before).angle()
                    } else {
                        robot.pose.theta_rad
                    }
                });
                (last, heading)
            }
        };
        out.push(PlanPoint { t_s, position, heading_rad, sigma_m })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use socnav_core::Pose2;

    /// The walk as first written: every length and heading taken again at every point.
    fn walk_route_per_point(
        robot: &RobotState,
        route: &[Vec2],
        speed_mps: f64,
        times_s: &[f64],
        out: &mut LocalPlan,
    ) {
        let from = robot.pose.position;
        out.clear();
        out.time_s = robot.time_s;
        let (mut seg_start, mut seg, mut walked_before_seg) = (from, 0, 0.0);
        for &t_s in times_s {
            let s = speed_mps * t_s;
            while seg < route.len() && walked_before_seg + seg_start.distance(route[seg]) < s {
                walked_before_seg += seg_start.distance(route[seg]);
                seg_start = route[seg];
                seg += 1;
            }
            let (position, heading_rad) = match route.get(seg) {
                Some(&end) => {
                    let len = seg_start.distance(end);
                    let frac =
                        if len > 1e-12 { ((s - walked_before_seg) / len).clamp(0.0, 1.0) } else { 1.0 };
                    let heading = if len > 1e-9 { (end - seg_start).angle() } else { robot.pose.theta_rad };
                    (seg_start.lerp(end, frac), heading)
                }
                None => {
                    let last = *route.last().unwrap_or(&robot.goal);
                    let before = if route.len() >= 2 { route[route.len() - 2] } else { from };
                    let heading = if last.distance(before) > 1e-9 {
                        (last - before).angle()
                    } else {
                        robot.pose.theta_rad
                    };
                    (last, heading)
                }
            };
            out.push(PlanPoint { t_s, position, heading_rad, sigma_m: 0.3 }).unwrap();
        }
    }

    fn bits(plan: &LocalPlan) -> Vec<[u64; 4]> {
        let p = plan.as_slice();
        p.iter()
            .map(|q| {
                [q.t_s.to_bits(), q.position.x.to_bits(), q.position.y.to_bits(), q.heading_rad.to_bits()]
            })
            .collect()
    }

    proptest! {
        #[test]
        fn is_bit_for_bit_the_walk_that_measures_at_every_point(
            start in (-5.0f64..5.0, -5.0f64..5.0, -3.0f64..3.0),
            // Points on a coarse grid so that repeated points (zero-length segments) occur.
            route in proptest::collection::vec((-8i32..8, -8i32..8), 0..6),
            speed_mps in 0.0f64..2.0,
            dt_s in 0.05f64..1.0,
        ) {
            let robot = RobotState {
                pose: Pose2::new(start.0, start.1, start.2),
                goal: Vec2::new(3.0, 4.0),
                time_s: 7.5,
                ..RobotState::default()
            };
            let route: Vec<Vec2> = route.iter().map(|&(x, y)| Vec2::new(x as f64 * 0.5, y as f64 * 0.5)).collect();
            let times: Vec<f64> = (1..=12).map(|i| i as f64 * dt_s).collect();
            let (mut ours, mut reference) = (LocalPlan::default(), LocalPlan::default());
            walk_route(&robot, &route, speed_mps, times.iter().copied(), 0.3, &mut ours).unwrap();
            walk_route_per_point(&robot, &route, speed_mps, &times, &mut reference);
            prop_assert_eq!(bits(&ours), bits(&reference));
            prop_assert_eq!(ours.time_s, reference.time_s);
        }
    }
}
