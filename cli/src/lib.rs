//! The library side of the `socnav` command line: the built-in plugin registry and one-call
//! helpers to load a pipeline and a scenario and run an episode. Integration tests and
//! examples use the same functions the CLI does.
#![warn(missing_docs)]

pub mod ablate;
pub mod bench;
pub mod bench_forecast;
pub mod bench_pipeline;
pub mod bench_planners;
pub mod bench_recording;
pub mod bench_sim;
pub mod eval;
pub mod eval_outputs;
pub mod forecast_eval;
pub mod git;
pub mod interrupt;
pub mod mcap_recording;
pub mod perception_eval;
pub mod progress;
pub mod report;
pub mod shard;
pub mod sharded_runs;
pub mod slurm;
pub mod status_line;
pub mod threads;

use std::path::Path;

use socnav_core::{ConfigError, Executor, PipelineConfig};
use socnav_sim::episode::{run_episode, run_episode_recorded, EpisodeOptions, EpisodeOutcome, RecordDetail};
use socnav_sim::world::SpawnError;
use socnav_sim::Scenario;

/// The default pipeline, embedded for `socnav demo`.
pub const DEFAULT_PIPELINE_TOML: &str = include_str!("../../configs/pipelines/default.toml");
/// The default scenario, embedded for `socnav demo`.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../configs/scenarios/circle_crossing.toml");

pub use socnav_builtins::builtin_registry;

/// Anything that stops an episode from running.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// A pipeline or scenario file is wrong.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The scenario could not be sampled.
    #[error(transparent)]
    Spawn(#[from] SpawnError),
    /// The inter-process transport failed.
    #[error("transport: {0}")]
    Transport(String),
    /// A stage failed outside the executor (for example in an evaluation harness).
    #[error(transparent)]
    Stage(#[from] socnav_core::StageError),
    /// The requested run is empty or out of range (no episodes, seeds past `u64::MAX`).
    #[error("{0}")]
    Arguments(String),
}

/// Loads a pipeline file and builds its stages with the built-in plugins.
pub fn load_executor(pipeline: &Path) -> Result<(PipelineConfig, Executor), ConfigError> {
    let cfg = PipelineConfig::load(pipeline)?;
    let exec = Executor::from_config(&cfg, &builtin_registry())?;
    Ok((cfg, exec))
}

/// Runs one episode of `scenario` under `pipeline` with `seed`.
pub fn run_files(pipeline: &Path, scenario: &Path, seed: u64) -> Result<EpisodeOutcome, RunError> {
    run_files_recorded(pipeline, scenario, seed, RecordDetail::Motion)
}

/// [`run_files`], keeping `detail` in the recording (the stages' outputs for `--record`).
pub fn run_files_recorded(
    pipeline: &Path,
    scenario: &Path,
    seed: u64,
    detail: RecordDetail,
) -> Result<EpisodeOutcome, RunError> {
    let (_, mut exec) = load_executor(pipeline)?;
    let scenario = Scenario::load(scenario)?;
    Ok(run_episode_recorded(&scenario, &mut exec, EpisodeOptions { seed }, detail)?)
}

/// Runs the embedded default pipeline on the embedded circle crossing.
pub fn run_default(seed: u64) -> Result<EpisodeOutcome, RunError> {
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let mut exec = Executor::from_config(&cfg, &builtin_registry())?;
    let scenario =
        Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    Ok(run_episode(&scenario, &mut exec, EpisodeOptions { seed })?)
}
