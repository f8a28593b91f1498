//! The experiment file: a base pipeline, variants and axes, a suite and seeds.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use socnav_core::config::Document;
use socnav_core::{PipelineConfig, StageConfig, StageKind};

use crate::eval::Suite;
use crate::RunError;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    experiment: Meta,
    #[serde(default)]
    variant: Vec<VariantEntry>,
    #[serde(default)]
    axis: Vec<Axis>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    name: String,
    base: String,
    suite: String,
    #[serde(default = "one")]
    seed: u64,
    #[serde(default)]
    episodes: Option<usize>,
}

fn one() -> u64 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VariantEntry {
    name: String,
    #[serde(default)]
    pipeline: Option<String>,
    #[serde(default)]
    set: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Axis {
    key: String,
    values: Vec<toml::Value>,
}

/// One pipeline of the matrix.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Its name in tables and charts.
    pub name: String,
    /// The effective configuration.
    pub config: PipelineConfig,
}

/// FNV-1a, 64 bit: a stable hash of text (config identity in manifests, not security).
pub fn fnv1a64(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

impl Variant {
    /// The effective configuration as text: plugin names and parameter tables of every stage.
    pub fn config_text(&self) -> String {
        let mut s = format!("rate_hz = {}\n", self.config.pipeline.rate_hz);
        for kind in StageKind::ALL {
            let st = self.config.stage(kind);
            let source = st.library().map_or_else(|| st.plugin().to_owned(), |p| p.display().to_string());
            s.push_str(&format!(
                "[{}]\nplugin = {source:?}\n{}",
                kind.table_name(),
                toml::to_string(st.params().table()).unwrap_or_default()
            ));
        }
        s
    }

    /// Hash of [`config_text`](Self::config_text).
    pub fn config_hash(&self) -> String {
        format!("{:016x}", fnv1a64(&self.config_text()))
    }
}

/// A loaded experiment.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Name.
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// Its text (hashed into the manifest).
    pub source: String,
    /// The suite.
    pub suite: Suite,
    /// Suite file path.
    pub suite_path: PathBuf,
    /// First seed.
    pub seed: u64,
    /// Episodes per scenario, if overridden.
    pub episodes: Option<usize>,
    /// The variants, in order.
    pub variants: Vec<Variant>,
}

fn apply(
    cfg: &mut PipelineConfig,
    key: &str,
    value: &toml::Value,
    err: impl Fn(String) -> RunError,
) -> Result<(), RunError> {
    let (stage, param) =
        key.split_once('.').ok_or_else(|| err(format!("override `{key}` must be `stage.key`")))?;
    let kind = StageKind::ALL.into_iter().find(|k| k.table_name() == stage).ok_or_else(|| {
        err(format!("override `{key}`: no stage `{stage}` (perception, forecaster, social, kinematic)"))
    })?;
    let info = cfg.info();
    if param == "plugin" {
        let name = value.as_str().ok_or_else(|| err(format!("override `{key}` needs a plugin name")))?;
        *cfg.stage_mut(kind) = StageConfig::from_toml_str(kind, &format!("plugin = {name:?}"), info)?;
    } else {
        let updated = cfg.stage(kind).with_param(param, value.clone());
        *cfg.stage_mut(kind) = updated;
    }
    Ok(())
}

impl Experiment {
    /// Reads an experiment file; paths in it are relative to it.
    pub fn load(path: &Path) -> Result<Self, RunError> {
        let doc = Document::load(path)?;
        let root = doc.root();
        let f: ExperimentFile = root.parse()?;
        let base_path = root.resolve_path(&f.experiment.base);
        let base = PipelineConfig::load(&base_path)?;
        let suite_path = root.resolve_path(&f.experiment.suite);
        let suite = Suite::load(&suite_path)?;
        let mut variants = Vec::new();
        for (i, v) in f.variant.iter().enumerate() {
            let mut cfg = match &v.pipeline {
                Some(p) => PipelineConfig::load(&root.resolve_path(p))?,
                None => base.clone(),
            };
            for (k, val) in &v.set {
                apply(&mut cfg, k, val, |m| root.error(&format!("variant.{i}.set"), m).into())?;
            }
            variants.push(Variant { name: v.name.clone(), config: cfg });
        }
        if !f.axis.is_empty() {
            let mut combos: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
            for a in &f.axis {
                combos = combos
                    .into_iter()
                    .flat_map(|c| {
                        a.values.iter().map(move |v| {
                            let mut c = c.clone();
                            c.push((a.key.clone(), v.clone()));
                            c
                        })
                    })
                    .collect();
            }
            for (ci, combo) in combos.into_iter().enumerate() {
                let mut cfg = base.clone();
                let mut name = Vec::new();
                for (k, v) in &combo {
                    apply(&mut cfg, k, v, |m| root.error(&format!("axis.{ci}"), m).into())?;
                    name.push(format!("{k}={}", v.to_string().trim_matches('"')));
                }
                variants.push(Variant { name: name.join(", "), config: cfg });
            }
        }
        if variants.is_empty() {
            variants.push(Variant { name: base.pipeline.name.clone(), config: base });
        }
        // Check every variant builds before running anything.
        let registry = crate::builtin_registry();
        for v in &variants {
            socnav_core::Executor::from_config(&v.config, &registry)?;
        }
        Ok(Self {
            name: f.experiment.name,
            path: path.to_owned(),
            source: doc.source().to_owned(),
            suite,
            suite_path,
            seed: f.experiment.seed,
            episodes: f.experiment.episodes,
            variants,
        })
    }
}
