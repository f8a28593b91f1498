//! Project automation, the README's two commands:
//!
//! - `cargo xtask demo`: builds `socnav` (release) and runs the default pipeline on the
//!   circle crossing: prints the metrics, writes `out/demo/circle_crossing.{svg,png,jsonl}`.
//! - `cargo xtask test`: every check CI runs — `cargo fmt --check`, `cargo clippy
//!   --workspace --all-targets -D warnings` (and both on the standalone third-party plugin
//!   example), then every test of the workspace (which builds and loads plugin libraries), with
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

mod venv;

use std::process::{Command, ExitCode};

use anyhow::{bail, Context, Result};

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
    Ok(std::path::Path::new("target").join("release").join(format!("socnav{}", std::env::consts::EXE_SUFFIX)))
}

fn demo(extra: &[String]) -> Result<()> {
    let exe = release_socnav()?;
    step(
        "socnav demo: default pipeline (groundtruth → constant-velocity → goal → dwa) on the circle crossing",
        Command::new(exe).arg("demo").args(["--out", "out/demo"]).args(extra),
    )
}

/// The ETH/UCY root: `--data DIR`, else `../shared/data/eth_ucy`.
fn data_dir(extra: &[String]) -> Result<String> {
    let data = match extra.iter().position(|a| a == "--data") {
        Some(i) => extra.get(i + 1).cloned().context("--data needs a folder")?,
        None => "../shared/data/eth_ucy".to_owned(),
    };
    if !std::path::Path::new(&data).is_dir() {
        bail!(
            "ETH/UCY data not found at {data}; pass --data DIR (see models/lstm/README.md for how to get it)"
        );
    }
    Ok(data)
}

/// The forecaster models `train-lstm` writes, with their trainer arguments beyond the defaults:
/// the five leave-one-scene-out folds (scored by `socnav forecast-eval`) and `all`, the
/// deployment model the pipelines load. The eth fold keeps observation noise (0.01 m) and a
/// patience of 20 epochs (and 15 minutes): of the two settings tried on the folds run both
/// ways, its validation split chose them (ADE 0.426 against 0.431); univ's and hotel's chose
/// the defaults.
const LSTM_MODELS: [(&str, &[&str]); 6] = [
    ("eth", &["--obs-noise-m", "0.01", "--patience", "20", "--max-minutes", "15"]),
    ("hotel", &[]),
    ("univ", &[]),
    ("zara1", &[]),
    ("zara2", &[]),
    ("all", &[]),
];

/// Trains [`LSTM_MODELS`] into `models/lstm/`. Each run checkpoints every epoch under
/// `out/lstm/`, so an interrupted one resumes where it stopped; a model finished by an earlier
/// run (`out/lstm/<name>.done`) is kept unless `--force`.
fn train_lstm(extra: &[String]) -> Result<()> {
    venv::ensure()?;
    let data = std::fs::canonicalize(data_dir(extra)?)?;
    let force = extra.iter().any(|a| a == "--force");
    let out = std::path::Path::new("out/lstm");
    std::fs::create_dir_all(out).context("creating out/lstm")?;
    for (name, extra_args) in LSTM_MODELS {
        let (checkpoint, done) = (out.join(format!("{name}.pt")), out.join(format!("{name}.done")));
        if force {
            let _ = std::fs::remove_file(&checkpoint);
            let _ = std::fs::remove_file(&done);
        }
        if done.exists() && std::path::Path::new(&format!("models/lstm/{name}.onnx")).exists() {
            eprintln!("==> models/lstm/{name}.onnx: trained by an earlier run (cargo xtask train-lstm --force trains again)");
            continue;
        }
        let what = if name == "all" {
            "training the deployment forecaster on all five scenes".to_owned()
        } else {
            format!("training the forecaster with {name} held out")
        };
        let resuming = if checkpoint.exists() { " (resuming its checkpoint)" } else { "" };
        step(
            &format!("{what}{resuming}"),
            Command::new(venv::python_absolute()?)
                .current_dir("training")
                .args(["-m", "socnav_training.train_lstm", "--scene", name, "--out", "../models/lstm"])
                .args(["--max-minutes", "10"])
                .args(extra_args)
                .arg("--checkpoint")
                .arg(std::path::Path::new("..").join(&checkpoint))
                .arg("--data")
                .arg(&data),
        )?;
        std::fs::write(&done, "").with_context(|| format!("writing {}", done.display()))?;
    }
    Ok(())
}

/// `(demo specs, model name, extra trainer arguments)` of the shipped CNPs; a model on several
/// specs trains on all of them (the first's test split is the one reported).
const CNP_MODELS: [(&[&str], &str, &[&str]); 7] = [
    (&["synthetic_bars"], "bars", &["--epochs", "300", "--lr", "5e-4", "--max-minutes", "12"]),
    (&["eth_ucy"], "eth_ucy_forecast", &["--epochs", "30", "--lr", "5e-4", "--max-minutes", "12"]),
    (&["eth_ucy_plain"], "eth_ucy_plain", &["--epochs", "30", "--lr", "5e-4", "--max-minutes", "12"]),
    (
        &["eth_ucy_plain"],
        "eth_ucy_people",
        &["--surroundings", "people", "--epochs", "30", "--lr", "5e-4", "--max-minutes", "12"],
    ),
    (&["expert"], "expert", &["--epochs", "40", "--lr", "5e-4", "--max-minutes", "15"]),
    (&["expert_held_out"], "expert_held_out", &["--epochs", "40", "--lr", "5e-4", "--max-minutes", "15"]),
    (
        &["expert_held_out", "eth_ucy"],
        "expert_eth_ucy",
        &["--epochs", "30", "--lr", "5e-4", "--max-minutes", "15"],
    ),
];

/// Modification time of `path`, if it exists.
fn modified(path: &str) -> Option<std::time::SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// `cargo xtask train-cnp`: every demonstration folder and model of [`CNP_MODELS`]. Resumable:
/// a demonstration folder newer than its spec, and a model newer than its demonstrations, are
/// kept (`--force` redoes everything).
fn train_cnp(extra: &[String]) -> Result<()> {
    venv::ensure()?;
    let force = extra.iter().any(|a| a == "--force");
    // `--only a,b`: just these models (`expert_dagger`, `expert_dagger_held_out` for the
    // DAgger rounds).
    let only: Option<Vec<String>> = match extra.iter().position(|a| a == "--only") {
        Some(i) => Some(
            extra
                .get(i + 1)
                .context("--only needs model names, e.g. expert,expert_dagger")?
                .split(',')
                .map(str::to_owned)
                .collect(),
        ),
        None => None,
    };
    let wanted = |name: &str| only.as_ref().is_none_or(|o| o.iter().any(|n| n == name));
    let exe = release_socnav()?;
    let mut written: Vec<&str> = Vec::new();
    for (specs, name, args) in CNP_MODELS.into_iter().filter(|(_, name, _)| wanted(name)) {
        for &spec in specs {
            if written.contains(&spec) {
                continue; // several models train on the same demonstrations: write them once
            }
            written.push(spec);
            let (demos, file) = (format!("out/demos/{spec}"), format!("configs/demos/{spec}.toml"));
            let manifest = format!("{demos}/manifest.json");
            if !force && modified(&manifest) > modified(&file) {
                eprintln!("==> {demos} is newer than {file}: kept (--force writes it again)");
                continue;
            }
            step(
                &format!("socnav demos {file} --out {demos}"),
                Command::new(&exe).args(["demos", &file, "--out", &demos]),
            )?;
        }
        let model = format!("models/cnp/{name}.onnx");
        let newest_demos =
            specs.iter().filter_map(|s| modified(&format!("out/demos/{s}/manifest.json"))).max();
        if !force && modified(&model) > newest_demos {
            eprintln!("==> {model} is newer than its demonstrations: kept (--force trains it again)");
            continue;
        }
        let folders: Vec<String> = specs.iter().map(|s| format!("../out/demos/{s}")).collect();
        train_one_cnp(name, &folders, "../models/cnp", args)?;
    }
    for chain in DAGGER_CHAINS.iter().filter(|c| wanted(c.name)) {
        dagger(&exe, chain, force)?;
    }
    Ok(())
}

/// Trains one CNN-CNP on `folders` (relative to `training/`) into `out` (likewise).
fn train_one_cnp(name: &str, folders: &[String], out: &str, args: &[&str]) -> Result<()> {
    step(
        &format!("training the CNN-CNP {name} on {}", folders.join(" + ")),
        Command::new(venv::python_absolute()?)
            .current_dir("training")
            .args(["-m", "socnav_training.train_cnp", "--demos"])
            .args(folders)
            .args(["--out", out, "--name", name])
            .args(args),
    )
}

/// DAgger rounds after the expert's demonstrations: the CNP of the previous round drives
/// (`configs/pipelines/cnp_dwa.toml`), the expert labels the states it visits, and the
/// next CNP trains on everything so far. The last round is `models/cnp/<chain>.onnx`.
const DAGGER_ROUNDS: usize = 3;

/// One DAgger chain: its expert demonstrations and round-0 model, and the family it holds out.
struct DaggerChain {
    /// The last round's model, `models/cnp/<name>.onnx`.
    name: &'static str,
    /// The expert's demonstrations (`out/demos/<demos>`) and round-0 model (`models/cnp/<demos>.onnx`).
    demos: &'static str,
    /// The family never trained on (`held_out` in the rounds' specs).
    held_out: Option<&'static str>,
}

/// The shipped chain trains on every family; the second holds walking_group out, to show how
/// the learner carries to a family it has never seen.
const DAGGER_CHAINS: [DaggerChain; 2] = [
    DaggerChain { name: "expert_dagger", demos: "expert", held_out: None },
    DaggerChain { name: "expert_dagger_held_out", demos: "expert_held_out", held_out: Some("walking_group") },
];

fn dagger(exe: &std::path::Path, chain: &DaggerChain, force: bool) -> Result<()> {
    std::fs::create_dir_all("out/dagger/models")?;
    let mut folders = vec![format!("../out/demos/{}", chain.demos)];
    let mut previous = format!("models/cnp/{}.onnx", chain.demos);
    // The rounds of the held-out chain keep their first names (`round1`, `dagger1`).
    let tag = chain.held_out.map_or("_all", |_| "");
    let held_out = chain.held_out.map(|f| format!("held_out = \"{f}\"\n")).unwrap_or_default();
    for round in 1..=DAGGER_ROUNDS {
        let spec = format!("out/dagger/round{round}{tag}.toml");
        // New seeds each round: 20 training and 2 validation/test episodes per family.
        let seeds = |first: u64, count: u64| format!("[{}, {count}]", first + 10_000 * round as u64);
        let text = format!(
            "# DAgger round {round} of {}, written by `cargo xtask train-cnp`.\n[demos]\nkind = \"expert\"\n\
             pipeline = \"../../configs/pipelines/expert.toml\"\nlearner = \"../../configs/pipelines/cnp_dwa.toml\"\n\
             learner_model = \"../../{previous}\"\nsuite = \"../../configs/suites/francis2023.toml\"\n{held_out}\
             train_seeds = {}\nvalidation_seeds = {}\ntest_seeds = {}\nstride = 2\n",
            chain.name,
            seeds(100_001, 20),
            seeds(200_001, 2),
            seeds(300_001, 2)
        );
        let demos = format!("out/demos/dagger{round}{tag}");
        let manifest = format!("{demos}/manifest.json");
        // The last round is the shipped model.
        let (name, out_dir) = if round == DAGGER_ROUNDS {
            (chain.name.to_owned(), "models/cnp".to_owned())
        } else {
            (format!("round{round}{tag}"), "out/dagger/models".to_owned())
        };
        let model = format!("{out_dir}/{name}.onnx");
        let fresh =
            !force && modified(&manifest) > modified(&previous) && modified(&model) > modified(&manifest);
        folders.push(format!("../{demos}"));
        if fresh {
            eprintln!(
                "==> DAgger round {round} of {}: {model} is newer than its demonstrations: kept",
                chain.name
            );
        } else {
            std::fs::write(&spec, text)?;
            step(
                &format!(
                    "DAgger round {round} of {}: the CNP of round {} drives, the expert labels ({demos})",
                    chain.name,
                    round - 1
                ),
                Command::new(exe).args(["demos", &spec, "--out", &demos]),
            )?;
            let out = format!("../{out_dir}");
            train_one_cnp(&name, &folders, &out, &["--epochs", "40", "--lr", "5e-4", "--max-minutes", "15"])?;
        }
        previous = model;
    }
    Ok(())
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
