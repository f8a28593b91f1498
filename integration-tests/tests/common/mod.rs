//! Paths shared by the integration tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::PathBuf;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A file under `configs/`.
pub fn config(rel: &str) -> PathBuf {
    repo().join("configs").join(rel)
}

#[path = "../../support/temp_folder.rs"]
mod temp_folder;
pub use temp_folder::TempFolder;

/// A fresh temporary folder for one test, removed when it ends.
pub fn temp_dir(name: &str) -> TempFolder {
    TempFolder::new(&format!("socnav-it-{name}-"))
}

/// A plugin library built as a `cdylib` example of some workspace package (`cargo test`
/// builds every example; a lone `cargo test --test X` does not, hence the message).
pub fn example_library(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(|p| p.parent()).unwrap();
    let file = format!("{}{name}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    let path = profile_dir.join("examples").join(file);
    assert!(
        path.exists(),
        "{} is missing: build the plugin libraries with `cargo build --workspace --examples` (cargo test --workspace builds them)",
        path.display()
    );
    path
}

/// The third-party example plugin, built in release mode as its README says (its own
/// target folder, so this does not wait on the workspace's build lock).
pub fn third_party_library() -> PathBuf {
    let manifest = repo().join("examples/third-party-plugin/Cargo.toml");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["build", "--release", "--quiet", "--manifest-path"])
        .arg(&manifest)
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building {} failed", manifest.display());
    let file = format!("{}third_party_plugin{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    repo().join("examples/third-party-plugin/target/release").join(file)
}
