//! TOML configuration whose every error names the file, the line and the key.
//!
//! - [`Document`] / [`Section`]: a parsed TOML file and a table inside it; typed parsing with
//!   `serde` (use `#[serde(deny_unknown_fields)]`) reports the failing key's line.
//! - [`PipelineConfig`] / [`StageConfig`]: the pipeline file — a `[pipeline]` table (name,
//!   rate_hz) and one table per stage with `plugin = "name"` plus that plugin's parameters.

pub mod checks;
mod document;
mod error;
mod pipeline;
mod stage_config;

pub use document::{Document, Section};
pub use error::{show_value, ConfigError, Location, UnknownPlugin};
pub use pipeline::{
    PipelineConfig, PipelineSection, RestartPolicy, TransportMode, TransportSection, MAX_NAMESPACE_LEN,
    MAX_PIPELINE_NAME_LEN,
};
pub use stage_config::{PipelineInfo, StageConfig};
