//! `socnav render RECORDING --out FILE`: a picture (`.svg`, `.png`) or an animated replay
//! (`.gif`) of a recorded episode.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_sim::picture::write_picture;
use socnav_sim::replay::write_gif;

/// Arguments of `socnav render`.
#[derive(Args)]
pub struct RenderArgs {
    /// A recording written by `--record` (`.mcap`, or JSON Lines).
    pub recording: PathBuf,
    /// Output: `.svg` or `.png` for a picture, `.gif` for an animated replay.
    #[arg(long)]
    pub out: PathBuf,
    /// Frames per second of simulated time, for `.gif`.
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
}

/// Most GIF frames per second (GIF frame delays are in hundredths of a second).
const MAX_FPS: f64 = 50.0;

/// Runs `socnav render`.
pub fn run(a: RenderArgs) -> anyhow::Result<ExitCode> {
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= MAX_FPS) {
        anyhow::bail!("--fps must be in (0, {MAX_FPS}], got {}", a.fps);
    }
    let rec = socnav_cli::mcap_recording::read_any(&a.recording)?;
    let ext = a.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if ext.as_deref() == Some("gif") {
        let frames = write_gif(&rec, &a.out, a.fps)?;
        println!("wrote {} ({frames} frames)", a.out.display());
    } else {
        let title = socnav_sim::picture::title(&rec);
        write_picture(&rec, &a.out, &title)?;
        println!("wrote {}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}
