//! `socnav merge DIR`: joins the shards of a sharded `eval` or `ablate` run (see
//! [`socnav_cli::shard`]) into the files the unsharded run writes.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

/// Arguments of `socnav merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The output folder the shards were written to (`--out` of the sharded runs).
    pub dir: PathBuf,
}

/// Runs `socnav merge`.
pub fn run(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let files = socnav_cli::sharded_runs::merge(&a.dir)?;
    for p in &files {
        println!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
