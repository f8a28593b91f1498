//! [`TebPlanner`]: optimises the candidate bands, keeps the cheapest one that is free of
//! collisions (with hysteresis for last cycle's class), and commands its first segment.

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::{
    normalize_angle, ConfigError, KinematicInput, KinematicPlanner, Kinematics, StageConfig, StageError,
    Vec2, VelocityCmd,
};

use crate::band::{plan_path, point_at, Band};
use crate::candidates::{plan_candidates, warm_start, warm_starts, BandPool};
use crate::optimizer::{ForecastBox, Scene, Workspace};
use crate::params::TebParams;

/// The Timed Elastic Band planner.
pub struct TebPlanner {
    params: TebParams,
    pub(crate) period_s: f64,
    pub(crate) field: Box<DistanceField>,
    /// The band chosen last cycle, if it is to warm-start this one (its memory kept either way).
    previous: Band,
    has_previous: bool,
    /// This cycle's candidate bands, in last cycle's memory.
    pub(crate) pool: BandPool,
    /// Each candidate's cost, and its index in `pool`, cheapest first (escape bands after
    /// the others, in the order tried).
    pub(crate) ranked: Vec<(f64, usize)>,
    /// When each ranked band first meets someone, from the last escape that weighed every
    /// way out (an escape kept up on last cycle's way leaves it as it was).
    pub(crate) first_contact_s: Vec<f64>,
    /// The robot standing where it is (escaping), kept for its memory.
    pub(crate) standing: Band,
    path: Vec<Vec2>,
    via: Vec<Vec2>,
    relevant: Vec<usize>,
    /// Every forecast person's box, by index (for the pedestrian terms' shortcut).
    boxes: Vec<ForecastBox>,
    workspace: Workspace,
    /// The direction escaped in last cycle, if the robot escaped.
    pub(crate) escape_heading_rad: Option<f64>,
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
            previous: Band::default(),
            has_previous: false,
            pool: BandPool::default(),
            ranked: Vec::new(),
            first_contact_s: Vec::new(),
            standing: Band::default(),
            path: Vec::new(),
            via: Vec::new(),
            relevant: Vec::new(),
            boxes: Vec::new(),
            workspace: Workspace::default(),
            escape_heading_rad: None,
        })
    }

    /// The band chosen last tick.
    pub fn band(&self) -> Option<&Band> {
        self.has_previous.then_some(&self.previous)
    }
}

impl KinematicPlanner for TebPlanner {
    fn reset(&mut self) {
        self.has_previous = false;
        self.escape_heading_rad = None;
    }

    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let robot = input.robot;
        let p = self.params.within(&robot.limits)?;
        let start = robot.pose.position;
        *out = VelocityCmd::ZERO;
        if robot.distance_to_goal_m() <= p.xy_goal_tolerance || !robot.pose.is_finite() {
            self.has_previous = false;
            return Ok(());
        }
        self.field.update(input.image, 128);
        plan_path(start, input.plan, robot.goal, p.max_global_plan_lookahead_dist, &mut self.path);
        let length_m = polyline_length_m(&self.path);
        if length_m < 1e-3 {
            return Ok(());
        }
        let goal_heading = {
            let n = self.path.len();
            (self.path[n - 1] - self.path[n - 2]).angle()
        };
        let speed = p.max_vel_x * 0.8;
        let mut pool = std::mem::take(&mut self.pool);
        pool.clear();
        pool.push(|fresh| {
            let ds = speed * p.dt_ref;
            fresh.set_along(
                &self.path,
                robot.pose.theta_rad,
                goal_heading,
                ds,
                speed,
                p.min_samples,
                p.max_samples,
            )
        });
        self.find_relevant_people(input, length_m, pool.as_slice()[0].duration(), p.max_vel_x);
        let anyone = !self.relevant.is_empty();
        plan_candidates(&mut pool, &p, input.forecast, robot.time_s, &self.field, robot.radius_m, anyone);
        let local_goal = *pool.as_slice()[0].poses.last().expect("a band has a goal");
        let mut warm_index = None;
        if std::mem::take(&mut self.has_previous) && warm_starts(&self.previous, robot.pose) {
            pool.push(|band| warm_start(&self.previous, robot.pose, local_goal, band));
            warm_index = Some(pool.as_slice().len() - 1);
        }

        let path = std::mem::take(&mut self.path);
        let mut ranked = std::mem::take(&mut self.ranked);
        ranked.clear();
        for (i, band) in pool.as_mut_slice().iter_mut().enumerate() {
            let mut cost = self.optimise(&p, band, &path, input);
            // Staying in last cycle's class wins unless another is clearly cheaper (teb's
            // selection_cost_hysteresis): switching sides every cycle is worse than either side.
            if Some(i) == warm_index {
                cost *= p.selection_cost_hysteresis;
            }
            if cost.is_finite() {
                ranked.push((cost, i));
            }
        }
        self.path = path;
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));

        // The cheapest band whose beginning is free of collisions (teb's feasibility check): a
        // soft-constraint optimum may still cut through a wall or a person.
        let bands = pool.as_slice();
        let mut chosen = ranked.iter().position(|&(_, i)| self.collides(&p, input, &bands[i]).is_none());
        let escaping = chosen.is_none();
        if escaping {
            chosen = self.escape(&p, input, &mut pool, &mut ranked);
        }
        let chosen_band = chosen.map(|k| ranked[k].1);
        self.ranked = ranked;
        self.pool = pool;
        let Some(index) = chosen_band else {
            // Standing still is the least bad: brake as hard as allowed, plan afresh next cycle.
            let v0 = robot.forward_speed_mps();
            let dv = p.acc_lim_x * self.period_s.max(0.05);
            *out = VelocityCmd::unicycle(v0.signum() * (v0.abs() - dv).max(0.0), 0.0);
            return Ok(());
        };
        let band = &self.pool.as_slice()[index];
        self.escape_heading_rad = escaping.then(|| {
            let n = band.poses.len();
            (band.poses[n - 1].position - band.poses[0].position).angle()
        });
        self.command_from_first_segment(&p, band, robot, out)?;

        // An escape band is not a plan to the goal, and a band that leaves a robot at rest
        // standing (its first segment collapsed onto the robot, or pointing backwards where
        // the base may not reverse) is a local minimum warm starting would keep: start afresh.
        let stuck = robot.forward_speed_mps().abs() < 0.05
            && Vec2::new(out.vx_mps, out.vy_mps).norm() < 0.01
            && length_m > 0.5;
        if !escaping && !stuck {
            self.previous.clone_from(band);
            self.has_previous = true;
        }
        Ok(())
    }
}

impl TebPlanner {
    /// The people who can come near the band within (twice) its duration.
    fn find_relevant_people(
        &mut self,
        input: &KinematicInput<'_>,
        length_m: f64,
        duration_s: f64,
        max_vel_x: f64,
    ) {
        let start = input.robot.pose.position;
        let reach_m = length_m + max_vel_x * (2.0 * duration_s + 1.0) + 1.5;
        self.relevant.clear();
        self.boxes.clear();
        for (j, a) in input.forecast.as_slice().iter().enumerate() {
            if a.comes_within(start, reach_m) {
                self.relevant.push(j);
            }
            self.boxes.push(ForecastBox::of(a));
        }
    }

    /// teb's outer loop on `band`: resize, spread the via-points along `via_path`, run
    /// Levenberg–Marquardt. Returns the final cost.
    pub(crate) fn optimise(
        &mut self,
        p: &TebParams,
        band: &mut Band,
        via_path: &[Vec2],
        input: &KinematicInput<'_>,
    ) -> f64 {
        let Self { field, via, relevant, boxes, workspace, .. } = self;
        let robot = input.robot;
        let length_m = polyline_length_m(via_path);
        let mut cost = f64::INFINITY;
        for _ in 0..p.no_outer_iterations {
            band.resize(p.dt_ref, p.dt_hysteresis, p.min_samples, p.max_samples);
            let n = band.poses.len();
            via.clear();
            via.extend((0..n).map(|i| point_at(via_path, length_m * i as f64 / (n - 1) as f64)));
            let scene = Scene {
                p,
                field,
                forecast: input.forecast,
                now_s: robot.time_s,
                relevant,
                boxes,
                radius_m: robot.radius_m,
                start_velocity: (robot.forward_speed_mps(), robot.omega_rad_s),
                via,
                holonomic: robot.kinematics == Kinematics::Holonomic,
            };
            cost = scene.optimize(band, p.no_inner_iterations, workspace);
        }
        cost
    }

    /// The command from the band's first segment, within the limits and the window the
    /// acceleration limit reaches in one period.
    fn command_from_first_segment(
        &self,
        p: &TebParams,
        band: &Band,
        robot: &socnav_core::RobotState,
        out: &mut VelocityCmd,
    ) -> Result<(), StageError> {
        let (a, b) = (band.poses[0], band.poses[1]);
        let dt = band.dts[0].max(1e-3);
        let d = (b.position - a.position).rotated(-a.theta_rad);
        let w = (normalize_angle(b.theta_rad - a.theta_rad) / dt).clamp(-p.max_vel_theta, p.max_vel_theta);
        let dv = p.acc_lim_x * self.period_s.max(0.05);
        *out = match robot.kinematics {
            Kinematics::Holonomic => {
                // The band's velocity in the body frame, within the speed limit and within
                // reach of the current velocity.
                let current = robot.velocity.rotated(-robot.pose.theta_rad);
                let wanted = (d * (1.0 / dt)).clamp_norm(p.max_vel_x);
                let v = current + (wanted - current).clamp_norm(dv);
                VelocityCmd { vx_mps: v.x, vy_mps: v.y, omega_rad_s: w }
            }
            Kinematics::Unicycle => {
                let v0 = robot.forward_speed_mps();
                let v = (d.x / dt).clamp(-p.max_vel_x_backwards, p.max_vel_x).clamp(v0 - dv, v0 + dv);
                // A band that starts backwards on a base that may not reverse: turn on the spot
                // towards where the band goes (its first pose 0.2 m away), which is what its
                // first segment cannot say.
                let reverse_forbidden = d.x < 0.0 && p.max_vel_x_backwards <= 0.0;
                let ahead = band.poses.iter().find(|q| q.position.distance(a.position) > 0.2);
                match ahead {
                    Some(q) if reverse_forbidden => {
                        let bearing = (q.position - a.position).rotated(-a.theta_rad).angle();
                        let turn = (2.0 * bearing).clamp(-p.max_vel_theta, p.max_vel_theta);
                        VelocityCmd::unicycle(v, turn)
                    }
                    _ => VelocityCmd::unicycle(v, w),
                }
            }
        };
        if !(out.vx_mps.is_finite() && out.vy_mps.is_finite() && out.omega_rad_s.is_finite()) {
            *out = VelocityCmd::ZERO;
            return Err(StageError::Failed("teb produced a non-finite command".into()));
        }
        Ok(())
    }
}

fn polyline_length_m(path: &[Vec2]) -> f64 {
    path.windows(2).map(|w| w[0].distance(w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::{Pose2, RobotState, StageKind};

    #[test]
    fn a_band_starting_backwards_turns_a_base_that_may_not_reverse_on_the_spot() {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let body = "plugin = \"teb\"\nmax_vel_x = 1.0\nmax_vel_theta = 2.0\nmax_vel_x_backwards = 0.0";
        let cfg = StageConfig::from_toml_str(StageKind::Kinematic, body, info).unwrap();
        let planner = TebPlanner::from_config(&cfg).unwrap();
        // The first segment steps 5 cm back without turning; the band then goes ahead-left.
        let band = Band {
            poses: vec![
                Pose2::new(0.0, 0.0, 0.0),
                Pose2::new(-0.05, 0.0, 0.0),
                Pose2::new(0.1, 0.5, 1.2),
                Pose2::new(0.3, 1.0, 1.2),
            ],
            dts: vec![0.5; 3],
        };
        let robot = RobotState { pose: Pose2::new(0.0, 0.0, 0.0), ..Default::default() };
        let mut out = VelocityCmd::ZERO;
        planner.command_from_first_segment(&planner.params, &band, &robot, &mut out).unwrap();
        assert!(out.vx_mps.abs() < 1e-12, "{out:?}");
        assert!(out.omega_rad_s > 1.0, "turns left, towards the band: {out:?}");
    }
}
