//! `[lidar]`: the simulated 360° planar lidar and its noise.

use serde::{Deserialize, Serialize};
use socnav_core::ConfigError;

use super::checks::Checks;

/// `[lidar]`: a 360° planar lidar at the robot's centre.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LidarSpec {
    /// Beams per revolution (≤ 1440).
    #[serde(default = "d_beams")]
    pub beams: usize,
    /// Maximum range, m.
    #[serde(default = "d_range_max")]
    pub range_max_m: f64,
    /// Minimum range, m.
    #[serde(default = "d_range_min")]
    pub range_min_m: f64,
    /// Standard deviation of Gaussian range noise, m.
    #[serde(default)]
    pub noise_std_m: f64,
    /// Probability that a beam returns nothing (NaN), per beam and scan.
    #[serde(default)]
    pub dropout_probability: f64,
    /// Probability that a beam at a depth edge returns a mixed pixel, a range between the
    /// two surfaces it straddles (see `sim::lidar`).
    #[serde(default)]
    pub mixed_pixel_probability: f64,
    /// Beam height above the floor, m (informational: what a detector sees: legs or torso).
    #[serde(default = "d_height")]
    pub height_m: f64,
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            beams: d_beams(),
            range_max_m: d_range_max(),
            range_min_m: d_range_min(),
            noise_std_m: 0.0,
            dropout_probability: 0.0,
            mixed_pixel_probability: 0.0,
            height_m: d_height(),
        }
    }
}

impl LidarSpec {
    pub(crate) fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        if self.beams == 0 || self.beams > socnav_core::MAX_BEAMS {
            return Err(c.error(
                "lidar.beams",
                format!("must be in 1..={}, got {}", socnav_core::MAX_BEAMS, self.beams),
            ));
        }
        c.positive_length("lidar.range_max_m", self.range_max_m)?;
        c.non_negative("lidar.range_min_m", self.range_min_m)?;
        c.non_negative("lidar.noise_std_m", self.noise_std_m)?;
        c.probability("lidar.mixed_pixel_probability", self.mixed_pixel_probability)?;
        c.probability("lidar.dropout_probability", self.dropout_probability)
    }
}

fn d_beams() -> usize {
    720
}
fn d_range_max() -> f64 {
    10.0
}
fn d_range_min() -> f64 {
    0.05
}
fn d_height() -> f64 {
    0.5
}
