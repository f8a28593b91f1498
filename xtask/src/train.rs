//! `cargo xtask train-lstm` and `cargo xtask train-cnp`: the models under `models/`, trained
//! resumably (what is newer than its inputs is kept).

use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::{release_socnav, step, venv};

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
pub(crate) fn train_lstm(extra: &[String]) -> Result<()> {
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
pub(crate) fn train_cnp(extra: &[String]) -> Result<()> {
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
