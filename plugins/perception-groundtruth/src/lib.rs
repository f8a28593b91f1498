//! `groundtruth` perception: the simulator's (or an external tracker's) agent states become
//! [`Tracks`](socnav_core::Tracks), and the known static map's ego-centred raster becomes the
//! local image. The oracle baseline every lidar pipeline is compared against.
//!
//! Parameters: `max_range_m` (agents farther from the robot are not reported, default 12 m)
//! and `position_std_m` (the covariance reported with each track, default 0.05 m).
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};
use socnav_core::geometry::farther_than;
use socnav_core::kind;
use socnav_core::{
    ConfigError, Observation, Perceived, Perception, PluginInfo, Registry, StageConfig, StageError,
};

/// Parameters of [`GroundTruthPerception`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GroundTruthParams {
    /// Agents farther than this from the robot are not reported, m.
    pub max_range_m: f64,
    /// Standard deviation written into each track's covariance, m.
    pub position_std_m: f64,
}

impl Default for GroundTruthParams {
    fn default() -> Self {
        Self { max_range_m: 12.0, position_std_m: 0.05 }
    }
}

/// Copies oracle agent states and the static map through.
#[derive(Debug)]
pub struct GroundTruthPerception {
    params: GroundTruthParams,
}

/// Largest `position_std_m`, m.
pub const MAX_POSITION_STD_M: f64 = 10.0;
/// Largest `max_range_m`, m.
pub const MAX_RANGE_M: f64 = 1000.0;

impl GroundTruthPerception {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let params: GroundTruthParams = cfg.parse()?;
        if params.max_range_m.is_nan() || params.max_range_m <= 0.0 {
            return Err(cfg.invalid(
                "max_range_m",
                format!("must be > 0, got {}", socnav_core::config::show_value(params.max_range_m)),
            ));
        }
        // The covariance is σ²: 1e300 would overflow to infinity and fault every tick.
        if !(params.position_std_m >= 0.0 && params.position_std_m <= MAX_POSITION_STD_M) {
            return Err(cfg.invalid(
                "position_std_m",
                format!(
                    "must be in [0, {MAX_POSITION_STD_M}] m, got {}",
                    socnav_core::config::show_value(params.position_std_m)
                ),
            ));
        }
        if params.max_range_m > MAX_RANGE_M {
            return Err(cfg.invalid(
                "max_range_m",
                format!(
                    "must be ≤ {MAX_RANGE_M} m, got {}",
                    socnav_core::config::show_value(params.max_range_m)
                ),
            ));
        }
        Ok(Self { params })
    }
}

impl Perception for GroundTruthPerception {
    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError> {
        let robot = obs.robot.pose.position;
        let var = self.params.position_std_m * self.params.position_std_m;
        out.tracks.clear();
        out.tracks.time_s = obs.ground_truth_agents.time_s;
        for a in obs.ground_truth_agents.as_slice() {
            if farther_than(a.position - robot, self.params.max_range_m) {
                continue;
            }
            let mut a = *a;
            a.position_cov_m2 = [var, 0.0, 0.0, var];
            out.tracks.push(a)?;
        }
        out.image.copy_from(&obs.static_map);
        Ok(())
    }
}

/// Registers `groundtruth`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Perception>(
        PluginInfo::new::<GroundTruthParams>("groundtruth", "oracle agent states and the known static map")
            .without_scan(),
        |cfg| Ok(Box::new(GroundTruthPerception::from_config(cfg)?)),
    );
}
