//! [`StageConfig`]: one stage's table of a pipeline file — which plugin (or library), and that
//! plugin's own parameters with their locations — and [`PipelineInfo`], what every stage learns
//! about the pipeline it is in.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::document::{Document, Section};
use super::error::ConfigError;
use crate::stage::StageKind;

/// What every stage may know about the pipeline it runs in.
#[derive(Clone, Debug, PartialEq)]
pub struct PipelineInfo {
    /// Pipeline name.
    pub name: String,
    /// Control rate, Hz.
    pub rate_hz: f64,
}

impl PipelineInfo {
    /// Control period, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// Accepts any keys; only `plugin` and `library` are read here.
#[derive(Deserialize)]
struct PluginKey {
    plugin: Option<toml::Value>,
    library: Option<toml::Value>,
}

/// One stage's table: which plugin, and that plugin's own parameters.
#[derive(Clone, Debug)]
pub struct StageConfig {
    kind: StageKind,
    plugin: String,
    library: Option<PathBuf>,
    params: Section,
    pipeline: PipelineInfo,
}

impl StageConfig {
    pub(super) fn from_section(
        kind: StageKind,
        section: Section,
        pipeline: PipelineInfo,
    ) -> Result<Self, ConfigError> {
        let key: PluginKey = section.parse()?;
        let string = |key: &str, v: toml::Value| match v {
            toml::Value::String(s) => Ok(s),
            other => Err(section.error(key, format!("expected a string, found {}", other.type_str()))),
        };
        let (plugin, library) = match (key.plugin, key.library) {
            (Some(p), None) => (string("plugin", p)?, None),
            (None, Some(l)) => {
                let written = string("library", l)?;
                let path = section.resolve_path(&written);
                (written, Some(path))
            }
            (Some(_), Some(_)) => {
                return Err(section.error("library", "set either `plugin` or `library`, not both"));
            }
            (None, None) => {
                return Err(section.error(
                    "plugin",
                    format!(
                        "missing `plugin = \"name\"` (or `library = \"path/libname.so\"`) in [{}]",
                        kind.table_name()
                    ),
                ))
            }
        };
        Ok(Self { kind, plugin, library, params: section.without(&["plugin", "library"]), pipeline })
    }

    /// Rebuilds a stage config on the plugin side of the C ABI from what the host sent: the
    /// file's path and text (so errors name its lines) and the effective parameter values.
    pub fn from_abi(
        kind: StageKind,
        path: &str,
        source: &str,
        params_toml: &str,
        pipeline: PipelineInfo,
    ) -> Result<Self, ConfigError> {
        let doc = Document::parse(Path::new(path), source.to_owned())?;
        let params: toml::Table = toml::from_str(params_toml).map_err(|e| ConfigError::Syntax {
            location: super::Location { path: path.into(), line: 1, column: 1 },
            message: format!("parameters sent by the host are not TOML: {}", e.message()),
        })?;
        let section = match doc.root().subsection(kind.table_name()) {
            Some(s) => s.with_table(params),
            None => {
                // Built in code, not from this file: locate errors at the file's start.
                doc.root().with_table(params)
            }
        };
        Ok(Self {
            kind,
            plugin: String::new(),
            library: None,
            params: section.without(&["plugin", "library"]),
            pipeline,
        })
    }

    /// What crosses the C ABI: the file's path and text, and the parameters as TOML.
    pub fn abi_parts(&self) -> (String, String, String) {
        let doc = self.params.document();
        let params = toml::to_string(self.params.table()).unwrap_or_default();
        (doc.path().display().to_string(), doc.source().to_owned(), params)
    }

    /// The shared library named by `library = "…"`, resolved against the config file's folder.
    pub fn library(&self) -> Option<&Path> {
        self.library.as_deref()
    }

    /// An error about the `library` key (a load, version or create failure).
    pub fn library_error(&self, message: impl Into<String>) -> ConfigError {
        self.params.file_error("library", message)
    }

    /// A stage config from TOML text (the table body, without `[stage]`), for tests and
    /// programmatic pipelines. `plugin` must be present.
    pub fn from_toml_str(
        kind: StageKind,
        toml_body: &str,
        pipeline: PipelineInfo,
    ) -> Result<Self, ConfigError> {
        let text = format!("[{}]\n{toml_body}", kind.table_name());
        let doc = Document::parse(Path::new("<inline>"), text)?;
        let section = doc.root().subsection(kind.table_name()).expect("table just written");
        Self::from_section(kind, section, pipeline)
    }

    /// The stage kind (which table it came from).
    pub fn kind(&self) -> StageKind {
        self.kind
    }

    /// The registry name after `plugin =` (or the library path as written).
    pub fn plugin(&self) -> &str {
        &self.plugin
    }

    /// The plugin's parameters (the table minus `plugin` / `library`).
    pub fn params(&self) -> &Section {
        &self.params
    }

    /// Parses the plugin's parameters into `T` (use `#[serde(deny_unknown_fields)]`).
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        self.params.parse()
    }

    /// A validation error about one parameter: `cfg.invalid("horizon_s", "must be > 0, got -1")`.
    pub fn invalid(&self, key: &str, message: impl Into<String>) -> ConfigError {
        self.params.error(key, message)
    }

    /// Every value finite and > 0, or an error naming the first that is not (`must be > 0,
    /// got -1`): the check nearly every plugin makes of its rates, lengths and weights.
    pub fn require_positive(&self, values: &[(&str, f64)]) -> Result<(), ConfigError> {
        match values.iter().find_map(|(key, v)| Some((key, super::checks::not_positive(*v)?))) {
            Some((key, why)) => Err(self.invalid(key, why)),
            None => Ok(()),
        }
    }

    /// Every value a limit that narrows the base's (> 0, or `+∞`: left to the base), or an
    /// error naming the first that is not ([`checks::not_a_limit`](super::checks::not_a_limit)).
    pub fn require_limits(&self, values: &[(&str, f64)]) -> Result<(), ConfigError> {
        match values.iter().find_map(|(key, v)| Some((key, super::checks::not_a_limit(*v)?))) {
            Some((key, why)) => Err(self.invalid(key, why)),
            None => Ok(()),
        }
    }

    /// Every value finite and ≥ 0, or an error naming the first that is not (`must be ≥ 0, got …`).
    pub fn require_non_negative(&self, values: &[(&str, f64)]) -> Result<(), ConfigError> {
        match values.iter().find_map(|(key, v)| Some((key, super::checks::not_non_negative(*v)?))) {
            Some((key, why)) => Err(self.invalid(key, why)),
            None => Ok(()),
        }
    }

    /// The pipeline this stage belongs to.
    pub fn pipeline(&self) -> &PipelineInfo {
        &self.pipeline
    }

    /// The same config with one parameter replaced (ablations, CLI overrides).
    pub fn with_param(&self, key: &str, value: toml::Value) -> StageConfig {
        let mut c = self.clone();
        c.params = c.params.with_value(key, value);
        c
    }

    pub(crate) fn unknown_plugin(&self, known: Vec<String>) -> ConfigError {
        ConfigError::UnknownPlugin(Box::new(super::error::UnknownPlugin {
            location: self.params.location_of("plugin"),
            key: self.params.key_path("plugin"),
            stage: self.kind.table_name().to_owned(),
            name: self.plugin.clone(),
            known,
        }))
    }
}
