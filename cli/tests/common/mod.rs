//! Helpers shared by the `socnav` binary's tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The `socnav` binary, run from the repository root.
pub fn socnav() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_socnav"));
    c.current_dir(repo());
    c
}

#[path = "../../../integration-tests/support/temp_folder.rs"]
mod temp_folder;
pub use temp_folder::TempFolder;

/// A fresh temporary folder `socnav-<prefix>-<name>-…`, removed when the test ends.
pub fn temp_dir(prefix: &str, name: &str) -> TempFolder {
    TempFolder::new(&format!("socnav-{prefix}-{name}-"))
}

/// `socnav run PIPELINE --scenario SCENARIO --seed 1 --json`, which must exit 0; its metrics.
pub fn run_seed_one(pipeline: &str, scenario: &str) -> serde_json::Value {
    let out =
        socnav().args(["run", pipeline, "--scenario", scenario, "--seed", "1", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}
