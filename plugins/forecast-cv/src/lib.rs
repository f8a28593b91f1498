//! `constant-velocity` forecaster: every agent keeps its current velocity,
//! `p(t) = p0 + v·t`, with σ growing linearly in time and faster for faster walkers,
//! `σ(t) = sigma0_m + (sigma_growth_mps + sigma_growth_per_speed·|v|)·t`
//! (a walker's heading is uncertain; a person standing still mostly stays put). `sigma0_m`,
//! the σ of where the person is now, is raised to the track's own position σ when that is
//! larger (a lidar track coasting behind someone is less sure where it is).
//! The standard baseline of pedestrian forecasting (and a strong one on ETH/UCY).
#![warn(missing_docs)]

use socnav_core::kind;
use socnav_core::{
    ConfigError, Forecast, Forecaster, PluginInfo, Registry, RobotState, StageConfig, StageError, Tracks,
};

use socnav_algorithms::extrapolation::ConstantVelocity;
pub use socnav_algorithms::extrapolation::ConstantVelocityParams;

/// The `constant-velocity` forecaster: the [`ConstantVelocity`] model, every tick.
#[derive(Debug)]
pub struct ConstantVelocityForecaster(ConstantVelocity);

impl ConstantVelocityForecaster {
    /// Parses and validates its table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Ok(Self(ConstantVelocity::from_config(cfg)?))
    }

    /// The model.
    pub fn model(&self) -> &ConstantVelocity {
        &self.0
    }
}

impl Forecaster for ConstantVelocityForecaster {
    fn forecast(
        &mut self,
        _robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        self.0.extrapolate(tracks, true, out)
    }
}

/// `static`: everybody stays where they are (zero velocity), σ = `sigma0_m`. The "no
/// forecasting" ablation: planners then avoid people only where they are now.
#[derive(Debug)]
pub struct StaticForecaster {
    inner: ConstantVelocity,
}

impl StaticForecaster {
    /// Builds the stage from its TOML table (same parameters as `constant-velocity`).
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Ok(Self { inner: ConstantVelocity::from_config(cfg)? })
    }
}

impl Forecaster for StaticForecaster {
    fn forecast(
        &mut self,
        _robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        self.inner.extrapolate(tracks, false, out)
    }
}

/// Registers `constant-velocity` and `static`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Forecaster>(
        PluginInfo::new::<ConstantVelocityParams>(
            "static",
            "people stay where they are (the no-forecast ablation)",
        ),
        |cfg| Ok(Box::new(StaticForecaster::from_config(cfg)?)),
    );
    r.add::<kind::Forecaster>(
        PluginInfo::new::<ConstantVelocityParams>(
            "constant-velocity",
            "constant-velocity extrapolation, σ growing linearly",
        ),
        |cfg| Ok(Box::new(ConstantVelocityForecaster::from_config(cfg)?)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::{StageKind, TrackedAgent, Vec2};

    fn build(body: &str) -> Result<ConstantVelocityForecaster, ConfigError> {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let cfg = StageConfig::from_toml_str(
            StageKind::Forecaster,
            &format!("plugin = \"constant-velocity\"\n{body}"),
            info,
        )?;
        ConstantVelocityForecaster::from_config(&cfg)
    }

    #[test]
    fn extrapolates_linearly() {
        let mut f = build("horizon_s = 2.0\ndt_s = 0.5").unwrap();
        let mut tracks = Tracks::EMPTY;
        tracks
            .push(TrackedAgent {
                id: 3,
                position: Vec2::new(1.0, 2.0),
                velocity: Vec2::new(1.0, -0.5),
                radius_m: 0.3,
                ..Default::default()
            })
            .unwrap();
        let mut out = Forecast::EMPTY;
        f.forecast(&RobotState::default(), &tracks, &mut out).unwrap();
        let a = &out.as_slice()[0];
        assert_eq!(a.count, 4);
        assert_eq!(a.points()[3].position, Vec2::new(3.0, 1.0));
        // |v| = √1.25: σ(0.5) = 0.05 + (0.05 + 0.2·1.118…)·0.5.
        let expected = 0.05 + (0.05 + 0.2 * 1.25f64.sqrt()) * 0.5;
        assert!((a.points()[0].sigma_m - expected).abs() < 1e-12);
        // A track 0.4 m unsure of where it is starts from that σ; one surer than sigma0_m
        // (ground truth's 0.05 m) changes nothing.
        tracks.agents[0].position_cov_m2 = [0.16, 0.0, 0.0, 0.01];
        f.forecast(&RobotState::default(), &tracks, &mut out).unwrap();
        let sigma = out.as_slice()[0].points()[0].sigma_m;
        assert!((sigma - (expected - 0.05 + 0.4)).abs() < 1e-12, "{sigma}");
        tracks.agents[0].position_cov_m2 = [0.0025, 0.0, 0.0, 0.0025];
        f.forecast(&RobotState::default(), &tracks, &mut out).unwrap();
        assert!((out.as_slice()[0].points()[0].sigma_m - expected).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters_with_location() {
        let err = build("horizon_s = -1.0").unwrap_err().to_string();
        assert!(err.contains("`forecaster.horizon_s`") && err.contains(":3:1:"), "{err}");
        let err = build("dt_s = 0.01").unwrap_err().to_string();
        assert!(err.contains("exceeds"), "{err}");
        let err = build("horizon = 3.0").unwrap_err().to_string();
        assert!(err.contains("unknown field `horizon`"), "{err}");
    }
}
