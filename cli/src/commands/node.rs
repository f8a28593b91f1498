//! `socnav node PIPELINE --stage NAME`: one stage as its own process, for users who start
//! processes their own way (systemd, a launch file, another machine's supervisor).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use socnav_core::{PipelineConfig, StageKind};
use socnav_transport::{cleanup_dead_nodes, init_logging, StageNode};

/// Arguments of `socnav node`.
#[derive(Args)]
pub struct NodeArgs {
    /// Pipeline TOML file.
    pub pipeline: PathBuf,
    /// Which stage to run: perception, forecaster, social or kinematic.
    #[arg(long, value_parser = parse_stage)]
    pub stage: StageKind,
}

/// Parses a stage table name.
pub fn parse_stage(s: &str) -> Result<StageKind, String> {
    StageKind::ALL
        .into_iter()
        .find(|k| k.table_name() == s)
        .ok_or_else(|| format!("unknown stage {s:?}; stages: perception, forecaster, social, kinematic"))
}

/// Runs `socnav node`.
pub fn run(a: NodeArgs) -> anyhow::Result<ExitCode> {
    init_logging();
    let cfg = PipelineConfig::load(&a.pipeline)?;
    cleanup_dead_nodes();
    let mut node = StageNode::new(&cfg, &socnav_cli::builtin_registry(), a.stage)
        .with_context(|| format!("starting the {} stage of pipeline {}", a.stage, cfg.pipeline.name))?;
    eprintln!("node {}/{}: ready (pid {})", cfg.pipeline.name, a.stage, std::process::id());
    node.run(|| false)?;
    let t = node.timing();
    eprintln!(
        "node {}/{}: stopped after {} calls, mean {:.3} ms",
        cfg.pipeline.name,
        a.stage,
        t.calls,
        t.mean_ns() / 1e6
    );
    Ok(ExitCode::SUCCESS)
}
