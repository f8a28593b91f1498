//! `socnav sim-node PIPELINE --scenario SCENARIO`: the simulator as the command side of a
//! multi-process pipeline. It publishes observations, applies the commands the stage processes
//! answer with (zero velocity when the watchdog fires), and records the episode. A real robot
//! replaces this process with an adapter around `socnav_transport::RemoteController`.

use std::process::ExitCode;

use anyhow::Context;
use socnav_core::PipelineConfig;
use socnav_sim::episode::{run_episode_with, EpisodeOptions};
use socnav_sim::Scenario;
use socnav_transport::{cleanup_dead_nodes, init_logging, Ipc, RemoteController};

use super::run::RunArgs;

/// Runs `socnav sim-node` (same arguments as `socnav run`).
pub fn run(a: RunArgs) -> anyhow::Result<ExitCode> {
    init_logging();
    let cfg = PipelineConfig::load(&a.pipeline)?;
    let scenario = Scenario::load(&a.scenario)?;
    cleanup_dead_nodes();
    let mut controller = RemoteController::<Ipc>::new(&cfg).context("opening the pipeline's services")?;
    controller.wait_for_stages()?;
    let outcome = run_episode_with(&scenario, &mut controller, EpisodeOptions { seed: a.seed })?;
    let pictures: Vec<_> = a.picture.iter().cloned().collect();
    super::run::finish(&outcome, a.record.as_ref(), &pictures, a.json)?;
    Ok(ExitCode::SUCCESS)
}
