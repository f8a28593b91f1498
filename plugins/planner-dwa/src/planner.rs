//! [`DwaPlanner`]: the dynamic window, the sampling loop and the recovery behaviour.

use socnav_core::{
    normalize_angle, ConfigError, KinematicInput, KinematicPlanner, Kinematics, StageConfig, StageError,
    VelocityCmd, MAX_AGENTS,
};

use crate::choice::{choose, window, Axis, SampleWindow};
use crate::params::DwaParams;
use crate::people::PeopleSamples;
use crate::scoring::{relevant_agents, Scene, Score};
use crate::sight::{visible_along_plan_m, SightRule};
use socnav_algorithms::distance_field::DistanceField;

/// The Dynamic Window Approach local planner.
#[derive(Debug)]
pub struct DwaPlanner {
    params: DwaParams,
    period_s: f64,
    field: Box<DistanceField>,
    last_score: Option<Score>,
    /// The command chosen last tick (`None` after a reset or a recovery): its nearest sample
    /// is scored first.
    last_cmd: Option<VelocityCmd>,
    recovering_ticks: u32,
    relevant: [u8; MAX_AGENTS],
    people: PeopleSamples,
}

impl DwaPlanner {
    /// Builds the planner from its TOML table; the control period is the pipeline's.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            params: DwaParams::from_config(cfg)?,
            period_s: cfg.pipeline().period_s(),
            field: Box::default(),
            last_score: None,
            last_cmd: None,
            recovering_ticks: 0,
            relevant: [0; MAX_AGENTS],
            people: PeopleSamples::default(),
        })
    }

    /// Parameters in use.
    pub fn params(&self) -> &DwaParams {
        &self.params
    }

    /// Score of the trajectory chosen last tick, if one was admissible.
    pub fn last_score(&self) -> Option<Score> {
        self.last_score
    }

    /// Consecutive ticks without an admissible trajectory.
    pub fn recovering_ticks(&self) -> u32 {
        self.recovering_ticks
    }
}

impl KinematicPlanner for DwaPlanner {
    fn reset(&mut self) {
        self.last_score = None;
        self.last_cmd = None;
        self.recovering_ticks = 0;
    }

    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let robot = input.robot;
        let mut within = self.params.within(&robot.limits)?;
        if within.sight_stop_margin_m >= 0.0 {
            let visible_m = visible_along_plan_m(robot, input.plan, input.scan, input.tracks);
            let p = &within;
            let rule = SightRule {
                margin_m: p.sight_stop_margin_m,
                accel_mps2: p.acc_lim_x,
                reaction_s: p.sight_reaction_s,
                person_speed_mps: p.sight_person_speed_mps,
                creep_mps: p.sight_creep_mps,
            };
            let cap = rule.speed_mps(visible_m);
            within.max_vel_x = within.max_vel_x.min(cap);
            within.min_vel_x = within.min_vel_x.min(within.max_vel_x);
        }
        let p = &within;
        if robot.distance_to_goal_m() <= p.xy_goal_tolerance {
            *out = VelocityCmd::ZERO;
            self.last_score = None;
            return Ok(());
        }
        self.field.update(input.image, 128);

        let body_v = robot.velocity.rotated(-robot.pose.theta_rad);
        let dt = self.period_s;
        let (vx_lo, vx_hi) = window(body_v.x, p.acc_lim_x, dt, p.min_vel_x, p.max_vel_x);
        let (w_lo, w_hi) = window(robot.omega_rad_s, p.acc_lim_theta, dt, -p.max_vel_theta, p.max_vel_theta);
        let holonomic = robot.kinematics == Kinematics::Holonomic && p.vy_samples > 1;
        let (vy_lo, vy_hi) =
            if holonomic { window(body_v.y, p.acc_lim_y, dt, p.min_vel_y, p.max_vel_y) } else { (0.0, 0.0) };
        let vy_n = if holonomic { p.vy_samples } else { 1 };

        let local_goal = input.plan.last().map_or(robot.goal, |wp| wp.position);
        let n_relevant =
            relevant_agents(p, robot.pose.position, robot.radius_m, input.forecast, &mut self.relevant);
        let scene = Scene {
            p,
            start: robot.pose,
            radius_m: robot.radius_m,
            field: &self.field,
            start_clearance_m: self.field.distance_m(robot.pose.position),
            start_clearance_interpolated_m: self.field.interpolated_distance_m(robot.pose.position),
            forecast: input.forecast,
            relevant: &self.relevant[..n_relevant],
            plan: input.plan,
            local_goal,
            goal: robot.goal,
        };

        // No sample moves faster than the window's corner (a conservative bound for the cull).
        let reach_mps =
            socnav_core::geometry::hypot(vx_lo.abs().max(vx_hi.abs()), vy_lo.abs().max(vy_hi.abs()))
                * (1.0 + 1e-9);
        self.people.begin_tick(robot.pose.position, robot.time_s, reach_mps);
        let sampled = SampleWindow {
            vx: Axis { lo: vx_lo, hi: vx_hi, n: p.vx_samples },
            vy: Axis { lo: vy_lo, hi: vy_hi, n: vy_n },
            omega: Axis { lo: w_lo, hi: w_hi, n: p.vth_samples },
        };
        let best = choose(&scene, &mut self.people, &sampled, self.last_cmd.as_ref());
        self.last_cmd = best.map(|(_, cmd)| cmd);
        match best {
            Some((score, cmd)) => {
                *out = cmd;
                self.last_score = Some(score);
                self.recovering_ticks = 0;
            }
            None => {
                // Nothing admissible: brake, and turn in place towards the plan.
                let target = (local_goal - robot.pose.position).angle();
                let err = normalize_angle(target - robot.pose.theta_rad);
                let w = (2.0 * err)
                    .clamp(w_lo.min(0.0).max(-p.max_vel_theta), w_hi.max(0.0).min(p.max_vel_theta));
                *out = VelocityCmd {
                    vx_mps: vx_lo.min(0.0).max(p.min_vel_x.min(0.0)).max(0.0),
                    vy_mps: 0.0,
                    omega_rad_s: w,
                };
                self.last_score = None;
                self.recovering_ticks += 1;
            }
        }
        if !(out.vx_mps.is_finite() && out.vy_mps.is_finite() && out.omega_rad_s.is_finite()) {
            return Err(StageError::Failed(format!("dwa produced a non-finite command {out:?}")));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::{
        Forecast, ForecastPoint, LaserScan, LocalPlan, OccupancyImage, PlanPoint, Pose2, RobotState,
        StageKind, Tracks, Vec2,
    };

    fn planner(extra: &str) -> DwaPlanner {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        // Every limit set here (ROS's defaults, 1 m/s forward): the robots below state none.
        let limits =
            "max_vel_x = 1.0\nmax_vel_theta = 1.0\nacc_lim_x = 2.5\nacc_lim_y = 2.5\nacc_lim_theta = 3.2";
        let body = format!("plugin = \"dwa\"\n{limits}\nvx_samples = 6\n{extra}");
        DwaPlanner::from_config(&StageConfig::from_toml_str(StageKind::Kinematic, &body, info).unwrap())
            .unwrap()
    }

    fn straight_plan(from: Vec2, to: Vec2) -> LocalPlan {
        let mut plan = LocalPlan::EMPTY;
        for k in 1..=12 {
            let s = k as f64 / 12.0;
            plan.push(PlanPoint {
                t_s: k as f64 * 0.25,
                position: from.lerp(to, s),
                heading_rad: 0.0,
                sigma_m: 0.0,
            })
            .unwrap();
        }
        plan
    }

    fn command(
        dwa: &mut DwaPlanner,
        robot: &RobotState,
        plan: &LocalPlan,
        forecast: &Forecast,
        image: &OccupancyImage,
    ) -> VelocityCmd {
        let (tracks, scan) = (Tracks::EMPTY, LaserScan::EMPTY);
        let input = KinematicInput { robot, plan, tracks: &tracks, forecast, image, scan: &scan };
        let mut out = VelocityCmd::ZERO;
        dwa.command(&input, &mut out).unwrap();
        out
    }

    #[test]
    fn drives_straight_at_a_free_goal() {
        let mut dwa = planner("");
        let robot = RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            velocity: Vec2::new(0.5, 0.0),
            goal: Vec2::new(5.0, 0.0),
            radius_m: 0.3,
            ..Default::default()
        };
        let cmd = command(
            &mut dwa,
            &robot,
            &straight_plan(Vec2::ZERO, Vec2::new(3.0, 0.0)),
            &Forecast::EMPTY,
            &OccupancyImage::EMPTY,
        );
        assert!(cmd.vx_mps > 0.5, "{cmd:?}");
        assert!(cmd.omega_rad_s.abs() < 1e-9, "{cmd:?}");
    }

    #[test]
    fn turns_away_from_an_oncoming_pedestrian() {
        let mut dwa = planner("");
        let robot = RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            velocity: Vec2::new(0.8, 0.0),
            goal: Vec2::new(8.0, 0.0),
            radius_m: 0.3,
            ..Default::default()
        };
        let mut forecast = Forecast::EMPTY;
        forecast.dt_s = 0.4;
        let a = forecast.push_agent(1, Vec2::new(2.5, 0.05), 0.3).unwrap();
        for k in 1..=12 {
            a.push(ForecastPoint { position: Vec2::new(2.5 - k as f64 * 0.4, 0.05), sigma_m: 0.0 }).unwrap();
        }
        let cmd = command(
            &mut dwa,
            &robot,
            &straight_plan(Vec2::ZERO, Vec2::new(3.0, 0.0)),
            &forecast,
            &OccupancyImage::EMPTY,
        );
        assert!(cmd.omega_rad_s.abs() > 0.05, "kept straight into the pedestrian: {cmd:?}");
    }

    #[test]
    fn never_drives_into_a_wall_and_recovers_without_nan() {
        let mut dwa = planner("");
        let mut image = OccupancyImage::EMPTY;
        image.reshape(40, 40, 0.1, Vec2::new(-2.0, -2.0)).unwrap();
        for y in 0..40 {
            image.cells[y * 40 + 24] = 255; // wall at x ∈ [0.4, 0.5)
        }
        let robot = RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            velocity: Vec2::ZERO,
            goal: Vec2::new(1.5, 0.0),
            radius_m: 0.3,
            ..Default::default()
        };
        let cmd = command(
            &mut dwa,
            &robot,
            &straight_plan(Vec2::ZERO, Vec2::new(1.5, 0.0)),
            &Forecast::EMPTY,
            &image,
        );
        assert!(cmd.vx_mps < 0.11, "{cmd:?}");
        assert!(cmd.vx_mps.is_finite() && cmd.omega_rad_s.is_finite());
    }

    #[test]
    fn stops_at_goal_and_handles_empty_plan() {
        let mut dwa = planner("");
        let at_goal = RobotState {
            pose: Pose2::new(1.0, 1.0, 0.0),
            goal: Vec2::new(1.0, 1.0),
            radius_m: 0.3,
            ..Default::default()
        };
        assert_eq!(
            command(&mut dwa, &at_goal, &LocalPlan::EMPTY, &Forecast::EMPTY, &OccupancyImage::EMPTY),
            VelocityCmd::ZERO
        );
        let away = RobotState { goal: Vec2::new(4.0, 1.0), ..at_goal };
        let cmd = command(&mut dwa, &away, &LocalPlan::EMPTY, &Forecast::EMPTY, &OccupancyImage::EMPTY);
        assert!(cmd.vx_mps > 0.0);
    }

    #[test]
    fn the_base_limits_what_the_parameters_leave_open_and_narrows_what_they_set() {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let body = "plugin = \"dwa\"\nmax_vel_x = 2.0\nvx_samples = 6";
        let mut dwa =
            DwaPlanner::from_config(&StageConfig::from_toml_str(StageKind::Kinematic, body, info).unwrap())
                .unwrap();
        let mut robot = RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            velocity: Vec2::new(0.5, 0.0),
            goal: Vec2::new(5.0, 0.0),
            radius_m: 0.3,
            ..Default::default()
        };
        let (plan, forecast) = (straight_plan(robot.pose.position, robot.goal), Forecast::EMPTY);
        let (tracks, scan, image) = (Tracks::EMPTY, LaserScan::EMPTY, OccupancyImage::EMPTY);
        let input = |robot: &RobotState| {
            let robot = *robot;
            move |dwa: &mut DwaPlanner| {
                let i = KinematicInput {
                    robot: &robot,
                    plan: &plan,
                    tracks: &tracks,
                    forecast: &forecast,
                    image: &image,
                    scan: &scan,
                };
                let mut out = VelocityCmd::ZERO;
                dwa.command(&i, &mut out).map(|()| out)
            }
        };
        // The turn rate and accelerations are left to the base, which states none: a clear error.
        let err = input(&robot)(&mut dwa).unwrap_err().to_string();
        assert!(err.contains("`max_vel_theta` is left to the base"), "{err}");
        // A slow base: the command stays within its 0.6 m/s although the parameters allow 2.
        robot.limits = socnav_core::BaseLimits {
            max_speed_mps: 0.6,
            max_reverse_mps: 0.0,
            max_omega_rad_s: 2.0,
            max_accel_mps2: 1.5,
            max_alpha_rad_s2: 4.0,
        };
        let cmd = input(&robot)(&mut dwa).unwrap();
        assert!(cmd.vx_mps > 0.5 && cmd.vx_mps <= 0.6 + 1e-12, "{cmd:?}");
    }
}
