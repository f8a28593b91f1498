//! `goal` social planner: the "no social module" baseline. The local plan is the straight line
//! from the robot towards its goal, timed at `speed_mps` and clipped at the goal, with a
//! constant σ. Every ablation needs it as the reference the social planners must beat.
//!
//! It ignores people entirely. With `avoid_obstacles = true` (the default) a straight line
//! that would cross a static obstacle of the local image is replaced by the shortest route
//! around it (A* on the image, see [`grid_route`]), as a global planner would provide in ROS;
//! `avoid_obstacles = false` gives the pure straight line.
#![warn(missing_docs)]

pub use socnav_algorithms::route_walk::walk_route;

use serde::{Deserialize, Serialize};
use socnav_core::kind;
use socnav_core::{
    ConfigError, LocalPlan, PluginInfo, Registry, SocialInput, SocialPlanner, StageConfig, StageError, Vec2,
    MAX_PLAN_POINTS,
};

use socnav_algorithms::grid_route::GridRouter;

/// Parameters of [`GoalPlanner`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GoalParams {
    /// Length of the plan in time, s.
    pub horizon_s: f64,
    /// Time between waypoints, s.
    pub dt_s: f64,
    /// Speed the plan is timed at, m/s.
    pub speed_mps: f64,
    /// σ written on every waypoint: how far a tracker may stray from the line, m.
    pub sigma_m: f64,
    /// Route around static obstacles of the local image instead of through them.
    pub avoid_obstacles: bool,
    /// Clearance the route keeps beyond the robot's radius, m.
    pub obstacle_margin_m: f64,
}

impl Default for GoalParams {
    fn default() -> Self {
        Self {
            horizon_s: 3.0,
            dt_s: 0.25,
            speed_mps: 1.0,
            sigma_m: 0.5,
            avoid_obstacles: true,
            obstacle_margin_m: 0.1,
        }
    }
}

/// Plans straight at the goal (around static obstacles when asked).
#[derive(Debug)]
pub struct GoalPlanner {
    params: GoalParams,
    points: usize,
    router: Box<GridRouter>,
    route: Vec<Vec2>,
}

impl GoalPlanner {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: GoalParams = cfg.parse()?;
        cfg.require_positive(&[("horizon_s", p.horizon_s), ("dt_s", p.dt_s), ("speed_mps", p.speed_mps)])?;
        cfg.require_non_negative(&[("sigma_m", p.sigma_m), ("obstacle_margin_m", p.obstacle_margin_m)])?;
        let points = (p.horizon_s / p.dt_s).round() as usize;
        if points == 0 || points > MAX_PLAN_POINTS {
            return Err(cfg.invalid(
                "horizon_s",
                format!("horizon_s / dt_s = {points} waypoints; must be in 1..={MAX_PLAN_POINTS}"),
            ));
        }
        Ok(Self { params: p, points, router: Box::default(), route: Vec::with_capacity(MAX_PLAN_POINTS * 4) })
    }
}

impl SocialPlanner for GoalPlanner {
    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        let robot = input.robot;
        let from = robot.pose.position;
        if self.params.avoid_obstacles {
            let clearance = robot.radius_m + self.params.obstacle_margin_m;
            self.router.route(input.image, from, robot.goal, clearance, &mut self.route);
        } else {
            self.route.clear();
            self.route.push(robot.goal);
        }
        let times = (1..=self.points).map(|k| k as f64 * self.params.dt_s);
        walk_route(robot, &self.route, self.params.speed_mps, times, self.params.sigma_m, out)?;
        Ok(())
    }
}

/// Registers `goal`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Social>(
        PluginInfo::new::<GoalParams>("goal", "straight line to the goal (no social module)"),
        |cfg| Ok(Box::new(GoalPlanner::from_config(cfg)?)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::{Forecast, OccupancyImage, Pose2, RobotState, StageKind, Tracks, Vec2};

    #[test]
    fn plan_runs_to_goal_and_stops_there() {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let cfg = StageConfig::from_toml_str(
            StageKind::Social,
            "plugin = \"goal\"\nspeed_mps = 1.0\ndt_s = 0.5\nhorizon_s = 3.0",
            info,
        )
        .unwrap();
        let mut g = GoalPlanner::from_config(&cfg).unwrap();
        let robot =
            RobotState { pose: Pose2::new(0.0, 0.0, 0.0), goal: Vec2::new(0.0, 2.0), ..Default::default() };
        let (tracks, forecast, image) = (Tracks::EMPTY, Forecast::EMPTY, OccupancyImage::EMPTY);
        let mut plan = LocalPlan::EMPTY;
        g.plan(&SocialInput::new(&robot, &tracks, &forecast, &image), &mut plan).unwrap();
        assert_eq!(plan.count, 6);
        assert_eq!(plan.points[0].position, Vec2::new(0.0, 0.5));
        assert_eq!(plan.last().unwrap().position, Vec2::new(0.0, 2.0));
        assert!((plan.points[0].heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // At the goal: every waypoint is the goal, no NaN.
        let at_goal =
            RobotState { pose: Pose2::new(0.0, 2.0, 0.3), goal: Vec2::new(0.0, 2.0), ..Default::default() };
        g.plan(&SocialInput::new(&at_goal, &tracks, &forecast, &image), &mut plan).unwrap();
        assert!(plan.as_slice().iter().all(|p| p.position == Vec2::new(0.0, 2.0) && p.heading_rad == 0.3));
    }
}
