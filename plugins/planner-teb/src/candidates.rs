//! The bands optimised each cycle. Along the plan: the straight band; the same band timed
//! slowly (passing behind a crossing person rather than ahead of them, the homotopy class in
//! time); bands bent left and right of the nearest person or obstacle (the classes in space);
//! and last cycle's band, re-anchored at the robot (warm start). When none of those is free of
//! collisions: short escape bands in every direction, so that a robot someone walks at gets
//! out of their way instead of stopping in it.

use std::f64::consts::PI;

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::{Forecast, Pose2, Vec2};

use crate::band::Band;
use crate::params::TebParams;

/// Directions tried by [`escape_bands`].
const ESCAPE_DIRECTIONS: usize = 8;
/// Length of an escape band, m.
const ESCAPE_LENGTH_M: f64 = 1.0;

/// The along-the-plan candidates other than the warm start: `fresh` first.
pub fn plan_candidates(
    fresh: &Band,
    p: &TebParams,
    forecast: &Forecast,
    now_s: f64,
    field: &DistanceField,
    robot_radius_m: f64,
    anyone_relevant: bool,
) -> Vec<Band> {
    let mut out = vec![fresh.clone()];
    if !p.enable_homotopy_class_planning {
        return out;
    }
    if anyone_relevant {
        let mut yielding = fresh.clone();
        yielding.dts.iter_mut().for_each(|dt| *dt *= 3.0);
        out.push(yielding);
    }
    if let Some((at_m, clearance_m)) = nearest_threat(fresh, forecast, now_s, field) {
        let offset_m = clearance_m + p.dynamic_obstacle_dist + 2.0 * robot_radius_m;
        out.push(fresh.bent(at_m, offset_m, 1.0));
        out.push(fresh.bent(at_m, -offset_m, 1.0));
    }
    out
}

/// Last cycle's band with its first pose moved to the robot and its last to this cycle's
/// local goal, if the robot is still near its start.
pub fn warm_start(previous: Band, robot: Pose2, local_goal: Pose2) -> Option<Band> {
    if previous.poses.len() < 3 || previous.poses[0].position.distance(robot.position) >= 1.0 {
        return None;
    }
    let mut band = previous;
    band.poses[0] = robot;
    let last = band.poses.len() - 1;
    band.poses[last] = local_goal;
    Some(band)
}

/// Straight bands of [`ESCAPE_LENGTH_M`] from the robot, each ending facing away from it: first
/// along `previous_rad` (the direction escaped in last cycle, if any), then in
/// [`ESCAPE_DIRECTIONS`] directions fixed in the world.
pub fn escape_bands(robot: Pose2, previous_rad: Option<f64>, p: &TebParams) -> Vec<Band> {
    let fixed = (0..ESCAPE_DIRECTIONS).map(|k| 2.0 * PI * k as f64 / ESCAPE_DIRECTIONS as f64);
    previous_rad
        .into_iter()
        .chain(fixed)
        .map(|heading| {
            let end = robot.position + Vec2::from_angle(heading) * ESCAPE_LENGTH_M;
            let speed = 0.5 * p.max_vel_x;
            Band::along(
                &[robot.position, end],
                robot.theta_rad,
                heading,
                speed * p.dt_ref,
                speed,
                p.min_samples,
                p.max_samples,
            )
        })
        .collect()
}

/// Arc length along `band` of the closest person (at the band's time) or obstacle, and its
/// clearance there, if closer than 1.5 m.
fn nearest_threat(band: &Band, forecast: &Forecast, now_s: f64, field: &DistanceField) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    let mut s_m = 0.0;
    for (i, pose) in band.poses.iter().enumerate() {
        if i > 0 {
            s_m += pose.position.distance(band.poses[i - 1].position);
        }
        let t_s = band.time_of(i);
        let mut d_m = field.distance_m(pose.position);
        for (j, a) in forecast.as_slice().iter().enumerate() {
            d_m = d_m.min(pose.position.distance(forecast.at_time(j, now_s, t_s).position) - a.radius_m);
        }
        if d_m.is_finite() && best.is_none_or(|(_, bd)| d_m < bd) {
            best = Some((s_m, d_m));
        }
    }
    best.filter(|(_, d)| *d < 1.5)
}
