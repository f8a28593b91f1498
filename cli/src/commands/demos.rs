//! `socnav demos SPEC --out DIR`: writes demonstrations for the CNP trainer (see
//! [`socnav_demos`]).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_demos::{generate, DemoSpec};

/// Arguments of `socnav demos`.
#[derive(Args)]
pub struct DemosArgs {
    /// Demonstration spec (configs/demos/synthetic_bars.toml, eth_ucy.toml, expert.toml).
    pub spec: PathBuf,
    /// Output folder (manifest.json, <split>/*.u8|*.f32, samples.svg).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `socnav demos`.
pub fn run(a: DemosArgs) -> anyhow::Result<ExitCode> {
    let spec = DemoSpec::load(&a.spec)?;
    let started = std::time::Instant::now();
    let progress = std::io::stderr().is_terminal();
    let counts = generate(&spec, &a.out, &socnav_cli::builtin_registry(), progress)?;
    for (split, n) in &counts {
        println!("{split:<6} {n:>7} demonstrations");
    }
    println!(
        "wrote {} (manifest.json, samples.svg) in {:.1} s",
        a.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
