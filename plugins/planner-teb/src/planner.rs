//! [`TebPlanner`]: band candidates (homotopy classes), warm start, and the command from the
//! first band segment.

use socnav_core::distance_field::DistanceField;
use socnav_core::{
    normalize_angle, ConfigError, KinematicInput, KinematicPlanner, Kinematics, StageConfig, StageError,
    Vec2, VelocityCmd,
};

use crate::band::{plan_path, point_at, Band};
use crate::optimizer::Scene;
use crate::params::TebParams;

/// The Timed Elastic Band planner.
pub struct TebPlanner {
    params: TebParams,
    period_s: f64,
    field: Box<DistanceField>,
    previous: Option<Band>,
    path: Vec<Vec2>,
    via: Vec<Vec2>,
    relevant: Vec<usize>,
    last_cost: f64,
    previous_was_kept: bool,
}

impl std::fmt::Debug for TebPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TebPlanner").field("params", &self.params).finish_non_exhaustive()
    }
}

impl TebPlanner {
    /// Builds the planner from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            params: TebParams::from_config(cfg)?,
            period_s: cfg.pipeline().period_s(),
            field: Box::default(),
            previous: None,
            path: Vec::new(),
            via: Vec::new(),
            relevant: Vec::new(),
            last_cost: f64::NAN,
            previous_was_kept: false,
        })
    }

    /// Cost of the band chosen last tick.
    pub fn last_cost(&self) -> f64 {
        self.last_cost
    }

    /// The band chosen last tick.
    pub fn band(&self) -> Option<&Band> {
        self.previous.as_ref()
    }
}

impl KinematicPlanner for TebPlanner {
    fn reset(&mut self) {
        self.previous = None;
    }

    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let robot = input.robot;
        let p = self.params.clone();
        let start = robot.pose.position;
        if robot.distance_to_goal_m() <= p.xy_goal_tolerance || !robot.pose.is_finite() {
            *out = VelocityCmd::ZERO;
            self.previous = None;
            return Ok(());
        }
        self.field.update(input.image, 128);
        plan_path(start, input.plan, robot.goal, p.max_global_plan_lookahead_dist, &mut self.path);
        let length: f64 = self.path.windows(2).map(|w| w[0].distance(w[1])).sum();
        if length < 1e-3 {
            *out = VelocityCmd::ZERO;
            return Ok(());
        }
        let goal_heading = {
            let n = self.path.len();
            (self.path[n - 1] - self.path[n - 2]).angle()
        };
        let speed = p.max_vel_x * 0.8;
        let fresh = Band::along(
            &self.path,
            robot.pose.theta_rad,
            goal_heading,
            speed * p.dt_ref,
            speed,
            p.min_samples,
            p.max_samples,
        );

        // People who can come near the band within its duration.
        let horizon = fresh.duration() * 2.0 + 1.0;
        self.relevant.clear();
        for (j, a) in input.forecast.as_slice().iter().enumerate() {
            let near = std::iter::once(a.start)
                .chain(a.points().iter().map(|q| q.position))
                .any(|q| q.distance(start) <= length + p.max_vel_x * horizon + 1.5);
            if near {
                self.relevant.push(j);
            }
        }

        // Candidates: the straight band, bands bent left and right around the nearest threat,
        // and last tick's band re-anchored at the robot (warm start).
        let mut candidates = vec![fresh.clone()];
        if p.enable_homotopy_class_planning {
            if let Some((at, clearance)) = nearest_threat(&fresh, input, &self.field) {
                let offset = clearance + p.dynamic_obstacle_dist + 2.0 * robot.radius_m;
                candidates.push(fresh.bent(at, offset, 1.0));
                candidates.push(fresh.bent(at, -offset, 1.0));
            }
        }
        self.previous_was_kept = false;
        if let Some(mut prev) = self.previous.take() {
            if prev.poses.len() >= 3 && prev.poses[0].position.distance(start) < 1.0 {
                self.previous_was_kept = true;
                prev.poses[0] = robot.pose;
                let last = prev.poses.len() - 1;
                prev.poses[last] = *fresh.poses.last().expect("band has a goal");
                candidates.push(prev);
            }
        }

        let v0 = robot.forward_speed_mps();
        let warm_index = if self.previous_was_kept { candidates.len() - 1 } else { usize::MAX };
        let mut best: Option<(f64, Band)> = None;
        for (ci, mut band) in candidates.into_iter().enumerate() {
            let mut cost = f64::INFINITY;
            for _ in 0..p.no_outer_iterations {
                band.resize(p.dt_ref, p.dt_hysteresis, p.min_samples, p.max_samples);
                self.via.clear();
                let n = band.poses.len();
                for i in 0..n {
                    self.via.push(point_at(&self.path, length * i as f64 / (n - 1) as f64));
                }
                let scene = Scene {
                    p: &p,
                    field: &self.field,
                    forecast: input.forecast,
                    relevant: &self.relevant,
                    radius_m: robot.radius_m,
                    start_velocity: (v0, robot.omega_rad_s),
                    via: &self.via,
                };
                cost = scene.optimize(&mut band, p.no_inner_iterations);
            }
            // Staying in last cycle's class wins unless another is clearly cheaper (TEB's
            // selection_cost_hysteresis): switching sides every cycle is worse than either side.
            if ci == warm_index {
                cost *= p.selection_cost_hysteresis;
            }
            if cost.is_finite() && best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, band));
            }
        }
        let Some((cost, band)) = best else {
            *out = VelocityCmd::ZERO;
            return Ok(());
        };
        self.last_cost = cost;

        // The command from the first segment, within the limits and the reachable window.
        let (a, b) = (band.poses[0], band.poses[1]);
        let dt = band.dts[0].max(1e-3);
        let d = (b.position - a.position).rotated(-a.theta_rad);
        let w = (normalize_angle(b.theta_rad - a.theta_rad) / dt).clamp(-p.max_vel_theta, p.max_vel_theta);
        let dv = p.acc_lim_x * self.period_s.max(0.05);
        let v = (d.x / dt).clamp(-p.max_vel_x_backwards, p.max_vel_x).clamp(v0 - dv, v0 + dv);
        *out = match robot.kinematics {
            Kinematics::Holonomic => VelocityCmd { vx_mps: v, vy_mps: d.y / dt, omega_rad_s: w },
            Kinematics::Unicycle => VelocityCmd::unicycle(v, w),
        };
        if !(out.vx_mps.is_finite() && out.vy_mps.is_finite() && out.omega_rad_s.is_finite()) {
            *out = VelocityCmd::ZERO;
            return Err(StageError::Failed("teb produced a non-finite command".into()));
        }
        // A band whose first segment has collapsed onto the robot while it stands still is a
        // local minimum that warm starting would keep forever: start the next cycle afresh.
        let first_step = band.poses[0].position.distance(band.poses[1].position);
        let stuck = v0.abs() < 0.05 && first_step < 0.02 && length > 0.5;
        self.previous = if stuck { None } else { Some(band) };
        Ok(())
    }
}

/// Arc length along `band` of the closest person (at the band's time) or obstacle, and its
/// clearance there.
fn nearest_threat(band: &Band, input: &KinematicInput<'_>, field: &DistanceField) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    let mut s = 0.0;
    for (i, pose) in band.poses.iter().enumerate() {
        if i > 0 {
            s += pose.position.distance(band.poses[i - 1].position);
        }
        let t = band.time_of(i);
        let mut d = field.distance_m(pose.position);
        for a in input.forecast.as_slice() {
            d = d.min(pose.position.distance(a.at(t, input.forecast.dt_s).position) - a.radius_m);
        }
        if d.is_finite() && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((s, d));
        }
    }
    best.filter(|(_, d)| *d < 1.5)
}
