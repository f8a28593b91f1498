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
pub(crate) const ESCAPE_DIRECTIONS: usize = 8;
/// Length of an escape band, m.
const ESCAPE_LENGTH_M: f64 = 1.0;

/// Bands kept from cycle to cycle: each cycle's candidates are written into the memory of
/// the last cycle's, so that building them allocates nothing once the pool has grown to the
/// most candidates and poses a cycle has needed.
#[derive(Debug, Default)]
pub struct BandPool {
    bands: Vec<Band>,
    len: usize,
}

impl BandPool {
    /// Forgets the bands (keeping their memory).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// The bands of this cycle.
    pub fn as_slice(&self) -> &[Band] {
        &self.bands[..self.len]
    }

    /// The same, to optimise in place.
    pub fn as_mut_slice(&mut self) -> &mut [Band] {
        &mut self.bands[..self.len]
    }

    /// A new band at the end, in recycled memory: `fill` writes all of it.
    pub fn push(&mut self, fill: impl FnOnce(&mut Band)) {
        self.push_from(0, |_, band| fill(band));
    }

    /// A new band at the end written by `fill` from band `i` of this cycle (if there is no
    /// band `i`, from an empty one).
    pub fn push_from(&mut self, i: usize, fill: impl FnOnce(&Band, &mut Band)) {
        if self.len == self.bands.len() {
            self.bands.push(Band::default());
        }
        let (before, after) = self.bands.split_at_mut(self.len);
        const EMPTY: &Band = &Band { poses: Vec::new(), dts: Vec::new() };
        fill(before.get(i).unwrap_or(EMPTY), &mut after[0]);
        self.len += 1;
    }
}

/// Appends the along-the-plan candidates other than the warm start to `pool`, whose first
/// band is the fresh one, along the plan.
pub fn plan_candidates(
    pool: &mut BandPool,
    p: &TebParams,
    forecast: &Forecast,
    now_s: f64,
    field: &DistanceField,
    robot_radius_m: f64,
    anyone_relevant: bool,
) {
    if !p.enable_homotopy_class_planning {
        return;
    }
    if anyone_relevant {
        pool.push_from(0, |fresh, yielding| {
            yielding.clone_from(fresh);
            yielding.dts.iter_mut().for_each(|dt| *dt *= 3.0);
        });
    }
    if let Some((at_m, clearance_m)) = nearest_threat(&pool.as_slice()[0], forecast, now_s, field) {
        let offset_m = clearance_m + p.dynamic_obstacle_dist + 2.0 * robot_radius_m;
        pool.push_from(0, |fresh, b| fresh.bent_into(at_m, offset_m, 1.0, b));
        pool.push_from(0, |fresh, b| fresh.bent_into(at_m, -offset_m, 1.0, b));
    }
}

/// Whether last cycle's band warm-starts this one: the robot is still near its start.
pub fn warm_starts(previous: &Band, robot: Pose2) -> bool {
    // (A distance that is not a number warm-starts, as it always has.)
    let d = previous.poses.first().map_or(f64::INFINITY, |p| p.position.distance(robot.position));
    previous.poses.len() >= 3 && (d < 1.0 || d.is_nan())
}

/// Last cycle's band, written into `band`, with its first pose moved to the robot and its
/// last to this cycle's local goal (where [`warm_starts`]).
pub fn warm_start(previous: &Band, robot: Pose2, local_goal: Pose2, band: &mut Band) {
    band.clone_from(previous);
    band.poses[0] = robot;
    let last = band.poses.len() - 1;
    band.poses[last] = local_goal;
}

/// Appends straight bands of [`ESCAPE_LENGTH_M`] from the robot to `pool`, each ending facing
/// away from it: first along `previous_rad` (the direction escaped in last cycle, if any),
/// then in [`ESCAPE_DIRECTIONS`] directions fixed in the world.
pub fn escape_bands(robot: Pose2, previous_rad: Option<f64>, p: &TebParams, pool: &mut BandPool) {
    let fixed = (0..ESCAPE_DIRECTIONS).map(|k| 2.0 * PI * k as f64 / ESCAPE_DIRECTIONS as f64);
    for heading in previous_rad.into_iter().chain(fixed) {
        let end = robot.position + Vec2::from_angle(heading) * ESCAPE_LENGTH_M;
        let speed = 0.5 * p.max_vel_x;
        pool.push(|band| {
            band.set_along(
                &[robot.position, end],
                robot.theta_rad,
                heading,
                speed * p.dt_ref,
                speed,
                p.min_samples,
                p.max_samples,
            )
        });
    }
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
