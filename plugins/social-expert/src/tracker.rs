//! `plan-tracker` kinematic stage: follows a timed local plan with the expert's
//! [`TrackingLaw`] and nothing else — no obstacle or pedestrian checks of its own. It is the
//! executor the expert's roll-outs assume, so the expert's safety carries over to the base;
//! behind any other social planner use DWA or TEB.

use serde::{Deserialize, Serialize};
use socnav_core::{ConfigError, KinematicInput, KinematicPlanner, StageConfig, StageError, VelocityCmd};

use crate::tracking::{plan_position_at, TrackingLaw};

/// Parameters of [`PlanTracker`]; keep them equal to the expert's.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerParams {
    /// How far ahead on the timed plan the tracker aims, s (0.1–3).
    pub lookahead_s: f64,
    /// Largest speed, m/s (0.01–5), narrowed each tick to the base's (`RobotState::limits`).
    pub max_speed_mps: f64,
    /// Largest turn rate, rad/s (0.01–10), narrowed each tick to the base's.
    pub max_omega_rad_s: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        let e = crate::ExpertParams::default();
        Self {
            lookahead_s: e.lookahead_s,
            max_speed_mps: e.max_speed_mps,
            max_omega_rad_s: e.max_omega_rad_s,
        }
    }
}

/// Follows the plan's timed waypoints.
#[derive(Debug)]
pub struct PlanTracker {
    law: TrackingLaw,
}

impl PlanTracker {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: TrackerParams = cfg.parse()?;
        for (key, v, lo, hi) in [
            ("lookahead_s", p.lookahead_s, 0.1, 3.0),
            ("max_speed_mps", p.max_speed_mps, 0.01, 5.0),
            ("max_omega_rad_s", p.max_omega_rad_s, 0.01, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(cfg.invalid(
                    key,
                    format!("must be in {lo}..={hi}, got {}", socnav_core::config::show_value(v)),
                ));
            }
        }
        let law = TrackingLaw {
            lookahead_s: p.lookahead_s,
            max_speed_mps: p.max_speed_mps,
            max_omega_rad_s: p.max_omega_rad_s,
        };
        Ok(Self { law })
    }
}

impl KinematicPlanner for PlanTracker {
    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let robot = input.robot;
        let since_plan_s = (robot.time_s - input.plan.time_s).max(0.0);
        *out = match plan_position_at(input.plan.as_slice(), since_plan_s + self.law.lookahead_s) {
            Some(carrot) => self.law.within(&robot.limits).command(robot.kinematics, robot.pose, carrot),
            None => VelocityCmd::ZERO,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::{
        Forecast, LaserScan, LocalPlan, OccupancyImage, PlanPoint, Pose2, RobotState, Tracks, Vec2,
    };

    #[test]
    fn it_stops_without_a_plan_and_aims_lookahead_ahead_on_one() {
        let mut t =
            PlanTracker { law: TrackingLaw { lookahead_s: 0.5, max_speed_mps: 1.0, max_omega_rad_s: 2.0 } };
        let robot = RobotState { time_s: 2.0, pose: Pose2::new(0.0, 0.0, 0.0), ..Default::default() };
        let (tracks, forecast, image, scan) =
            (Tracks::EMPTY, Forecast::EMPTY, OccupancyImage::EMPTY, LaserScan::EMPTY);
        let mut plan = LocalPlan::EMPTY;
        let mut input = |plan: &LocalPlan| {
            let mut out = VelocityCmd::unicycle(9.0, 9.0);
            let i = KinematicInput {
                robot: &robot,
                plan,
                tracks: &tracks,
                forecast: &forecast,
                image: &image,
                scan: &scan,
            };
            t.command(&i, &mut out).unwrap();
            out
        };
        assert_eq!(input(&plan), VelocityCmd::ZERO);
        plan.time_s = 2.0;
        for k in 1..=10 {
            let t_s = k as f64 * 0.1;
            plan.push(PlanPoint { t_s, position: Vec2::new(0.8 * t_s, 0.0), heading_rad: 0.0, sigma_m: 0.1 })
                .unwrap();
        }
        // 0.5 s ahead the plan is at 0.4 m: 0.8 m/s straight on.
        let cmd = input(&plan);
        assert!((cmd.vx_mps - 0.8).abs() < 1e-9 && cmd.omega_rad_s.abs() < 1e-12, "{cmd:?}");
    }

    #[test]
    fn a_base_slower_than_the_plan_caps_the_command() {
        let mut t =
            PlanTracker { law: TrackingLaw { lookahead_s: 0.5, max_speed_mps: 1.0, max_omega_rad_s: 2.0 } };
        let mut robot = RobotState { time_s: 0.0, pose: Pose2::new(0.0, 0.0, 0.0), ..Default::default() };
        robot.limits.max_speed_mps = 0.5;
        let mut plan = LocalPlan::EMPTY;
        for k in 1..=10 {
            let t_s = k as f64 * 0.1;
            plan.push(PlanPoint { t_s, position: Vec2::new(0.9 * t_s, 0.0), heading_rad: 0.0, sigma_m: 0.1 })
                .unwrap();
        }
        let (tracks, forecast, image, scan) =
            (Tracks::EMPTY, Forecast::EMPTY, OccupancyImage::EMPTY, LaserScan::EMPTY);
        let input = KinematicInput {
            robot: &robot,
            plan: &plan,
            tracks: &tracks,
            forecast: &forecast,
            image: &image,
            scan: &scan,
        };
        let mut out = VelocityCmd::ZERO;
        t.command(&input, &mut out).unwrap();
        // The plan asks 0.9 m/s; the base allows 0.5.
        assert!((out.vx_mps - 0.5).abs() < 1e-12, "{out:?}");
    }
}
