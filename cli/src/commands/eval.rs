//! `socnav eval PIPELINE --suite SUITE`: see [`socnav_cli::eval`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_cli::eval::{evaluate_recorded, summarize, Suite};
use socnav_cli::eval_outputs::write_outputs;
use socnav_core::PipelineConfig;

/// Arguments of `socnav eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Pipeline TOML file.
    pub pipeline: PathBuf,
    /// Suite TOML file (configs/suites/*.toml).
    #[arg(long)]
    pub suite: PathBuf,
    /// Episodes per scenario (overrides the suite).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// First seed; episode i uses seed + i.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder for episodes.csv, results.json and summary.md.
    #[arg(long, default_value = "out/eval")]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Worker threads the episodes run on (default: one per core); the figures do not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only the I-th of N balanced slices of the episodes (`--shard 0/8`), writing
    /// `OUT/shards/I.csv` and `I.json`; `socnav merge OUT` joins them.
    #[arg(long)]
    pub shard: Option<socnav_cli::shard::Shard>,
    /// Write every episode's recording as MCAP into this folder (`<scenario>_seed<seed>.mcap`).
    #[arg(long)]
    pub record_dir: Option<PathBuf>,
}

/// Runs `socnav eval`.
pub fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    socnav_cli::threads::set_worker_threads(a.threads)?;
    if let Some(shard) = a.shard {
        socnav_cli::interrupt::install();
        let progress = !a.json;
        let files = socnav_cli::sharded_runs::eval_shard(
            &a.pipeline,
            &a.suite,
            a.episodes,
            a.seed,
            shard,
            &a.out,
            progress,
        )?;
        for p in &files {
            println!("wrote {}", p.display());
        }
        return Ok(ExitCode::SUCCESS);
    }
    let cfg = PipelineConfig::load(&a.pipeline)?;
    let suite = Suite::load(&a.suite)?;
    socnav_cli::interrupt::install();
    let jobs = socnav_cli::eval::episode_jobs(&suite, a.episodes, a.seed)?;
    let progress = !a.json;
    let rows = evaluate_recorded(&cfg, &suite, &jobs, progress, a.record_dir.as_deref())?;
    if rows.is_empty() {
        anyhow::bail!("interrupted before any episode finished; nothing written");
    }
    let paths = write_outputs(&a.out, &cfg.pipeline.name, &suite.name, &rows)?;
    if a.json {
        println!("{}", serde_json::to_string(&summarize(&rows))?);
    } else {
        print!("{}", std::fs::read_to_string(&paths[2])?);
        for p in &paths {
            println!("wrote {}", p.display());
        }
    }
    if socnav_cli::interrupt::requested() {
        let planned: usize = suite.scenarios.iter().map(|(_, n)| a.episodes.unwrap_or(*n)).sum();
        eprintln!("interrupted: {} of {planned} episodes done and written", rows.len());
        return Ok(ExitCode::from(socnav_cli::interrupt::EXIT_CODE));
    }
    Ok(ExitCode::SUCCESS)
}
