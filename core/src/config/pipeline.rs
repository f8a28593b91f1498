//! The pipeline file: `[pipeline]` plus one table per stage.
//!
//! ```toml
//! [pipeline]
//! name = "default"
//! rate_hz = 10.0
//!
//! [perception]
//! plugin = "groundtruth"
//!
//! [forecaster]
//! plugin = "constant-velocity"
//! horizon_s = 4.8
//!
//! [social]
//! plugin = "goal"
//!
//! [kinematic]
//! plugin = "dwa"
//! sim_time = 1.7
//! ```

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::document::Document;
use super::error::ConfigError;
use super::stage_config::{PipelineInfo, StageConfig};
use crate::stage::StageKind;

/// The `[pipeline]` table.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSection {
    /// Pipeline name; also the prefix of its inter-process service names.
    pub name: String,
    /// Control rate, Hz.
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
    /// Free text.
    #[serde(default)]
    pub description: String,
}

fn default_rate_hz() -> f64 {
    10.0
}

/// How a multi-process run synchronises its stages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransportMode {
    /// Simulated time: every tick waits for each stage (bit-identical to an in-process run).
    #[default]
    Lockstep,
    /// Wall-clock time at `rate_hz`: each stage uses the latest sample of its inputs.
    Realtime,
}

/// What the launcher does when a stage process dies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    /// Report it and leave it dead (the watchdog keeps the robot stopped).
    #[default]
    Never,
    /// Start it again, up to `max_restarts` times.
    OnFailure,
}

/// The optional `[transport]` table: multi-process settings (ignored in-process).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TransportSection {
    /// Lockstep or real time.
    pub mode: TransportMode,
    /// Without a velocity command for this long, the command side sends zero velocity, ms.
    pub watchdog_ms: u64,
    /// How long the simulator side waits for every stage process to connect, s.
    pub startup_timeout_s: f64,
    /// What to do when a stage process dies.
    pub restart: RestartPolicy,
    /// Restarts allowed per stage.
    pub max_restarts: u32,
    /// Keeps this pipeline's services apart from another copy of the same pipeline running at
    /// the same time (two robots, two launches): services are `socnav/<name>/<namespace>/…`.
    /// Empty: `socnav/<name>/…`. `socnav launch` gives each launch its own namespace unless
    /// one is set; `socnav node --namespace` overrides it.
    pub namespace: String,
}

impl Default for TransportSection {
    fn default() -> Self {
        Self {
            mode: TransportMode::Lockstep,
            watchdog_ms: 500,
            startup_timeout_s: 30.0,
            restart: RestartPolicy::Never,
            max_restarts: 3,
            namespace: String::new(),
        }
    }
}

impl TransportSection {
    /// `Err(what is wrong)` unless `ns` can be a namespace (part of the service names).
    pub fn check_namespace(ns: &str) -> Result<(), String> {
        if is_service_word(ns, MAX_NAMESPACE_LEN) {
            Ok(())
        } else {
            Err(format!("must be at most {MAX_NAMESPACE_LEN} ASCII letters, digits, '-' or '_', got {ns:?}"))
        }
    }

    /// The watchdog's time in pipeline ticks at `rate_hz`, rounded up, at least one: how far
    /// behind a real-time input or command may be before it counts as stale.
    pub fn watchdog_ticks(&self, rate_hz: f64) -> u64 {
        ((self.watchdog_ms as f64 / 1000.0) * rate_hz).ceil().max(1.0) as u64
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // the stage tables are read through `Section`s, not these fields
struct PipelineShape {
    pipeline: toml::Table,
    #[serde(default)]
    transport: Option<toml::Table>,
    perception: toml::Table,
    forecaster: toml::Table,
    social: toml::Table,
    kinematic: toml::Table,
}

/// A whole pipeline file, checked for shape; each stage's own parameters are checked by its
/// plugin's factory.
#[derive(Clone, Debug)]
pub struct PipelineConfig {
    /// The `[pipeline]` table.
    pub pipeline: PipelineSection,
    /// `[transport]` (defaults when absent).
    pub transport: TransportSection,
    /// `[perception]`.
    pub perception: StageConfig,
    /// `[forecaster]`.
    pub forecaster: StageConfig,
    /// `[social]`.
    pub social: StageConfig,
    /// `[kinematic]`.
    pub kinematic: StageConfig,
    document: Arc<Document>,
}

/// Longest pipeline name: it becomes part of shared-memory service and node names.
pub const MAX_PIPELINE_NAME_LEN: usize = 64;
/// Longest `[transport] namespace`.
pub const MAX_NAMESPACE_LEN: usize = 32;

/// At most `max` ASCII letters, digits, '-' or '_' (empty allowed).
fn is_service_word(s: &str, max: usize) -> bool {
    s.len() <= max && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl PipelineConfig {
    /// Reads a pipeline file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_document(Document::load(path)?)
    }

    /// Parses pipeline text; `path` names it in messages and anchors relative paths.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::from_document(Document::parse(path, text.to_owned())?)
    }

    fn from_document(doc: Arc<Document>) -> Result<Self, ConfigError> {
        let root = doc.root();
        root.parse::<PipelineShape>()?;
        let pipeline_section = root.subsection("pipeline").expect("shape checked");
        let pipeline: PipelineSection = pipeline_section.parse()?;
        if !(pipeline.rate_hz.is_finite() && pipeline.rate_hz > 0.0 && pipeline.rate_hz <= 1000.0) {
            return Err(pipeline_section.error(
                "rate_hz",
                format!("must be in (0, 1000] Hz, got {}", crate::config::show_value(pipeline.rate_hz)),
            ));
        }
        if pipeline.name.is_empty() || !is_service_word(&pipeline.name, MAX_PIPELINE_NAME_LEN) {
            return Err(pipeline_section.error(
                "name",
                format!(
                    "must be 1 to {MAX_PIPELINE_NAME_LEN} ASCII letters, digits, '-' or '_', got {:?}",
                    pipeline.name
                ),
            ));
        }
        let transport: TransportSection = match root.subsection("transport") {
            Some(t) => {
                let parsed: TransportSection = t.parse()?;
                if parsed.watchdog_ms == 0 {
                    return Err(t.error("watchdog_ms", "must be > 0"));
                }
                TransportSection::check_namespace(&parsed.namespace).map_err(|m| t.error("namespace", m))?;
                if !(parsed.startup_timeout_s > 0.0 && parsed.startup_timeout_s.is_finite()) {
                    return Err(t.error(
                        "startup_timeout_s",
                        format!("must be > 0, got {}", crate::config::show_value(parsed.startup_timeout_s)),
                    ));
                }
                parsed
            }
            None => TransportSection::default(),
        };
        let info = PipelineInfo { name: pipeline.name.clone(), rate_hz: pipeline.rate_hz };
        let stage = |kind: StageKind| {
            let section = root.subsection(kind.table_name()).expect("shape checked");
            StageConfig::from_section(kind, section, info.clone())
        };
        Ok(Self {
            perception: stage(StageKind::Perception)?,
            forecaster: stage(StageKind::Forecaster)?,
            social: stage(StageKind::Social)?,
            kinematic: stage(StageKind::Kinematic)?,
            transport,
            pipeline,
            document: doc,
        })
    }

    /// The pipeline's name and rate, as each stage sees them.
    pub fn info(&self) -> PipelineInfo {
        PipelineInfo { name: self.pipeline.name.clone(), rate_hz: self.pipeline.rate_hz }
    }

    /// The stage config of one kind.
    pub fn stage(&self, kind: StageKind) -> &StageConfig {
        match kind {
            StageKind::Perception => &self.perception,
            StageKind::Forecaster => &self.forecaster,
            StageKind::Social => &self.social,
            StageKind::Kinematic => &self.kinematic,
        }
    }

    /// Mutable stage config of one kind (to swap a plugin or override a parameter).
    pub fn stage_mut(&mut self, kind: StageKind) -> &mut StageConfig {
        match kind {
            StageKind::Perception => &mut self.perception,
            StageKind::Forecaster => &mut self.forecaster,
            StageKind::Social => &mut self.social,
            StageKind::Kinematic => &mut self.kinematic,
        }
    }

    /// The source document.
    pub fn document(&self) -> &Arc<Document> {
        &self.document
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[pipeline]
name = "t"
rate_hz = 10.0

[perception]
plugin = "groundtruth"

[forecaster]
plugin = "constant-velocity"
horizon_s = 4.8

[social]
plugin = "goal"

[kinematic]
plugin = "dwa"
"#;

    #[test]
    fn parses_stage_tables() {
        let p = PipelineConfig::parse(Path::new("p.toml"), GOOD).unwrap();
        assert_eq!(p.forecaster.plugin(), "constant-velocity");
        assert!(p.forecaster.params().table().contains_key("horizon_s"));
        assert!(!p.forecaster.params().table().contains_key("plugin"));
        assert_eq!(p.info().rate_hz, 10.0);
    }

    #[test]
    fn unknown_top_level_table_is_rejected_with_line() {
        let text = format!("{GOOD}\n[extra]\nx = 1\n");
        let err = PipelineConfig::parse(Path::new("p.toml"), &text).unwrap_err().to_string();
        assert!(err.contains("`extra`") && err.contains("unknown field"), "{err}");
        assert!(err.starts_with("p.toml:19:2:"), "{err}");
    }

    #[test]
    fn missing_plugin_key_is_reported() {
        let text = GOOD.replace("plugin = \"goal\"", "speed = 1");
        let err = PipelineConfig::parse(Path::new("p.toml"), &text).unwrap_err().to_string();
        assert!(err.contains("`social.plugin`") && err.contains("missing"), "{err}");
    }

    #[test]
    fn required_signs_name_the_first_bad_key_with_its_line() {
        let p = PipelineConfig::parse(Path::new("p.toml"), GOOD).unwrap();
        let cfg = &p.forecaster;
        assert!(cfg.require_positive(&[("horizon_s", 4.8), ("dt_s", 0.4)]).is_ok());
        assert!(cfg.require_non_negative(&[("horizon_s", 0.0)]).is_ok());
        let err = cfg.require_positive(&[("dt_s", 0.4), ("horizon_s", 0.0)]).unwrap_err().to_string();
        assert!(err.starts_with("p.toml:11:1: `forecaster.horizon_s`"), "{err}");
        assert!(err.contains("must be > 0, got 0"), "{err}");
        for bad in [f64::NAN, f64::INFINITY, -1.0] {
            let err = cfg.require_non_negative(&[("horizon_s", bad)]).unwrap_err().to_string();
            assert!(err.contains("must be ≥ 0, got"), "{err}");
        }
    }

    #[test]
    fn bad_rate_is_reported() {
        let text = GOOD.replace("rate_hz = 10.0", "rate_hz = -2.0");
        let err = PipelineConfig::parse(Path::new("p.toml"), &text).unwrap_err().to_string();
        assert!(err.starts_with("p.toml:4:1: `pipeline.rate_hz`"), "{err}");
    }
}
