//! `socnav run`: one episode, its metrics, and optionally its recording and picture.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use socnav_cli::report::RunReport;
use socnav_sim::episode::{EpisodeOutcome, RecordDetail};
use socnav_sim::picture::write_picture;

/// Arguments of `socnav run`.
#[derive(Args)]
pub struct RunArgs {
    /// Pipeline TOML file.
    pub pipeline: PathBuf,
    /// Scenario TOML file.
    #[arg(long)]
    pub scenario: PathBuf,
    /// Seed of the scenario's randomisation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the episode recording here: `.mcap` for MCAP (Foxglove's schemas; see
    /// docs/RECORDINGS.md), anything else for socnav's JSON Lines.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Write a top-down picture here (.svg or .png).
    #[arg(long)]
    pub picture: Option<PathBuf>,
    /// Print the metrics as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Writes the optional outputs and prints the report.
/// `sources` (the pipeline and scenario files) are attached to an MCAP recording.
pub fn finish(
    outcome: &EpisodeOutcome,
    record: Option<&PathBuf>,
    sources: &[&std::path::Path],
    pictures: &[PathBuf],
    json: bool,
) -> anyhow::Result<()> {
    if let Some(path) = record {
        let attachments: Vec<(String, String)> = sources
            .iter()
            .filter_map(|p| {
                Some((p.file_name()?.to_string_lossy().into_owned(), std::fs::read_to_string(p).ok()?))
            })
            .collect();
        socnav_cli::mcap_recording::write_any(&outcome.recording, &attachments, path)
            .with_context(|| format!("writing the recording {}", path.display()))?;
    }
    let report = RunReport::new(outcome);
    for path in pictures {
        let title = socnav_sim::picture::title(&outcome.recording);
        write_picture(&outcome.recording, path, &title)?;
    }
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.to_text());
        if let Some(p) = record {
            println!("recording        {}", p.display());
        }
        for p in pictures {
            println!("picture          {}", p.display());
        }
    }
    Ok(())
}

/// Runs `socnav run`.
pub fn run(a: RunArgs) -> anyhow::Result<ExitCode> {
    // A recording for a viewer keeps what the stages produced each tick, too.
    let detail = if a.record.is_some() { RecordDetail::Stages } else { RecordDetail::Motion };
    let outcome = socnav_cli::run_files_recorded(&a.pipeline, &a.scenario, a.seed, detail)?;
    let pictures: Vec<PathBuf> = a.picture.into_iter().collect();
    finish(&outcome, a.record.as_ref(), &[&a.pipeline, &a.scenario], &pictures, a.json)?;
    Ok(ExitCode::SUCCESS)
}
