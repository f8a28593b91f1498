//! The project's Python environment, `.venv`: `training/requirements.txt` (torch, onnx,
//! onnxruntime==1.31.1, numpy) installed once. socnav's ONNX plugins load ONNX Runtime from
//! this venv's `onnxruntime` wheel unless `ORT_DYLIB_PATH` names another library.
//!
//! Idempotent: the installed requirements are stamped into `.venv/socnav-requirements.txt`;
//! when they match `training/requirements.txt` nothing is installed again.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::step;

const VENV: &str = ".venv";
const REQUIREMENTS: &str = "training/requirements.txt";
const STAMP: &str = ".venv/socnav-requirements.txt";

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

/// Creates `.venv` and installs the pinned requirements, unless that is already done.
pub fn ensure() -> Result<()> {
    let wanted = std::fs::read_to_string(REQUIREMENTS).with_context(|| format!("reading {REQUIREMENTS}"))?;
    let installed = std::fs::read_to_string(STAMP).unwrap_or_default();
    if python().is_file() && installed == wanted {
        eprintln!("==> Python venv {VENV} is up to date ({REQUIREMENTS})");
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
            "installing {REQUIREMENTS} into {VENV} (torch's Linux wheel brings about 3 GB of CUDA packages; \
             this happens once)"
        ),
        Command::new(python()).args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "-q",
            "-r",
            REQUIREMENTS,
        ]),
    )?;
    std::fs::write(STAMP, wanted).with_context(|| format!("writing {STAMP}"))?;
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
