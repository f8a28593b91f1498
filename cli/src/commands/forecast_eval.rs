//! `socnav forecast-eval --data DIR`: see [`socnav_cli::forecast_eval`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_cli::forecast_eval::{evaluate, to_text, ModelChoice};

/// Arguments of `socnav forecast-eval`.
#[derive(Args)]
pub struct ForecastEvalArgs {
    /// ETH/UCY root holding <scene>/{train,val,test}/*.txt (for example ../shared/data/eth_ucy).
    #[arg(long)]
    pub data: PathBuf,
    /// Score only this scene (eth, hotel, univ, zara1, zara2); repeat for several.
    #[arg(long)]
    pub scene: Vec<String>,
    /// An ONNX model following socnav-forecast/1, or a folder with <scene>.onnx per fold.
    #[arg(long, default_value = "models/lstm")]
    pub model: PathBuf,
    /// Constant velocity only (no model).
    #[arg(long, conflicts_with = "model")]
    pub no_model: bool,
    /// Score this pipeline's `[forecaster]` stage instead of an ONNX model: any registered
    /// plugin or `library = "…"`, through the registry.
    #[arg(long, conflicts_with_all = ["model", "no_model"])]
    pub pipeline: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `socnav forecast-eval`.
pub fn run(a: ForecastEvalArgs) -> anyhow::Result<ExitCode> {
    let choice = match (&a.pipeline, a.no_model) {
        (Some(p), _) => ModelChoice::Stage(socnav_core::PipelineConfig::load(p)?.forecaster),
        (None, true) => ModelChoice::None,
        (None, false) => ModelChoice::from_path(&a.model),
    };
    let report = evaluate(&a.data, &a.scene, &choice)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", to_text(&report));
    }
    Ok(ExitCode::SUCCESS)
}
