//! `socnav convert A B`: a recording from one format to the other (`.mcap` ↔ JSON Lines), by
//! extension. What is read back is the very recording that was written.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_cli::mcap_recording::{read_any, write_any};

/// Arguments of `socnav convert`.
#[derive(Args)]
pub struct ConvertArgs {
    /// The recording to read (`.mcap` or `.jsonl`).
    pub input: PathBuf,
    /// The recording to write (`.mcap` or `.jsonl`).
    pub output: PathBuf,
}

/// Runs `socnav convert`.
pub fn run(a: ConvertArgs) -> anyhow::Result<ExitCode> {
    let rec = read_any(&a.input)?;
    write_any(&rec, &[], &a.output)?;
    println!("wrote {} ({} frames)", a.output.display(), rec.frames.len());
    Ok(ExitCode::SUCCESS)
}
