//! `socnav bench`: see [`socnav_cli::bench`].

use std::process::ExitCode;

use clap::Args;

/// Arguments of `socnav bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// A pipeline file: time it stage by stage (p50 / p99 / max), interleaved with the default
    /// pipeline in the same run. Without it, the default pipeline and the simulator.
    pub pipeline: Option<std::path::PathBuf>,
    /// Crowd sizes to measure.
    #[arg(long, value_delimiter = ',', default_values_t = [5usize, 20, 50])]
    pub pedestrians: Vec<usize>,
    /// Pipeline ticks timed per crowd size.
    #[arg(long, default_value_t = 2000)]
    pub ticks: usize,
    /// Print the rows as JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead: time the constant-velocity forecaster compiled in against this library build
    /// of it (`cargo build --release -p socnav-forecast-cv --examples` makes
    /// `target/release/examples/libforecast_cv_library.so`).
    #[arg(long)]
    pub abi_library: Option<std::path::PathBuf>,
    /// Instead: hop latency of LaserScan and Forecast messages, in-process vs iceoryx2 local
    /// vs ipc.
    #[arg(long)]
    pub transport: bool,
    /// Round trips per transport and payload for `--transport`.
    #[arg(long, default_value_t = 5000)]
    pub rounds: usize,
    /// Instead: per-tick cost of constant-velocity vs the lstm forecaster with this model
    /// (for example models/lstm/zara1.onnx) at 5, 20 and 50 tracks.
    #[arg(long)]
    pub forecaster_model: Option<std::path::PathBuf>,
    /// Instead: solve time per cycle of the dwa and teb kinematic planners on the same inputs,
    /// with 5 and 20 people as obstacles (teb's parameters from `--teb-pipeline`).
    #[arg(long)]
    pub planners: bool,
    /// Instead: the simulator alone — the crowd step (ORCA and SFM, in a room of four walls)
    /// and the whole step with an observation, at each `--pedestrians` size (`--ticks` steps).
    #[arg(long)]
    pub sim: bool,
    /// Instead: what recording costs — a 10 000-frame episode with 20 people written as JSON
    /// Lines, MCAP with zstd and MCAP uncompressed (size, write time), and the overhead of
    /// `socnav eval --record-dir` on evaluation throughput. Files go to out/bench-recording/.
    #[arg(long)]
    pub recording: bool,
    /// Pipeline whose kinematic table configures teb for `--planners`.
    #[arg(long, default_value = "configs/pipelines/teb.toml")]
    pub teb_pipeline: std::path::PathBuf,
}

/// Runs `socnav bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    if a.transport {
        let rows = socnav_cli::bench::transport_hops(a.rounds)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench::hops_to_text(&rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if a.sim {
        let rows = socnav_cli::bench_sim::run(&a.pedestrians, a.ticks)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench_sim::to_text(&rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if a.recording {
        let bench = socnav_cli::bench_recording::run(3, std::path::Path::new("out/bench-recording"))?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&bench)?);
        } else {
            print!("{}", socnav_cli::bench_recording::to_text(&bench));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if a.planners {
        let rows = socnav_cli::bench_planners::run(&[5, 20], a.ticks, &a.teb_pipeline)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench_planners::to_text(&rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(model) = &a.forecaster_model {
        let rows = socnav_cli::bench_forecast::run(model, &[5, 20, 50], a.ticks)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench_forecast::to_text(model, &rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(lib) = &a.abi_library {
        let rows = socnav_cli::bench::abi_overhead(lib, &[0, 5, 20, 50], 200_000)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench::abi_to_text(&rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(pipeline) = &a.pipeline {
        let rows = socnav_cli::bench_pipeline::run(pipeline, &a.pedestrians, a.ticks)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&rows)?);
        } else {
            print!("{}", socnav_cli::bench_pipeline::to_text(&rows));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let rows = socnav_cli::bench::run(&a.pedestrians, a.ticks)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", socnav_cli::bench::to_text(&rows));
    }
    Ok(ExitCode::SUCCESS)
}
