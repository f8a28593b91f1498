//! `[scenario]`: the episode's name, time limit and time step.

use serde::{Deserialize, Serialize};
use socnav_core::config::show_value;
use socnav_core::ConfigError;

use super::checks::Checks;

/// Longest episode a scenario may ask for, s.
pub const MAX_DURATION_S: f64 = 3600.0;
/// Shortest simulation step, s.
pub const MIN_DT_S: f64 = 1e-3;

/// `[scenario]`: name, duration and time step.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioMeta {
    /// Scenario name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Time limit; the episode is a timeout past it, s.
    pub duration_s: f64,
    /// Simulation step, s.
    #[serde(default = "d_dt")]
    pub dt_s: f64,
    /// Whether pedestrians see and avoid the robot (CrowdNav's "invisible robot" when false).
    #[serde(default)]
    pub robot_visible: bool,
}

impl ScenarioMeta {
    pub(crate) fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.positive("scenario.duration_s", self.duration_s)?;
        if self.duration_s > MAX_DURATION_S {
            return Err(c.error(
                "scenario.duration_s",
                format!("must be ≤ {MAX_DURATION_S} s (one hour), got {}", show_value(self.duration_s)),
            ));
        }
        c.positive("scenario.dt_s", self.dt_s)?;
        if !(MIN_DT_S..=1.0).contains(&self.dt_s) {
            return Err(c.error(
                "scenario.dt_s",
                format!("must be in [{MIN_DT_S}, 1] s, got {}", show_value(self.dt_s)),
            ));
        }
        Ok(())
    }
}

fn d_dt() -> f64 {
    0.1
}
