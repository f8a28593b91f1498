//! Scenario suites (`configs/suites/*.toml`): a name, episodes per scenario, and the scenario
//! files, relative to the suite file. `socnav eval`, `socnav ablate` and `socnav demos` read them.
//!
//! ```toml
//! [suite]
//! name = "francis2023"
//! episodes = 10
//!
//! [[scenario]]
//! file = "../scenarios/frontal_approach.toml"
//! episodes = 20            # optional: overrides the suite's count for this scenario
//! ```

use std::path::Path;

use serde::Deserialize;
use socnav_core::config::Document;
use socnav_core::ConfigError;

use crate::scenario::Scenario;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    suite: SuiteMeta,
    scenario: Vec<SuiteEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteMeta {
    name: String,
    #[serde(default = "ten")]
    episodes: usize,
}

fn ten() -> usize {
    10
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteEntry {
    file: String,
    #[serde(default)]
    episodes: Option<usize>,
}

/// A loaded suite.
#[derive(Clone, Debug)]
pub struct Suite {
    /// Suite name.
    pub name: String,
    /// Scenarios with their episode counts.
    pub scenarios: Vec<(Scenario, usize)>,
}

impl Suite {
    /// Reads a suite file and every scenario it names; errors name file, line and key.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let doc = Document::load(path)?;
        let root = doc.root();
        let f: SuiteFile = root.parse()?;
        let mut scenarios = Vec::new();
        for (i, e) in f.scenario.iter().enumerate() {
            let file = root.resolve_path(&e.file);
            if !file.exists() {
                return Err(root.file_error(
                    &format!("scenario.{i}.file"),
                    format!("{} does not exist", file.display()),
                ));
            }
            scenarios.push((Scenario::load(&file)?, e.episodes.unwrap_or(f.suite.episodes)));
        }
        Ok(Self { name: f.suite.name, scenarios })
    }
}
