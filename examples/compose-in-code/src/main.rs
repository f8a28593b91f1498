//! Compose a pipeline in code: load `configs/pipelines/default.toml`, register an extra
//! forecaster written right here, swap it in for the TOML's one, and compare both on the
//! same seeds of the circle crossing.
//!
//! Run from the repository root: `cargo run -p socnav-example-compose-in-code`.

use std::path::Path;

use socnav_core::kind;
use socnav_core::{
    ConfigError, Executor, Forecast, ForecastPoint, Forecaster, PipelineConfig, PluginInfo, RobotState,
    StageConfig, StageError, StageKind, Tracks,
};
use socnav_sim::episode::{run_episode, EpisodeOptions};
use socnav_sim::Scenario;

/// A deliberately naive forecaster: everybody stays where they are.
struct StandStill {
    points: usize,
    dt_s: f64,
}

#[derive(serde::Serialize, serde::Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
struct StandStillParams {
    horizon_s: f64,
}

impl StandStill {
    fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: StandStillParams = cfg.parse()?;
        let horizon_s = if p.horizon_s == 0.0 { 4.8 } else { p.horizon_s };
        if horizon_s < 0.0 {
            return Err(cfg.invalid("horizon_s", format!("must be > 0, got {horizon_s}")));
        }
        Ok(Self { points: 12, dt_s: horizon_s / 12.0 })
    }
}

impl Forecaster for StandStill {
    fn forecast(&mut self, _r: &RobotState, tracks: &Tracks, out: &mut Forecast) -> Result<(), StageError> {
        out.time_s = tracks.time_s;
        out.dt_s = self.dt_s;
        for a in tracks.as_slice() {
            let f = out.push_agent(a.id, a.position, a.radius_m)?;
            for _ in 0..self.points {
                f.push(ForecastPoint { position: a.position, sigma_m: 0.1 })?;
            }
        }
        Ok(())
    }
}

fn main() -> anyhow::Result<()> {
    let mut registry = socnav_builtins::builtin_registry();
    registry.add::<kind::Forecaster>(
        PluginInfo::new::<StandStillParams>("stand-still", "people stay put"),
        |cfg| Ok(Box::new(StandStill::from_config(cfg)?)),
    );
    let scenario = Scenario::load(Path::new("configs/scenarios/circle_crossing.toml"))?;
    let base = PipelineConfig::load(Path::new("configs/pipelines/default.toml"))?;
    let mut naive = base.clone();
    *naive.stage_mut(StageKind::Forecaster) = StageConfig::from_toml_str(
        StageKind::Forecaster,
        "plugin = \"stand-still\"\nhorizon_s = 4.8",
        base.info(),
    )?;
    for (label, cfg) in [("constant-velocity", &base), ("stand-still", &naive)] {
        let mut exec = Executor::from_config(cfg, &registry)?;
        let (mut ok, mut collisions) = (0, 0);
        for seed in 1..=10 {
            let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed })?;
            ok += o.metrics.success as u32;
            collisions += o.metrics.collisions;
        }
        println!("{label:>18}: {ok}/10 successes, {collisions} collisions");
    }
    Ok(())
}
