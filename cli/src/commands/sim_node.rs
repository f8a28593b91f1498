//! `socnav sim-node PIPELINE --scenario SCENARIO`: the simulator as the command side of a
//! multi-process pipeline. It publishes observations, applies the commands the stage processes
//! answer with (zero velocity when the watchdog fires), and records the episode. A real robot
//! replaces this process with an adapter around `socnav_transport::RemoteController`.

use std::process::ExitCode;

use anyhow::Context;
use socnav_core::PipelineConfig;
use socnav_sim::episode::{run_episode_recorded, EpisodeOptions, RecordDetail};
use socnav_sim::Controller;
use socnav_sim::Scenario;
use socnav_transport::{cleanup_dead_nodes, init_logging, Ipc, RemoteController};

use super::node::ProcessArgs;
use super::run::RunArgs;

/// Arguments of `socnav sim-node`: those of `socnav run`, and what the launcher passes.
#[derive(clap::Args)]
pub struct SimNodeArgs {
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub process: ProcessArgs,
}

/// Times each tick of the wrapped controller (wall clock, the whole round trip), and stops the
/// process when the launcher that started it is gone.
struct TimedController<C> {
    inner: C,
    ticks_ns: Vec<u64>,
    process: ProcessArgs,
    /// Whether a stage reads the scan (from the pipeline's plugins, as `socnav run` decides).
    reads_scan: bool,
}

impl<C: Controller> Controller for TimedController<C> {
    fn info(&self) -> &socnav_core::config::PipelineInfo {
        self.inner.info()
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
    fn tick(&mut self, obs: &socnav_core::Observation) -> socnav_core::TickReport {
        if self.process.orphaned() {
            socnav_cli::say!("sim-node: the launcher is gone; stopping without results");
            std::process::exit(3);
        }
        let t = std::time::Instant::now();
        let r = self.inner.tick(obs);
        self.ticks_ns.push(t.elapsed().as_nanos() as u64);
        r
    }
    fn read_outputs(&self, read: &mut dyn FnMut(&socnav_core::Forecast, &socnav_core::LocalPlan)) -> bool {
        self.inner.read_outputs(read)
    }
    fn reads_scan(&self) -> bool {
        self.reads_scan
    }
}

/// Runs `socnav sim-node` (same arguments as `socnav run`).
pub fn run(args: SimNodeArgs) -> anyhow::Result<ExitCode> {
    let SimNodeArgs { run: a, process } = args;
    init_logging();
    let mut cfg = PipelineConfig::load(&a.pipeline)?;
    process.apply(&mut cfg)?;
    let scenario = Scenario::load(&a.scenario)?;
    cleanup_dead_nodes();
    let controller = RemoteController::<Ipc>::new(&cfg).context("opening the pipeline's services")?;
    controller.wait_for_stages()?;
    let reads_scan = socnav_cli::builtin_registry().reads_scan(&cfg);
    let mut timed = TimedController { inner: controller, ticks_ns: Vec::new(), process, reads_scan };
    let detail = if a.record.is_some() { RecordDetail::Stages } else { RecordDetail::Motion };
    let outcome = run_episode_recorded(&scenario, &mut timed, EpisodeOptions { seed: a.seed }, detail)?;
    let mut ns = timed.ticks_ns;
    ns.sort_unstable();
    if !ns.is_empty() {
        let mean = ns.iter().sum::<u64>() as f64 / ns.len() as f64;
        socnav_cli::say!(
            "sim-node: {} ticks; observation → 4 stage processes → command: mean {:.3} ms, p50 {:.3} ms, p99 {:.3} ms",
            ns.len(),
            mean / 1e6,
            ns[ns.len() / 2] as f64 / 1e6,
            ns[(ns.len() - 1) * 99 / 100] as f64 / 1e6
        );
    }
    let pictures: Vec<_> = a.picture.iter().cloned().collect();
    super::run::finish(&outcome, a.record.as_ref(), &[&a.pipeline, &a.scenario], &pictures, a.json)?;
    Ok(ExitCode::SUCCESS)
}
