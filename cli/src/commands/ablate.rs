//! `socnav ablate EXPERIMENT --out DIR`: see [`socnav_cli::ablate`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_cli::ablate::{run as run_matrix, write_all, Experiment};

/// Arguments of `socnav ablate`.
#[derive(Args)]
pub struct AblateArgs {
    /// Experiment TOML file (configs/experiments/*.toml).
    pub experiment: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "out/ablate")]
    pub out: PathBuf,
    /// Worker threads the episodes run on (default: one per core); the figures do not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only the I-th of N balanced slices of the episodes (`--shard 0/8`), writing
    /// `OUT/shards/I.csv` and `I.json`; `socnav merge OUT` joins them.
    #[arg(long)]
    pub shard: Option<socnav_cli::shard::Shard>,
}

/// Runs `socnav ablate`.
pub fn run(a: AblateArgs) -> anyhow::Result<ExitCode> {
    socnav_cli::threads::set_worker_threads(a.threads)?;
    if let Some(shard) = a.shard {
        socnav_cli::interrupt::install();
        let files = socnav_cli::sharded_runs::ablate_shard(&a.experiment, shard, &a.out, true)?;
        for p in &files {
            println!("wrote {}", p.display());
        }
        return Ok(ExitCode::SUCCESS);
    }
    let exp = Experiment::load(&a.experiment)?;
    eprintln!(
        "{}: {} variants × {} scenarios on suite {}",
        exp.name,
        exp.variants.len(),
        exp.suite.scenarios.len(),
        exp.suite.name
    );
    socnav_cli::interrupt::install();
    let results = run_matrix(&exp, true)?;
    if results.is_empty() {
        anyhow::bail!("interrupted before any episode finished; nothing written");
    }
    let files = write_all(&a.out, &exp, &results)?;
    let table = std::fs::read_to_string(&files[0])?;
    // The headline columns for the terminal; the full table is in table.md.
    for line in table.lines().take_while(|l| !l.starts_with("## ") || l.contains("All")) {
        let cells: Vec<&str> = line.split('|').collect();
        if cells.len() > 6 {
            println!("{}", cells[..6].join("|") + "|");
        } else {
            println!("{line}");
        }
    }
    println!(
        "wrote {} files to {} (table.md, episodes.csv, results.json, manifest.json, charts/)",
        files.len(),
        a.out.display()
    );
    if socnav_cli::interrupt::requested() {
        eprintln!(
            "interrupted: {} of {} variants written (the last may be partial: see each row's n)",
            results.len(),
            exp.variants.len()
        );
        return Ok(ExitCode::from(socnav_cli::interrupt::EXIT_CODE));
    }
    Ok(ExitCode::SUCCESS)
}
