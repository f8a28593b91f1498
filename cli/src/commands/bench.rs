//! `socnav bench`: see [`socnav_cli::bench`].

use std::process::ExitCode;

use clap::Args;

/// Arguments of `socnav bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Crowd sizes to measure.
    #[arg(long, value_delimiter = ',', default_values_t = [5usize, 20, 50])]
    pub pedestrians: Vec<usize>,
    /// Pipeline ticks timed per crowd size.
    #[arg(long, default_value_t = 2000)]
    pub ticks: usize,
    /// Print the rows as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `socnav bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let rows = socnav_cli::bench::run(&a.pedestrians, a.ticks)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", socnav_cli::bench::to_text(&rows));
    }
    Ok(ExitCode::SUCCESS)
}
