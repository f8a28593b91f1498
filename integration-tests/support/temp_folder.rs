//! [`TempFolder`]: a test's own temporary folder, removed when the test ends (pass or fail),
//! so that test runs leave nothing behind in the system's temporary directory. Set
//! `SOCNAV_KEEP_TEST_DIRS=1` to keep them for a look after a failure (their paths are
//! printed). Shared by the integration tests and the `socnav` binary's tests
//! (`#[path]`-included by their `common` modules).

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::Path;

/// A fresh folder named `<prefix>…` in the temporary directory, deleted on drop
/// (`tempfile::TempDir`), with the `Path` methods and `Command::arg` a path takes.
pub struct TempFolder(tempfile::TempDir);

impl TempFolder {
    /// Creates the folder; its name starts with `prefix`.
    pub fn new(prefix: &str) -> Self {
        let keep = std::env::var_os("SOCNAV_KEEP_TEST_DIRS").is_some();
        let dir = tempfile::Builder::new()
            .prefix(prefix)
            .disable_cleanup(keep)
            .tempdir()
            .expect("creating a temporary folder");
        if keep {
            eprintln!("kept: {}", dir.path().display());
        }
        Self(dir)
    }
}

impl Deref for TempFolder {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for TempFolder {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<OsStr> for TempFolder {
    fn as_ref(&self) -> &OsStr {
        self.0.path().as_os_str()
    }
}
