//! DWA parameters. Names and defaults follow ROS `dwa_local_planner` / `base_local_planner`
//! and `costmap_2d`'s inflation layer; the pedestrian terms are socnav's.

use serde::{Deserialize, Serialize};
use socnav_core::config::show_value;
use socnav_core::{BaseLimits, ConfigError, StageConfig, StageError};

/// Parameters of [`DwaPlanner`](crate::DwaPlanner).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DwaParams {
    /// Largest forward speed, m/s; by default (`inf`) the base's (`RobotState::limits`), which
    /// a value here may only narrow.
    pub max_vel_x: f64,
    /// Smallest forward speed (negative allows reversing, as far as the base reverses), m/s.
    pub min_vel_x: f64,
    /// Largest lateral speed (holonomic bases, within the base's speed), m/s.
    pub max_vel_y: f64,
    /// Smallest lateral speed (holonomic bases, within the base's speed), m/s.
    pub min_vel_y: f64,
    /// Largest turn rate, rad/s; by default the base's.
    pub max_vel_theta: f64,
    /// Forward acceleration limit, m/s²; by default the base's.
    pub acc_lim_x: f64,
    /// Lateral acceleration limit, m/s²; by default the base's.
    pub acc_lim_y: f64,
    /// Angular acceleration limit, rad/s²; by default the base's.
    pub acc_lim_theta: f64,
    /// Forward-simulation time of each sample, s.
    pub sim_time: f64,
    /// Step between simulated points, m.
    pub sim_granularity: f64,
    /// Step between simulated headings, rad.
    pub angular_sim_granularity: f64,
    /// Forward-speed samples.
    pub vx_samples: usize,
    /// Lateral-speed samples (1 = none; holonomic bases only).
    pub vy_samples: usize,
    /// Turn-rate samples.
    pub vth_samples: usize,
    /// Weight of the distance to the local plan.
    pub path_distance_bias: f64,
    /// Weight of the distance to the local goal.
    pub goal_distance_bias: f64,
    /// Weight of the static obstacle cost (0–254 scale).
    pub occdist_scale: f64,
    /// Weight of the worst predicted intrusion into a pedestrian's space (253+ scale).
    pub peddist_scale: f64,
    /// Weight of the mean pedestrian comfort (inflation) cost (0–252 scale).
    pub ped_comfort_scale: f64,
    /// Weight of going slower than `max_vel_x`.
    pub speed_bias: f64,
    /// Weight of |ω| (discourages spinning).
    pub twirling_scale: f64,
    /// Distance ahead of the trajectory end used for the goal term, m.
    pub forward_point_distance: f64,
    /// Exponential decay rate of the inflation cost, 1/m.
    pub cost_scaling_factor: f64,
    /// Distance beyond which obstacles cost nothing, m.
    pub inflation_radius: f64,
    /// Extra personal space kept around pedestrians (an intrusion starts here), m.
    pub ped_margin_m: f64,
    /// Pedestrian inflation: decay rate, 1/m.
    pub ped_cost_scaling_factor: f64,
    /// Pedestrian inflation: cost-free beyond this gap, m.
    pub ped_inflation_radius: f64,
    /// How many forecast σ are added to a pedestrian's radius.
    pub ped_sigma_scale: f64,
    /// Pedestrian intrusions are looked for up to this time, the robot braking to a stop
    /// after the simulated trajectory, s.
    pub ped_horizon_s: f64,
    /// Largest σ that inflates a pedestrian, m (far-future σ would block the whole room).
    pub ped_sigma_cap_m: f64,
    /// Later pedestrian costs are discounted by exp(−t / ped_time_constant_s).
    pub ped_time_constant_s: f64,
    /// After `sim_time`, people are checked against the robot braking to a stop (Fox et al.'s
    /// admissibility) and, with this on, also against it keeping its arc: a trajectory is
    /// admissible when either way out stays clear, so a swerve around someone coming the
    /// other way is not judged as if the robot would stop in their path. Off: braking only.
    pub ped_arc_escape: bool,
    /// Within this distance of the goal the robot stops, m.
    pub xy_goal_tolerance: f64,
    /// Speed within sight (`crate::sight`): the robot keeps the speed from which it stops
    /// this far short of the first point of its plan hidden behind an obstacle, m; negative
    /// (the default): off.
    pub sight_stop_margin_m: f64,
    /// The slowest speed within sight, m/s (so the robot still moves to where it can see).
    pub sight_creep_mps: f64,
    /// How fast someone hidden may come out towards the robot, m/s.
    pub sight_person_speed_mps: f64,
    /// The robot's reaction time within sight, s.
    pub sight_reaction_s: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        Self {
            max_vel_x: f64::INFINITY,
            min_vel_x: 0.0,
            max_vel_y: 0.0,
            min_vel_y: 0.0,
            max_vel_theta: f64::INFINITY,
            acc_lim_x: f64::INFINITY,
            acc_lim_y: f64::INFINITY,
            acc_lim_theta: f64::INFINITY,
            sim_time: 1.7,
            sim_granularity: 0.025,
            angular_sim_granularity: 0.1,
            vx_samples: 3,
            vy_samples: 1,
            vth_samples: 20,
            path_distance_bias: 32.0,
            goal_distance_bias: 24.0,
            occdist_scale: 0.01,
            peddist_scale: 1.0,
            ped_comfort_scale: 0.02,
            speed_bias: 0.0,
            twirling_scale: 0.0,
            forward_point_distance: 0.325,
            cost_scaling_factor: 10.0,
            inflation_radius: 0.55,
            ped_margin_m: 0.2,
            ped_cost_scaling_factor: 3.0,
            ped_inflation_radius: 1.2,
            ped_sigma_scale: 1.5,
            ped_horizon_s: 3.0,
            ped_sigma_cap_m: 1.0,
            ped_time_constant_s: 1.0,
            ped_arc_escape: false,
            xy_goal_tolerance: 0.1,
            sight_stop_margin_m: -1.0,
            sight_creep_mps: 0.3,
            sight_person_speed_mps: 1.3,
            sight_reaction_s: 0.3,
        }
    }
}

/// Largest number of samples per axis and of simulated points per trajectory.
pub const MAX_SAMPLES_PER_AXIS: usize = 64;
/// Largest number of points one trajectory is simulated with.
pub const MAX_SIM_STEPS: usize = 400;
/// Longest `ped_horizon_s`, s: the people check's cost grows with it, and forecasts (at most
/// 32 points) end long before.
pub const MAX_PED_HORIZON_S: f64 = 20.0;
/// Longest `sim_time` (a trajectory's length), s.
pub const MAX_SIM_TIME_S: f64 = 10.0;
/// Fastest `max_vel_x` / `-min_vel_x` / `max_vel_y`, m/s, and `max_vel_theta`, rad/s, a
/// configuration may ask for (a mobile robot, not a typo of units).
pub const MAX_SPEED: f64 = 20.0;

impl DwaParams {
    /// Parses and validates the stage table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: DwaParams = cfg.parse()?;
        cfg.require_limits(&p.base_limits())?;
        let positive = [
            ("sim_time", p.sim_time),
            ("sim_granularity", p.sim_granularity),
            ("angular_sim_granularity", p.angular_sim_granularity),
            ("cost_scaling_factor", p.cost_scaling_factor),
            ("ped_cost_scaling_factor", p.ped_cost_scaling_factor),
            ("ped_time_constant_s", p.ped_time_constant_s),
            ("ped_horizon_s", p.ped_horizon_s),
        ];
        cfg.require_positive(&positive)?;
        if p.sim_time > MAX_SIM_TIME_S {
            return Err(cfg.invalid(
                "sim_time",
                format!("must be ≤ {MAX_SIM_TIME_S} s, got {}", socnav_core::config::show_value(p.sim_time)),
            ));
        }
        if p.ped_horizon_s > MAX_PED_HORIZON_S {
            return Err(cfg.invalid(
                "ped_horizon_s",
                format!(
                    "must be ≤ {MAX_PED_HORIZON_S} s, got {}",
                    socnav_core::config::show_value(p.ped_horizon_s)
                ),
            ));
        }
        for (key, v) in [
            ("max_vel_x", p.max_vel_x),
            ("min_vel_x", -p.min_vel_x),
            ("max_vel_y", p.max_vel_y.abs()),
            ("min_vel_y", p.min_vel_y.abs()),
            ("max_vel_theta", p.max_vel_theta),
        ] {
            if v > MAX_SPEED && v.is_finite() {
                return Err(cfg.invalid(
                    key,
                    format!("magnitude must be ≤ {MAX_SPEED}, got {}", socnav_core::config::show_value(v)),
                ));
            }
        }
        let non_negative = [
            ("path_distance_bias", p.path_distance_bias),
            ("goal_distance_bias", p.goal_distance_bias),
            ("occdist_scale", p.occdist_scale),
            ("peddist_scale", p.peddist_scale),
            ("ped_comfort_scale", p.ped_comfort_scale),
            ("speed_bias", p.speed_bias),
            ("twirling_scale", p.twirling_scale),
            ("forward_point_distance", p.forward_point_distance),
            ("inflation_radius", p.inflation_radius),
            ("ped_margin_m", p.ped_margin_m),
            ("ped_inflation_radius", p.ped_inflation_radius),
            ("ped_sigma_scale", p.ped_sigma_scale),
            ("ped_sigma_cap_m", p.ped_sigma_cap_m),
            ("xy_goal_tolerance", p.xy_goal_tolerance),
            ("sight_creep_mps", p.sight_creep_mps),
            ("sight_person_speed_mps", p.sight_person_speed_mps),
            ("sight_reaction_s", p.sight_reaction_s),
        ];
        cfg.require_non_negative(&non_negative)?;
        if !(p.min_vel_x <= p.max_vel_x && p.min_vel_x.is_finite()) {
            return Err(cfg.invalid(
                "min_vel_x",
                format!("must be ≤ max_vel_x ({}), got {}", p.max_vel_x, p.min_vel_x),
            ));
        }
        if !(p.min_vel_y <= p.max_vel_y && p.min_vel_y.is_finite() && p.max_vel_y.is_finite()) {
            return Err(cfg.invalid(
                "min_vel_y",
                format!("must be ≤ max_vel_y ({}), got {}", p.max_vel_y, p.min_vel_y),
            ));
        }
        for (key, n) in
            [("vx_samples", p.vx_samples), ("vy_samples", p.vy_samples), ("vth_samples", p.vth_samples)]
        {
            if n == 0 || n > MAX_SAMPLES_PER_AXIS {
                return Err(cfg.invalid(key, format!("must be in 1..={MAX_SAMPLES_PER_AXIS}, got {n}")));
            }
        }
        if let Some(why) = p.too_many_steps() {
            return Err(cfg.invalid("sim_granularity", why));
        }
        Ok(p)
    }

    /// The limits a base states, by key (`+∞`: the base's).
    fn base_limits(&self) -> [(&'static str, f64); 5] {
        [
            ("max_vel_x", self.max_vel_x),
            ("max_vel_theta", self.max_vel_theta),
            ("acc_lim_x", self.acc_lim_x),
            ("acc_lim_y", self.acc_lim_y),
            ("acc_lim_theta", self.acc_lim_theta),
        ]
    }

    /// Why a trajectory would need more than [`MAX_SIM_STEPS`] points (limits left to the base
    /// are checked once the base states them).
    fn too_many_steps(&self) -> Option<String> {
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let steps = (finite(self.max_vel_x).max(-self.min_vel_x) * self.sim_time / self.sim_granularity)
            .max(finite(self.max_vel_theta) * self.sim_time / self.angular_sim_granularity);
        (steps > MAX_SIM_STEPS as f64).then(|| {
            format!(
                "sim_time / granularity needs {} points per trajectory; at most {MAX_SIM_STEPS}",
                show_value(steps.ceil())
            )
        })
    }

    /// These parameters within what the base can do: every limit narrowed to the base's
    /// (`RobotState::limits`). An error when a limit is left to a base that states none, or
    /// when the base's limits need more trajectory points than allowed. No allocation unless
    /// it fails.
    pub fn within(&self, base: &BaseLimits) -> Result<DwaParams, StageError> {
        let mut p = self.clone();
        p.max_vel_x = p.max_vel_x.min(base.max_speed_mps);
        p.min_vel_x = p.min_vel_x.max(-base.max_reverse_mps).min(p.max_vel_x);
        p.max_vel_y = p.max_vel_y.min(base.max_speed_mps);
        p.min_vel_y = p.min_vel_y.max(-base.max_speed_mps).min(p.max_vel_y);
        p.max_vel_theta = p.max_vel_theta.min(base.max_omega_rad_s);
        p.acc_lim_x = p.acc_lim_x.min(base.max_accel_mps2);
        p.acc_lim_y = p.acc_lim_y.min(base.max_accel_mps2);
        p.acc_lim_theta = p.acc_lim_theta.min(base.max_alpha_rad_s2);
        BaseLimits::require_stated(&p.base_limits())?;
        match p.too_many_steps() {
            Some(why) => Err(StageError::InvalidInput(format!("within the base's limits, {why}"))),
            None => Ok(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::StageKind;

    fn parse(extra: &str) -> Result<DwaParams, ConfigError> {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let body = format!("plugin = \"dwa\"\n{extra}");
        DwaParams::from_config(&StageConfig::from_toml_str(StageKind::Kinematic, &body, info).unwrap())
    }

    #[test]
    fn values_that_would_hang_or_mislead_are_refused_with_their_own_key() {
        let err = parse("ped_horizon_s = 1e9").unwrap_err().to_string();
        assert!(err.contains("`kinematic.ped_horizon_s`") && err.contains("≤ 20"), "{err}");
        let err = parse("max_vel_x = 1e300").unwrap_err().to_string();
        assert!(err.contains("`kinematic.max_vel_x`"), "{err}");
        let err = parse("sim_time = 1e300").unwrap_err().to_string();
        assert!(err.contains("`kinematic.sim_time`") && err.contains("got 1e300"), "{err}");
        assert!(parse("ped_horizon_s = 4.0").is_ok());
    }
}
