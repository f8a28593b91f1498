//! The project's Python environment, `.venv`: `training/requirements.txt` (torch, onnx,
//! onnxruntime==1.31.1, numpy) and `python/requirements.txt` (maturin, gymnasium,
//! stable-baselines3, pytest) installed once, then the Python package `socnav` built from
//! `python/` (`pip install ./python`, maturin, abi3). socnav's ONNX plugins load ONNX Runtime
//! from this venv's `onnxruntime` wheel unless `ORT_DYLIB_PATH` names another library.
//!
//! Idempotent: the installed requirements are stamped into `.venv/socnav-requirements.txt`;
//! when they match the two files nothing is installed again. The package is stamped with a
//! fingerprint (path, size, modification time) of the Rust and Python sources it is built
//! from, and rebuilt only when that changes.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::step;

const VENV: &str = ".venv";
const REQUIREMENTS: &str = "training/requirements.txt";
const PACKAGE_REQUIREMENTS: &str = "python/requirements.txt";
const STAMP: &str = ".venv/socnav-requirements.txt";
const PACKAGE_STAMP: &str = ".venv/socnav-package.stamp";
/// What the Python package is built from (every crate it links, and itself).
const PACKAGE_SOURCES: &[&str] = &[
    "Cargo.toml",
    "Cargo.lock",
    "python",
    "gym",
    "sim",
    "core",
    "cli",
    "plugins",
    "plugin-host",
    "transport",
    "onnx",
    "datasets",
    "demos",
];

/// The venv's Python interpreter, relative to the repository root.
pub fn python() -> PathBuf {
    if cfg!(windows) {
        Path::new(VENV).join("Scripts").join("python.exe")
    } else {
        Path::new(VENV).join("bin").join("python")
    }
}

/// The venv's Python as an absolute path — not canonicalised: resolving the symlink would
/// leave the venv for the base interpreter.
pub fn python_absolute() -> Result<PathBuf> {
    Ok(std::env::current_dir().context("current directory")?.join(python()))
}

/// Creates `.venv` and installs the pinned requirements, unless that is already done; then
/// the Python package, unless its sources are unchanged since it was installed.
pub fn ensure() -> Result<()> {
    ensure_requirements()?;
    ensure_package()
}

fn ensure_requirements() -> Result<()> {
    let mut wanted = String::new();
    for file in [REQUIREMENTS, PACKAGE_REQUIREMENTS] {
        wanted += &std::fs::read_to_string(file).with_context(|| format!("reading {file}"))?;
    }
    let installed = std::fs::read_to_string(STAMP).unwrap_or_default();
    if python().is_file() && installed == wanted {
        eprintln!("==> Python venv {VENV} is up to date ({REQUIREMENTS}, {PACKAGE_REQUIREMENTS})");
        return Ok(());
    }
    if !python().is_file() {
        let system = system_python()?;
        step(
            &format!("creating the Python venv {VENV} with {system}"),
            Command::new(&system).args(["-m", "venv", VENV]),
        )?;
    }
    step(
        &format!(
            "installing {REQUIREMENTS} and {PACKAGE_REQUIREMENTS} into {VENV} (torch's Linux wheel brings about 3 GB \
             of CUDA packages; this happens once)"
        ),
        Command::new(python()).args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "-q",
            "-r",
            REQUIREMENTS,
            "-r",
            PACKAGE_REQUIREMENTS,
        ]),
    )?;
    std::fs::write(STAMP, wanted).with_context(|| format!("writing {STAMP}"))?;
    Ok(())
}

/// `pip install ./python` into the venv, with the venv's maturin (no build isolation, so no
/// download), when the package's sources changed since the last install.
fn ensure_package() -> Result<()> {
    let fingerprint = sources_fingerprint()?;
    if std::fs::read_to_string(PACKAGE_STAMP).ok().as_deref() == Some(fingerprint.as_str()) {
        eprintln!("==> Python package socnav is up to date in {VENV} (python/)");
        return Ok(());
    }
    let bin = std::env::current_dir().context("current directory")?.join(VENV).join("bin");
    let path = std::env::join_paths(
        std::iter::once(bin).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .context("PATH")?;
    step(
        "pip install ./python (the Python package socnav: maturin builds the Rust core in release, minutes the first time)",
        Command::new(python())
            .args(["-m", "pip", "install", "--disable-pip-version-check", "-q", "--no-build-isolation", "--no-deps", "./python"])
            .env("PATH", path),
    )?;
    std::fs::write(PACKAGE_STAMP, fingerprint).with_context(|| format!("writing {PACKAGE_STAMP}"))?;
    Ok(())
}

/// Path, size and modification time of every file the package is built from, hashed.
fn sources_fingerprint() -> Result<String> {
    use std::hash::{Hash, Hasher};
    let mut files = Vec::new();
    for root in PACKAGE_SOURCES {
        collect_files(Path::new(root), &mut files)?;
    }
    files.sort();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    for path in &files {
        let meta = std::fs::metadata(path).with_context(|| format!("reading {}", path.display()))?;
        (path, meta.len(), meta.modified().ok()).hash(&mut hasher);
    }
    Ok(format!("{:016x} over {} files\n", hasher.finish(), files.len()))
}

fn collect_files(path: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let meta = std::fs::symlink_metadata(path).with_context(|| format!("reading {}", path.display()))?;
    if meta.is_file() {
        out.push(path.to_owned());
    } else if meta.is_dir() {
        for entry in std::fs::read_dir(path).with_context(|| format!("listing {}", path.display()))? {
            let entry = entry?.path();
            let name = entry.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            // Build outputs and caches are not sources.
            if !matches!(name, "target" | "__pycache__" | ".pytest_cache") && !name.ends_with(".egg-info") {
                collect_files(&entry, out)?;
            }
        }
    }
    Ok(())
}

/// `python3.11`, `python3` or `python`, whichever is ≥ 3.10.
fn system_python() -> Result<String> {
    for candidate in ["python3.11", "python3", "python"] {
        let Ok(out) =
            Command::new(candidate).args(["-c", "import sys; print(sys.version_info >= (3, 10))"]).output()
        else {
            continue;
        };
        if out.status.success() && String::from_utf8_lossy(&out.stdout).trim() == "True" {
            return Ok(candidate.to_owned());
        }
    }
    bail!("Python ≥ 3.10 with the venv module is needed for training and ONNX Runtime (tried python3.11, python3, python)")
}
