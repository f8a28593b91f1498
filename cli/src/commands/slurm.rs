//! `socnav slurm EXPERIMENT --out DIR [--shards N] … [--submit]` and `socnav slurm
//! --resubmit-missing DIR`: see [`socnav_cli::slurm`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_cli::slurm::{max_array_size, resubmit_missing, submit, write_scripts, SweepSpec};

/// Arguments of `socnav slurm`.
#[derive(Args)]
pub struct SlurmArgs {
    /// The experiment TOML (as for `socnav ablate`).
    #[arg(required_unless_present = "resubmit_missing")]
    pub experiment: Option<PathBuf>,
    /// Output folder: the scripts, the shards, the logs and the merged results.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Shards: array tasks, each a balanced slice of the episodes.
    #[arg(long, default_value_t = 8)]
    pub shards: usize,
    /// SLURM partition (default: the cluster's).
    #[arg(long)]
    pub partition: Option<String>,
    /// Wall-time limit of each task.
    #[arg(long, default_value = "02:00:00")]
    pub time: String,
    /// CPUs per task (and its worker threads).
    #[arg(long, default_value_t = 2)]
    pub cpus: usize,
    /// Most tasks running at once.
    #[arg(long, default_value_t = 64)]
    pub array_limit: usize,
    /// Submit with sbatch and print the job ids (else only write the scripts).
    #[arg(long)]
    pub submit: bool,
    /// Submit again the shards of the sweep in DIR that have not written their results, and a
    /// new merge after them.
    #[arg(long, value_name = "DIR", conflicts_with = "experiment")]
    pub resubmit_missing: Option<PathBuf>,
}

/// Runs `socnav slurm`.
pub fn run(a: SlurmArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.resubmit_missing {
        match resubmit_missing(dir)? {
            None => println!("every shard of {} has written its results; nothing to resubmit", dir.display()),
            Some((missing, jobs)) => println!(
                "resubmitted shards {:?} as job {}; merge job {}",
                missing,
                jobs.arrays.join(", "),
                jobs.merge
            ),
        }
        return Ok(ExitCode::SUCCESS);
    }
    let experiment = a.experiment.expect("clap: required unless --resubmit-missing");
    anyhow::ensure!(
        (1..=socnav_cli::shard::MAX_SHARDS).contains(&a.shards),
        "--shards must be in 1..={}",
        socnav_cli::shard::MAX_SHARDS
    );
    anyhow::ensure!((1..=1024).contains(&a.cpus), "--cpus must be in 1..=1024");
    anyhow::ensure!(a.array_limit >= 1, "--array-limit must be at least 1");
    // Fail here, not in every task: the experiment must load.
    socnav_cli::ablate::Experiment::load(&experiment)?;
    std::fs::create_dir_all(&a.out)?;
    let spec = SweepSpec {
        experiment: std::fs::canonicalize(&experiment)?,
        out: std::fs::canonicalize(&a.out)?,
        shards: a.shards,
        partition: a.partition,
        time: a.time,
        cpus: a.cpus,
        array_limit: a.array_limit,
        socnav: std::env::current_exe()?,
        workdir: std::env::current_dir()?,
    };
    let max = if a.submit { max_array_size() } else { 1001 };
    let (parts, merge) = write_scripts(&spec, max)?;
    for p in parts.iter().chain([&merge]) {
        println!("wrote {}", p.display());
    }
    if a.submit {
        let jobs = submit(&spec, &parts, &merge)?;
        println!(
            "submitted array job{} {}; merge job {} (after all succeed)",
            if jobs.arrays.len() > 1 { "s" } else { "" },
            jobs.arrays.join(", "),
            jobs.merge
        );
        println!(
            "logs in {}; results in {} when the merge job ends",
            spec.out.join("logs").display(),
            spec.out.display()
        );
    } else {
        println!(
            "submit with: socnav slurm {} --out {} --shards {} --submit",
            experiment.display(),
            a.out.display(),
            a.shards
        );
    }
    Ok(ExitCode::SUCCESS)
}
