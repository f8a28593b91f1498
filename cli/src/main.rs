//! `socnav`: run socially aware navigation pipelines composed in TOML.
//!
//! - `socnav run PIPELINE --scenario SCENARIO [--seed N] [--record FILE] [--picture FILE] [--json]`
//! - `socnav demo [--out DIR] [--seed N]`
//! - `socnav eval PIPELINE --suite SUITE [--episodes N] [--seed S] [--out DIR] [--json]`
//! - `socnav ablate EXPERIMENT --out DIR`
//! - `socnav render RECORDING --out FILE` (.svg, .png, or an animated .gif)
//! - `socnav plugins`
//! - `socnav bench [--pedestrians 5,20,50] [--ticks N] [--json]`
//! - `socnav launch PIPELINE --scenario SCENARIO [--seed N] [--record FILE]`
//! - `socnav perception-eval SCENARIO [--people 5,20,50] [--noise 0,0.03] [--json]`
//! - `socnav node PIPELINE --stage NAME`, `socnav sim-node PIPELINE --scenario SCENARIO`

mod commands;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "socnav",
    version,
    about = "Socially compliant robot navigation: pipelines from TOML, a crowd simulator, metrics."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one episode of a scenario under a pipeline and print its metrics.
    Run(commands::run::RunArgs),
    /// Run the default pipeline on the circle crossing, print metrics, write a picture.
    Demo(commands::demo::DemoArgs),
    /// List the registered plugins with their parameters and defaults.
    Plugins(commands::plugins::PluginsArgs),
    /// Run a pipeline over a scenario suite in parallel; write CSV, JSON and a Markdown summary.
    Eval(commands::eval::EvalArgs),
    /// Run a matrix of pipeline variants over a suite: table, charts, manifest.
    Ablate(commands::ablate::AblateArgs),
    /// Draw a recorded episode: a picture (.svg/.png) or an animated replay (.gif).
    Render(commands::render::RenderArgs),
    /// Time the default pipeline's control tick and the simulator at several crowd sizes.
    Bench(commands::bench::BenchArgs),
    /// Run every stage as its own process plus the simulator, over iceoryx2, supervised.
    Launch(commands::run::RunArgs),
    /// Run one stage as its own process (connects over iceoryx2).
    Node(commands::node::NodeArgs),
    /// Run the simulator as the command side of a multi-process pipeline.
    SimNode(commands::sim_node::SimNodeArgs),
    /// Score the lidar perception against simulator truth (precision, recall, MOTA, RMSE).
    PerceptionEval(commands::perception_eval::PerceptionEvalArgs),
    /// Score constant velocity and an ONNX forecaster (ADE/FDE) on ETH/UCY, per scene.
    ForecastEval(commands::forecast_eval::ForecastEvalArgs),
    /// Write demonstrations for the CNP trainer: the synthetic bars task or ETH/UCY walkers.
    Demos(commands::demos::DemosArgs),
    /// Join the shards of a sharded eval or ablate run into the unsharded run's files.
    Merge(commands::merge::MergeArgs),
    /// Convert a recording between MCAP and JSON Lines (by extension).
    Convert(commands::convert::ConvertArgs),
    /// An ablation as a SLURM job array (one task per shard) and a merge job after it.
    Slurm(commands::slurm::SlurmArgs),
}

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("SOCNAV_LOG").unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    socnav_core::panic_log::install();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Demo(a) => commands::demo::run(a),
        Command::Plugins(a) => commands::plugins::run(a),
        Command::Eval(a) => commands::eval::run(a),
        Command::Ablate(a) => commands::ablate::run(a),
        Command::Render(a) => commands::render::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Launch(a) => commands::launch::run(a),
        Command::Node(a) => commands::node::run(a),
        Command::SimNode(a) => commands::sim_node::run(a),
        Command::PerceptionEval(a) => commands::perception_eval::run(a),
        Command::ForecastEval(a) => commands::forecast_eval::run(a),
        Command::Demos(a) => commands::demos::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::Slurm(a) => commands::slurm::run(a),
        Command::Convert(a) => commands::convert::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // One write: a stage process shares its stderr pipe with the launcher and the others.
            socnav_cli::say!("error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
