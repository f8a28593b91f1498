//! The TOML that `socnav demos SPEC --out DIR` reads: which demonstrations, how many, seed.
//!
//! ```toml
//! [demos]
//! kind = "synthetic-bars"      # or "eth-ucy"
//! seed = 1
//! train = 9000
//! validation = 1000
//! points = 200
//! ```
//! Errors name the file, line and key (`deny_unknown_fields`).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use socnav_core::config::Document;
use socnav_core::ConfigError;

/// A demonstration spec.
#[derive(Clone, Debug)]
pub enum DemoSpec {
    /// The paper's synthetic bars task.
    SyntheticBars(BarsSpec),
    /// ETH/UCY walkers as robots.
    EthUcy(EthUcySpec),
}

/// `kind = "synthetic-bars"`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarsSpec {
    /// Always `synthetic-bars`.
    pub kind: String,
    /// Seed of the sampler.
    #[serde(default = "one")]
    pub seed: u64,
    /// Training demonstrations.
    #[serde(default = "bars_train")]
    pub train: usize,
    /// Validation demonstrations.
    #[serde(default = "bars_validation")]
    pub validation: usize,
    /// Samples along each path.
    #[serde(default = "bars_points")]
    pub points: usize,
}

/// `kind = "eth-ucy"`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EthUcySpec {
    /// Always `eth-ucy`.
    pub kind: String,
    /// ETH/UCY root (`<scene>/{train,val,test}/*.txt`), relative to the spec file.
    pub data: String,
    /// Leave-one-out fold: train/val are the other scenes, test is this one.
    #[serde(default = "zara1")]
    pub fold: String,
    /// Keep every `stride`-th walker-instant (1 keeps all).
    #[serde(default = "one_usize")]
    pub stride: usize,
    /// Skip instants closer than this to where the walker's track ends, m.
    #[serde(default = "min_goal")]
    pub min_goal_m: f64,
    /// Draw the people's constant-velocity forecasts into the image (channel 2).
    #[serde(default = "yes")]
    pub forecasts: bool,
    /// Resolved `data` (not a TOML key).
    #[serde(skip)]
    pub data_dir: PathBuf,
}

fn one() -> u64 {
    1
}
fn one_usize() -> usize {
    1
}
fn min_goal() -> f64 {
    2.0
}
fn yes() -> bool {
    true
}
fn zara1() -> String {
    "zara1".into()
}
fn bars_train() -> usize {
    9000
}
fn bars_validation() -> usize {
    1000
}
fn bars_points() -> usize {
    200
}

impl DemoSpec {
    /// Reads a spec file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_document(&Document::load(path)?)
    }

    /// Parses spec text; `path` names it in errors and anchors relative paths.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::from_document(&Document::parse(path, text.to_owned())?)
    }

    fn from_document(doc: &std::sync::Arc<Document>) -> Result<Self, ConfigError> {
        let root = doc.root();
        let Some(section) = root.subsection("demos") else {
            return Err(root.error("demos", "missing the [demos] table"));
        };
        let kind = section.table().get("kind").and_then(|v| v.as_str()).unwrap_or_default().to_owned();
        match kind.as_str() {
            "synthetic-bars" => {
                let spec: BarsSpec = section.parse()?;
                if spec.points < 2 || spec.train == 0 {
                    return Err(section.error("points", "need points ≥ 2 and train ≥ 1"));
                }
                Ok(Self::SyntheticBars(spec))
            }
            "eth-ucy" => {
                let mut spec: EthUcySpec = section.parse()?;
                if !socnav_datasets::SCENES.contains(&spec.fold.as_str()) {
                    return Err(section.error(
                        "fold",
                        format!("unknown scene `{}`; expected eth, hotel, univ, zara1 or zara2", spec.fold),
                    ));
                }
                if spec.stride == 0 {
                    return Err(section.error("stride", "must be ≥ 1"));
                }
                spec.data_dir = section.resolve_path(&spec.data);
                if !spec.data_dir.is_dir() {
                    return Err(
                        section.file_error("data", format!("{} is not a folder", spec.data_dir.display()))
                    );
                }
                Ok(Self::EthUcy(spec))
            }
            other => {
                Err(section
                    .error("kind", format!("unknown kind `{other}`; expected synthetic-bars or eth-ucy")))
            }
        }
    }
}
