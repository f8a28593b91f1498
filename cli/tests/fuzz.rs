//! A bounded fuzz test of what users and plugin authors hand socnav: mutated pipeline TOML (of
//! eight shipped pipelines),
//! scenario TOML, recordings and plugin library files, each fed to the `socnav` binary in a
//! child process. Every case must end with success or socnav's error exit (2) and a message —
//! never a panic (101), a signal or a run over 20 s.
//!
//! `cargo test -p socnav-cli --test fuzz` runs 400 cases from a fixed seed;
//! `cargo xtask fuzz [--cases N] [--seed S]` runs more (`SOCNAV_FUZZ_CASES`, `SOCNAV_FUZZ_SEED`).

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{repo, socnav};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const LIMIT: Duration = Duration::from_secs(20);

/// Values that have broken parsers and planners before: zero, signs, extremes, non-numbers.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "4000000000",
    "18446744073709551615",
    "\"\"",
    "\"x\"",
    "[]",
    "[1e300, 1e300]",
    "[nan, 0.0]",
    "true",
    "{}",
];

fn env_or(key: &str, default: u64) -> u64 {
    std::env::var(key).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// One mutation of TOML-ish text: a value replaced by a nasty one, a line deleted or doubled,
/// a byte changed, or the text cut short.
fn mutate_text(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for _ in 0..rng.random_range(1..=3) {
        if lines.is_empty() {
            break;
        }
        let i = rng.random_range(0..lines.len());
        match rng.random_range(0..10) {
            0..=5 => {
                if let Some(eq) = lines[i].find(" = ") {
                    let v = NASTY[rng.random_range(0..NASTY.len())];
                    lines[i] = format!("{} = {v}", &lines[i][..eq]);
                }
            }
            6 => {
                lines.remove(i);
            }
            7 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            8 => {
                let mut bytes = lines[i].clone().into_bytes();
                if !bytes.is_empty() {
                    let k = rng.random_range(0..bytes.len());
                    bytes[k] = rng.random_range(b' '..=b'~');
                }
                lines[i] = String::from_utf8_lossy(&bytes).into_owned();
            }
            _ => lines.truncate(i),
        }
    }
    lines.join("\n") + "\n"
}

/// A plugin library cut short, or with bytes of its ELF header changed.
fn mutate_library(bytes: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut out = bytes.to_vec();
    if rng.random_bool(0.5) {
        out.truncate(rng.random_range(0..bytes.len()));
    } else {
        for _ in 0..rng.random_range(1..=4) {
            let k = rng.random_range(0..64.min(out.len()));
            out[k] = rng.random();
        }
    }
    out
}

/// Runs the binary; `Err` describes a crash, a panic or a hang.
fn run_case(args: &[&std::ffi::OsStr]) -> Result<(), String> {
    let mut child = socnav()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .env("RUST_BACKTRACE", "0")
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("ran over {} s", LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).ok();
    match status.code() {
        Some(0) => Ok(()),
        Some(2) if stderr.contains("error: ") => Ok(()),
        Some(code) => {
            Err(format!("exit code {code}: {}", stderr.lines().take(3).collect::<Vec<_>>().join(" | ")))
        }
        None => Err(format!(
            "killed by a signal ({status}): {}",
            stderr.lines().take(3).collect::<Vec<_>>().join(" | ")
        )),
    }
}

/// The pipelines whose files are mutated (the learned ones need ONNX Runtime; without it they
/// end in a clear error, which passes).
const PIPELINES: &[&str] =
    &["default", "teb", "expert", "lidar_dwa", "sfm_robot", "orca_robot", "cnp_dwa", "lstm_dwa"];

struct Seeds {
    pipelines: Vec<String>,
    scenario: String,
    short_scenario: PathBuf,
    recording: Vec<String>,
    library: Vec<u8>,
}

fn seeds(dir: &Path) -> Seeds {
    let scenario = std::fs::read_to_string(repo().join("configs/scenarios/doorway.toml")).unwrap();
    let short_scenario = dir.join("short.toml");
    let short = std::fs::read_to_string(repo().join("configs/scenarios/frontal_approach.toml"))
        .unwrap()
        .replace("duration_s = 25.0", "duration_s = 4.0");
    std::fs::write(&short_scenario, short).unwrap();
    let rec = dir.join("seed.jsonl");
    let ok = socnav()
        .arg("run")
        .arg(repo().join("configs/pipelines/default.toml"))
        .arg("--scenario")
        .arg(&short_scenario)
        .arg("--record")
        .arg(&rec)
        .status()
        .unwrap();
    assert!(ok.success());
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_socnav"));
    let lib = exe.parent().unwrap().join("examples/libforecast_cv_library.so");
    assert!(lib.exists(), "{} is missing: `cargo build --workspace --examples`", lib.display());
    // Paths in the files are relative to configs/pipelines/; the mutated copies live elsewhere.
    let root = repo().canonicalize().unwrap();
    let pipelines = PIPELINES
        .iter()
        .map(|name| {
            std::fs::read_to_string(repo().join(format!("configs/pipelines/{name}.toml")))
                .unwrap()
                .replace("\"../../", &format!("\"{}/", root.display()))
        })
        .collect();
    Seeds {
        pipelines,
        scenario,
        short_scenario,
        recording: std::fs::read_to_string(&rec).unwrap().lines().map(str::to_owned).collect(),
        library: std::fs::read(lib).unwrap(),
    }
}

#[test]
fn mutated_inputs_never_crash_panic_or_hang() {
    let cases = env_or("SOCNAV_FUZZ_CASES", 400);
    let seed = env_or("SOCNAV_FUZZ_SEED", 20261215);
    let dir = common::temp_dir("fuzz", "cases");
    let s = seeds(&dir);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut findings = Vec::new();
    let started = Instant::now();
    for case in 0..cases {
        let (what, result) = match case % 4 {
            0 => {
                let p = dir.join("pipeline.toml");
                let seed_text = &s.pipelines[rng.random_range(0..s.pipelines.len())];
                std::fs::write(&p, mutate_text(seed_text, &mut rng)).unwrap();
                (
                    "pipeline",
                    run_case(&[
                        "run".as_ref(),
                        p.as_os_str(),
                        "--scenario".as_ref(),
                        s.short_scenario.as_os_str(),
                    ]),
                )
            }
            1 => {
                let p = dir.join("scenario.toml");
                // The doorway, shortened so a valid mutation stays quick.
                let text = s.scenario.replace("duration_s = 30.0", "duration_s = 4.0");
                std::fs::write(&p, mutate_text(&text, &mut rng)).unwrap();
                let pipeline = repo().join("configs/pipelines/default.toml");
                (
                    "scenario",
                    run_case(&["run".as_ref(), pipeline.as_os_str(), "--scenario".as_ref(), p.as_os_str()]),
                )
            }
            2 => {
                let p = dir.join("recording.jsonl");
                let mut lines = s.recording.clone();
                let i = rng.random_range(0..lines.len());
                match rng.random_range(0..4) {
                    0 => lines.truncate(i),
                    1 => {
                        lines.remove(i);
                    }
                    2 => lines[i] = mutate_text(&lines[i].replace(',', "\n"), &mut rng).replace('\n', ","),
                    _ => {
                        let cut = rng.random_range(0..=lines[i].len());
                        lines[i].truncate(cut);
                    }
                }
                std::fs::write(&p, lines.join("\n")).unwrap();
                let out = dir.join("render.svg");
                (
                    "recording",
                    run_case(&["render".as_ref(), p.as_os_str(), "--out".as_ref(), out.as_os_str()]),
                )
            }
            _ => {
                let p = dir.join(format!("libmutated{case}.so"));
                std::fs::write(&p, mutate_library(&s.library, &mut rng)).unwrap();
                let r = run_case(&["plugins".as_ref(), "--library".as_ref(), p.as_os_str()]);
                std::fs::remove_file(&p).ok();
                ("library", r)
            }
        };
        if let Err(e) = result {
            let kept = dir.join(format!("finding-{case}-{what}"));
            for f in ["pipeline.toml", "scenario.toml", "recording.jsonl"] {
                let _ = std::fs::copy(dir.join(f), kept.with_extension(f));
            }
            findings.push(format!("case {case} ({what}): {e}"));
        }
    }
    eprintln!("{cases} cases in {:.1} s", started.elapsed().as_secs_f64());
    if findings.is_empty() {
        std::fs::remove_dir_all(&dir).ok();
    }
    assert!(
        findings.is_empty(),
        "{} finding(s) (inputs kept in {}):\n{}",
        findings.len(),
        dir.display(),
        findings.join("\n")
    );
}
