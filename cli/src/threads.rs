//! `--threads N` of `socnav eval` and `socnav ablate`: the size of the worker pool episodes run
//! on. Results are ordered by (scenario, seed), so the figures do not depend on it.

use crate::RunError;

/// Sets the global worker pool to `threads` (`None`: one per core). Call once, before any
/// episode runs.
pub fn set_worker_threads(threads: Option<usize>) -> Result<(), RunError> {
    let Some(n) = threads else { return Ok(()) };
    if !(1..=1024).contains(&n) {
        return Err(RunError::Arguments(format!("--threads must be in 1..=1024, got {n}")));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| RunError::Arguments(format!("--threads {n}: {e}")))
}
