//! `socnav ablate EXPERIMENT --out DIR`: a matrix of pipeline variants over a suite.
//!
//! ```toml
//! [experiment]
//! name = "forecast-ablation"
//! base = "../pipelines/default.toml"
//! suite = "../suites/default.toml"
//! seed = 1                 # episode i of a scenario uses seed + i
//! episodes = 10            # per scenario (default: the suite's)
//!
//! [[variant]]              # explicit variants …
//! name = "ORCA-robot"
//! pipeline = "../pipelines/orca_robot.toml"
//!
//! [[variant]]
//! name = "no forecast"
//! set = { "forecaster.plugin" = "static" }
//!
//! [[axis]]                 # … and/or axes, whose cartesian product is applied to `base`
//! key = "kinematic.sim_time"
//! values = [1.0, 1.7, 2.5]
//! ```
//!
//! Overrides are `stage.key`: `stage.plugin = "name"` swaps the plugin (its parameters start
//! from the new plugin's defaults), any other key sets that parameter. Outputs: `table.md`
//! (variants × metrics over the suite, then per scenario), `episodes.csv`, `results.json`,
//! `charts/<metric>.svg` (means with 95 % CI) and `manifest.json` (experiment and variant
//! config hashes, git commit, seeds, versions, the command to rerun). Every number is
//! deterministic: a rerun gives identical files.

mod chart;
mod experiment;
mod outputs;

pub use experiment::{fnv1a64, Experiment, Variant};
pub use outputs::{write_all, VariantResult};

use crate::eval::{evaluate, summarize};
use crate::RunError;

/// Runs every variant of `exp`; after Ctrl-C ([`crate::interrupt`]) the variants done so far
/// (the last one possibly partial) are returned.
pub fn run(exp: &Experiment, progress: bool) -> Result<Vec<VariantResult>, RunError> {
    let mut results = Vec::new();
    for v in &exp.variants {
        if crate::interrupt::requested() {
            break;
        }
        let rows = evaluate(&v.config, &exp.suite, exp.episodes, exp.seed, progress)?;
        if rows.is_empty() {
            break;
        }
        let summary = summarize(&rows);
        results.push(VariantResult { name: v.name.clone(), config_hash: v.config_hash(), rows, summary });
    }
    Ok(results)
}
