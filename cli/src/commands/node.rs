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
    #[command(flatten)]
    pub process: ProcessArgs,
}

/// What the launcher tells each process it starts (also usable by hand).
#[derive(Args, Clone, Debug, Default)]
pub struct ProcessArgs {
    /// Services namespace (overrides `[transport] namespace`): processes meet only within one.
    #[arg(long)]
    pub namespace: Option<String>,
    /// Exit when the process with this pid is no longer this one's parent (the launcher died,
    /// even by `kill -9`).
    #[arg(long, value_name = "PID")]
    pub exit_with_parent: Option<u32>,
}

impl ProcessArgs {
    /// Applies `--namespace` to the loaded pipeline, checked like the file's value.
    pub fn apply(&self, cfg: &mut PipelineConfig) -> anyhow::Result<()> {
        if let Some(ns) = &self.namespace {
            socnav_core::config::TransportSection::check_namespace(ns)
                .map_err(|m| anyhow::anyhow!("--namespace {m}"))?;
            cfg.transport.namespace = ns.clone();
        }
        Ok(())
    }

    /// Whether the parent named by `--exit-with-parent` is gone.
    pub fn orphaned(&self) -> bool {
        self.exit_with_parent.is_some_and(|pid| std::os::unix::process::parent_id() != pid)
    }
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
    let mut cfg = PipelineConfig::load(&a.pipeline)?;
    a.process.apply(&mut cfg)?;
    if a.process.orphaned() {
        anyhow::bail!("the launcher that started this node is already gone");
    }
    cleanup_dead_nodes();
    let mut node = StageNode::new(&cfg, &socnav_cli::builtin_registry(), a.stage)
        .with_context(|| format!("starting the {} stage of pipeline {}", a.stage, cfg.pipeline.name))?;
    socnav_cli::say!("node {}/{}: ready (pid {})", cfg.pipeline.name, a.stage, std::process::id());
    node.run(|| a.process.orphaned())?;
    if a.process.orphaned() {
        socnav_cli::say!("node {}/{}: the launcher is gone; stopping", cfg.pipeline.name, a.stage);
    }
    let t = node.timing();
    socnav_cli::say!(
        "node {}/{}: stopped after {} calls, mean {:.3} ms",
        cfg.pipeline.name,
        a.stage,
        t.calls,
        t.mean_ns() / 1e6
    );
    Ok(ExitCode::SUCCESS)
}
