//! [`TempFolder`]: a test's own temporary folder, removed when the test ends (pass or fail),
//! so that test runs leave nothing behind in the system's temporary directory. Set
//! `SOCNAV_KEEP_TEST_DIRS=1` to keep them for a look after a failure (their paths are
//! printed). Shared by the integration tests and the `socnav` binary's tests
//! (`#[path]`-included by their `common` modules).

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};

/// A fresh folder named `<prefix>…` in the temporary directory, deleted on drop.
pub struct TempFolder {
    dir: Option<tempfile::TempDir>,
    path: PathBuf,
}

impl TempFolder {
    /// Creates the folder; its name starts with `prefix`.
    pub fn new(prefix: &str) -> Self {
        let dir = tempfile::Builder::new().prefix(prefix).tempdir().expect("creating a temporary folder");
        let path = dir.path().to_path_buf();
        if std::env::var_os("SOCNAV_KEEP_TEST_DIRS").is_some() {
            eprintln!("kept: {}", path.display());
            let _kept = dir.keep();
            return Self { dir: None, path };
        }
        Self { dir: Some(dir), path }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempFolder {
    fn drop(&mut self) {
        if let Some(dir) = self.dir.take() {
            // Best effort: a folder a crashed child still holds is left to the system.
            let _ = dir.close();
        }
    }
}

impl Deref for TempFolder {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TempFolder {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<OsStr> for TempFolder {
    fn as_ref(&self) -> &OsStr {
        self.path.as_os_str()
    }
}
