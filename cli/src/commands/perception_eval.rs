//! `socnav perception-eval SCENARIO`: see [`socnav_cli::perception_eval`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_sim::Scenario;

/// Arguments of `socnav perception-eval`.
#[derive(Args)]
pub struct PerceptionEvalArgs {
    /// Scenario TOML file.
    pub scenario: PathBuf,
    /// Crowd sizes (for scenarios with a circle generator; others keep their own people).
    #[arg(long, value_delimiter = ',', default_values_t = [5usize, 20, 50])]
    pub people: Vec<usize>,
    /// Lidar range-noise σ values to try, m.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 0.03])]
    pub noise: Vec<f64>,
    /// Lidar beams (default: the scenario's).
    #[arg(long)]
    pub beams: Option<usize>,
    /// Probability that a beam returns nothing (default: the scenario's).
    #[arg(long)]
    pub dropout: Option<f64>,
    /// Probability that a beam at a depth edge returns a mixed pixel (default: the scenario's).
    #[arg(long)]
    pub mixed_pixels: Option<f64>,
    /// Seeds 1..=N.
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// A track within this distance of a person matches it, m.
    #[arg(long, default_value_t = 0.5)]
    pub match_m: f64,
    /// Score this pipeline's `[perception]` stage instead of the default `lidar` (any
    /// registered plugin or `library = "…"`).
    #[arg(long)]
    pub pipeline: Option<PathBuf>,
    /// Print the rows as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `socnav perception-eval`.
pub fn run(a: PerceptionEvalArgs) -> anyhow::Result<ExitCode> {
    let mut scenario = Scenario::load(&a.scenario)?;
    for (flag, value) in [("--dropout", a.dropout), ("--mixed-pixels", a.mixed_pixels)] {
        if value.is_some_and(|p| !(0.0..=1.0).contains(&p)) {
            anyhow::bail!("{flag} must be a probability in [0, 1]");
        }
    }
    if let Some(p) = a.dropout {
        scenario.lidar.dropout_probability = p;
    }
    if let Some(p) = a.mixed_pixels {
        scenario.lidar.mixed_pixel_probability = p;
    }
    let seeds: Vec<u64> = (1..=a.seeds).collect();
    let people: Vec<Option<usize>> = if scenario.pedestrians.circle.is_some() {
        a.people.iter().map(|n| Some(*n)).collect()
    } else {
        vec![None]
    };
    let pipeline = a.pipeline.as_deref().map(socnav_core::PipelineConfig::load).transpose()?;
    let stage = pipeline.as_ref().map(|p| &p.perception);
    let mut rows = Vec::new();
    for n in &people {
        for &noise in &a.noise {
            rows.push(socnav_cli::perception_eval::evaluate(
                stage, &scenario, *n, noise, a.beams, &seeds, a.match_m,
            )?);
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", socnav_cli::perception_eval::to_text(&scenario.scenario.name, &rows));
    }
    Ok(ExitCode::SUCCESS)
}
