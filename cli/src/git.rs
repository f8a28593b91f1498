//! The repository's state for manifests: `git` run where socnav runs.

/// `git ARGS`' trimmed output, or `None` when git is missing or fails.
pub fn git(args: &[&str]) -> Option<String> {
    let out = std::process::Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// The current commit, or `unknown`: asked of git once per process (an evaluation that writes
/// an MCAP per episode would otherwise start git for each).
pub fn commit() -> String {
    static COMMIT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    COMMIT.get_or_init(|| git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into())).clone()
}
