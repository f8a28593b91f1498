//! `socnav demo`: the embedded default pipeline (groundtruth → constant-velocity → goal → dwa)
//! on the embedded CrowdNav circle crossing; prints metrics, writes a picture and a recording.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

/// Arguments of `socnav demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Folder for the picture (SVG and PNG) and the recording.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Seed of the scenario's randomisation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the metrics as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `socnav demo`.
pub fn run(a: DemoArgs) -> anyhow::Result<ExitCode> {
    let outcome = socnav_cli::run_default(a.seed)?;
    let pictures = [a.out.join("circle_crossing.svg"), a.out.join("circle_crossing.png")];
    super::run::finish(&outcome, Some(&a.out.join("circle_crossing.jsonl")), &[], &pictures, a.json)?;
    Ok(ExitCode::SUCCESS)
}
