//! Constant-velocity extrapolation: every agent keeps its current velocity,
//! `p(t) = p0 + v·t`, with σ growing linearly in time and faster for faster walkers,
//! `σ(t) = sigma0_m + (sigma_growth_mps + sigma_growth_per_speed·|v|)·t`; `sigma0_m` is raised
//! to the track's own position σ when that is larger. The `constant-velocity` and `static`
//! forecasters are this model; the LSTM forecaster falls back on it for short tracks.

use serde::{Deserialize, Serialize};
use socnav_core::{
    ConfigError, Forecast, ForecastPoint, StageConfig, StageError, Tracks, MAX_FORECAST_POINTS,
};

/// Parameters of [`ConstantVelocity`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ConstantVelocityParams {
    /// How far ahead to predict, s.
    pub horizon_s: f64,
    /// Time between predicted points, s.
    pub dt_s: f64,
    /// σ of the first instant, m.
    pub sigma0_m: f64,
    /// Growth of σ per second of horizon, m/s.
    pub sigma_growth_mps: f64,
    /// Extra growth of σ per second and per m/s of the agent's speed (dimensionless).
    pub sigma_growth_per_speed: f64,
}

impl Default for ConstantVelocityParams {
    fn default() -> Self {
        // 12 × 0.4 s: the ETH/UCY prediction horizon.
        Self {
            horizon_s: 4.8,
            dt_s: 0.4,
            sigma0_m: 0.05,
            sigma_growth_mps: 0.05,
            sigma_growth_per_speed: 0.2,
        }
    }
}

/// Extrapolates every track at constant velocity.
#[derive(Debug)]
pub struct ConstantVelocity {
    params: ConstantVelocityParams,
    points: usize,
}

impl ConstantVelocity {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Self::new(cfg.parse()?, cfg)
    }

    /// Builds the stage from parameters read elsewhere (a forecaster that falls back on
    /// constant velocity); errors name the keys of `cfg`.
    pub fn new(p: ConstantVelocityParams, cfg: &StageConfig) -> Result<Self, ConfigError> {
        cfg.require_positive(&[("dt_s", p.dt_s)])?;
        if !(p.horizon_s >= p.dt_s && p.horizon_s.is_finite()) {
            return Err(cfg.invalid("horizon_s", format!("must be ≥ dt_s ({}), got {}", p.dt_s, p.horizon_s)));
        }
        let points = (p.horizon_s / p.dt_s).round() as usize;
        if points > MAX_FORECAST_POINTS {
            return Err(cfg.invalid(
                "horizon_s",
                format!(
                    "horizon_s / dt_s = {points} points exceeds the {MAX_FORECAST_POINTS} a Forecast holds"
                ),
            ));
        }
        cfg.require_non_negative(&[
            ("sigma0_m", p.sigma0_m),
            ("sigma_growth_mps", p.sigma_growth_mps),
            ("sigma_growth_per_speed", p.sigma_growth_per_speed),
        ])?;
        Ok(Self { params: p, points })
    }

    /// Points per agent forecast.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The parameters.
    pub fn params(&self) -> &ConstantVelocityParams {
        &self.params
    }
}

impl ConstantVelocity {
    /// Writes the forecast; with `moving == false` every agent stays put and σ stays at
    /// `sigma0_m` (the `static` forecaster).
    pub fn extrapolate(&self, tracks: &Tracks, moving: bool, out: &mut Forecast) -> Result<(), StageError> {
        let p = &self.params;
        out.clear();
        out.time_s = tracks.time_s;
        out.dt_s = p.dt_s;
        for a in tracks.as_slice() {
            let (velocity, growth) = if moving {
                (a.velocity, p.sigma_growth_mps + p.sigma_growth_per_speed * a.velocity.norm())
            } else {
                (socnav_core::Vec2::ZERO, 0.0)
            };
            let sigma_now_m = p.sigma0_m.max(a.position_sigma_m());
            let f = out.push_agent(a.id, a.position, a.radius_m)?;
            for k in 1..=self.points {
                let t = k as f64 * p.dt_s;
                f.push(ForecastPoint {
                    position: a.position + velocity * t,
                    sigma_m: sigma_now_m + growth * t,
                })?;
            }
        }
        Ok(())
    }
}
