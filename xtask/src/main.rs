//! Project automation, the README's two commands:
//!
//! - `cargo xtask demo`: builds `socnav` (release) and runs the default pipeline on the
//!   circle crossing: prints the metrics, writes `out/demo/circle_crossing.{svg,png,jsonl}`.
//! - `cargo xtask test`: every check CI runs — `cargo fmt --check`, `cargo clippy
//!   --workspace --all-targets -D warnings` (and both on the standalone third-party plugin
//!   example), the layout rules (`scripts/check_layout.py`), then every test of the workspace (which builds and loads plugin libraries), with
//!   a one-node SLURM cluster (`scripts/slurm-local.sh up`, installed when missing) running for
//!   the sweep test and stopped after.
//!
//! - `cargo xtask venv`: the Python venv `.venv` (training requirements, the ONNX Runtime
//!   library the learned plugins load, and the Python package `socnav` from `python/`);
//!   `test` does this first.
//! - `cargo xtask train-lstm [--data DIR] [--force]`: trains and exports the five leave-one-out
//!   forecasters and the deployment one (`all`) into `models/lstm/`, resumable (`out/lstm/`).
//! - `cargo xtask train-cnp [--force] [--only a,b]`: writes the demonstrations (`socnav demos
//!   configs/demos/*.toml`) and trains the six CNN-CNPs (bars task; ETH/UCY with and without
//!   forecasts, and on the nearest people as a vector; the expert's demonstrations, alone and
//!   with ETH/UCY) into `models/cnp/`; what is newer than its inputs is kept.
//!
//! - `cargo xtask fuzz [--cases N] [--seed S]`: the fuzz test of mutated pipelines,
//!   scenarios, recordings and plugin libraries (`cli/tests/fuzz.rs`), 5 000 cases by default.
//!
//! Each step says what it does before doing it, and any set-up a step needs happens here,
//! idempotently.

mod train;
mod venv;

use std::process::{Command, ExitCode};

use anyhow::{bail, Context, Result};
use train::{train_cnp, train_lstm};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo(&args[1..]),
        Some("test") => test(&args[1..]),
        Some("venv") => venv::ensure(),
        Some("train-lstm") => train_lstm(&args[1..]),
        Some("train-cnp") => train_cnp(&args[1..]),
        Some("fuzz") => fuzz(&args[1..]),
        _ => {
            eprintln!(
                "usage: cargo xtask <demo|test|venv|train-lstm>\n  \
                 demo        run the default pipeline on the circle crossing, print metrics, write a picture\n  \
                 test        Python venv, fmt check, clippy -D warnings, Python and Rust tests\n  \
                 venv        create .venv: training/requirements.txt (ONNX Runtime), python/requirements.txt, pip install ./python\n  \
                 train-lstm  [--data DIR] [--force] train the five fold forecasters and the deployment one into models/lstm/\n  \
                 train-cnp   write demonstrations and train the CNN-CNPs into models/cnp/\n  \
                 fuzz        [--cases N] [--seed S] mutated inputs to every command: no panic, signal or hang"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The standalone third-party plugin example (not a workspace member).
const THIRD_PARTY: &str = "examples/third-party-plugin/Cargo.toml";

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn step(what: &str, cmd: &mut Command) -> Result<()> {
    eprintln!("==> {what}");
    let status = cmd.status().with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

/// Makes sure a rustup component is there (rustfmt, clippy), installing it if rustup can.
fn ensure_component(tool: &str, component: &str) -> Result<()> {
    let ok = cargo().args([tool, "--version"]).output().map(|o| o.status.success()).unwrap_or(false);
    if ok {
        return Ok(());
    }
    eprintln!("==> cargo {tool} is missing: installing the {component} component with rustup");
    step(
        &format!("rustup component add {component}"),
        Command::new("rustup").args(["component", "add", component]),
    )
    .with_context(|| format!("cargo {tool} is needed; install it with `rustup component add {component}`"))
}

/// Builds `socnav` in release mode; returns the executable's path.
fn release_socnav() -> Result<std::path::PathBuf> {
    step(
        "building socnav (release)",
        cargo().args(["build", "--release", "--package", "socnav-cli", "--bin", "socnav"]),
    )?;
    Ok(target_dir().join("release").join(format!("socnav{}", std::env::consts::EXE_SUFFIX)))
}

/// Where cargo puts what it builds: `$CARGO_TARGET_DIR` when set (relative to the workspace
/// root, where the xtasks run), otherwise `target/`.
fn target_dir() -> std::path::PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| std::path::PathBuf::from("target"), std::path::PathBuf::from)
}

fn demo(extra: &[String]) -> Result<()> {
    let exe = release_socnav()?;
    step(
        "socnav demo: default pipeline (groundtruth → constant-velocity → goal → dwa) on the circle crossing",
        Command::new(exe).arg("demo").args(["--out", "out/demo"]).args(extra),
    )
}

/// `cargo xtask fuzz`: the fuzz test with more cases (the test profile `cargo xtask test`
/// builds, so nothing is compiled twice; about 60 s per 5 000 cases on 2 cores).
fn fuzz(args: &[String]) -> Result<()> {
    let mut cases = "5000".to_owned();
    let mut seed = "1".to_owned();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--cases" => cases = it.next().context("--cases needs a number")?.clone(),
            "--seed" => seed = it.next().context("--seed needs a number")?.clone(),
            other => bail!("unknown argument {other:?}; usage: cargo xtask fuzz [--cases N] [--seed S]"),
        }
    }
    for (name, v) in [("--cases", &cases), ("--seed", &seed)] {
        v.parse::<u64>().with_context(|| format!("{name} must be a whole number, got {v:?}"))?;
    }
    step(
        "building the plugin libraries the fuzz test mutates",
        cargo().args(["build", "--workspace", "--examples"]),
    )?;
    step(
        &format!("fuzz test: {cases} cases from seed {seed} (cli/tests/fuzz.rs)"),
        cargo()
            .args(["test", "-p", "socnav-cli", "--test", "fuzz", "--", "--nocapture"])
            .env("SOCNAV_FUZZ_CASES", &cases)
            .env("SOCNAV_FUZZ_SEED", &seed),
    )
}

fn test(extra: &[String]) -> Result<()> {
    venv::ensure()?;
    ensure_component("fmt", "rustfmt")?;
    ensure_component("clippy", "clippy")?;
    step("cargo fmt --check", cargo().args(["fmt", "--all", "--", "--check"]))?;
    step(
        "cargo fmt --check (examples/third-party-plugin, a crate of its own)",
        cargo().args(["fmt", "--manifest-path", THIRD_PARTY, "--", "--check"]),
    )?;
    step(
        "cargo clippy --workspace --all-targets -- -D warnings",
        cargo().args(["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"]),
    )?;
    step(
        "cargo clippy on examples/third-party-plugin -- -D warnings",
        cargo().args(["clippy", "--release", "--manifest-path", THIRD_PARTY, "--", "-D", "warnings"]),
    )?;
    step(
        "scripts/check_layout.py (no import circle between a crate's modules; no file over 400 lines without a reason)",
        Command::new(venv::python_absolute()?).arg("scripts/check_layout.py"),
    )?;
    step(
        "building examples/third-party-plugin (the plugin library the tests load)",
        cargo().args(["build", "--release", "--manifest-path", THIRD_PARTY]),
    )?;
    step(
        "Python tests (training/tests: ETH/UCY windows, a short training run, ONNX export and parity)",
        Command::new(venv::python_absolute()?)
            .current_dir("training")
            .args(["-m", "unittest", "discover", "-s", "tests", "-t", "."]),
    )?;
    step(
        "Python package tests (python/tests: gymnasium's env checker, same episode as socnav run, VecEnv, PPO smoke run)",
        Command::new(venv::python_absolute()?).args(["-m", "pytest", "-q", "python/tests"]),
    )?;
    // The SLURM sweep test runs on a real one-node cluster, started here and stopped after.
    step(
        "scripts/slurm-local.sh up (a one-node SLURM cluster for the sweep test)",
        Command::new("scripts/slurm-local.sh").arg("up"),
    )?;
    let slurm_conf =
        std::env::var("SOCNAV_SLURM_DIR").unwrap_or_else(|_| "/tmp/socnav-slurm".into()) + "/slurm.conf";
    let tests = step(
        "cargo test --workspace",
        cargo()
            .args(["test", "--workspace"])
            .args(extra)
            .env("SLURM_CONF", &slurm_conf)
            .env("SOCNAV_REQUIRE_SLURM", "1"),
    );
    let stopped = step("scripts/slurm-local.sh down", Command::new("scripts/slurm-local.sh").arg("down"));
    tests?;
    stopped?;
    eprintln!("==> all checks passed");
    Ok(())
}
