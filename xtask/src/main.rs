//! Project automation, the README's two commands:
//!
//! - `cargo xtask demo`: builds `socnav` (release) and runs the default pipeline on the
//!   circle crossing: prints the metrics, writes `out/demo/circle_crossing.{svg,png,jsonl}`.
//! - `cargo xtask test`: every check CI runs — `cargo fmt --check`, `cargo clippy
//!   --workspace --all-targets -D warnings` (and both on the standalone third-party plugin
//!   example), then every test of the workspace (which builds and loads plugin libraries).
//!
//! Each step says what it does before doing it, and any set-up a step needs happens here,
//! idempotently.

use std::process::{Command, ExitCode};

use anyhow::{bail, Context, Result};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo(&args[1..]),
        Some("test") => test(&args[1..]),
        _ => {
            eprintln!("usage: cargo xtask <demo|test>\n  demo  run the default pipeline on the circle crossing, print metrics, write a picture\n  test  fmt check, clippy -D warnings, all tests");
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

fn demo(extra: &[String]) -> Result<()> {
    step(
        "building socnav (release)",
        cargo().args(["build", "--release", "--package", "socnav-cli", "--bin", "socnav"]),
    )?;
    let exe = std::path::Path::new("target")
        .join("release")
        .join(format!("socnav{}", std::env::consts::EXE_SUFFIX));
    step(
        "socnav demo: default pipeline (groundtruth → constant-velocity → goal → dwa) on the circle crossing",
        Command::new(exe).arg("demo").args(["--out", "out/demo"]).args(extra),
    )
}

fn test(extra: &[String]) -> Result<()> {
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
        "building examples/third-party-plugin (the plugin library the tests load)",
        cargo().args(["build", "--release", "--manifest-path", THIRD_PARTY]),
    )?;
    step("cargo test --workspace", cargo().args(["test", "--workspace"]).args(extra))?;
    eprintln!("==> all checks passed");
    Ok(())
}
