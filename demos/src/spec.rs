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
    /// The privileged expert driving the robot in the simulator.
    Expert(Box<ExpertSpec>),
}

/// `kind = "expert"`: the expert pipeline run over a suite's scenario families.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExpertSpec {
    /// Always `expert`.
    pub kind: String,
    /// The expert's pipeline (its social stage is the expert), relative to the spec file.
    pub pipeline: String,
    /// DAgger: a learner's pipeline that drives instead, the expert labelling the states it
    /// visits with its own plan (relative to the spec file). Without it the expert drives and
    /// its executed path is the label.
    #[serde(default)]
    pub learner: Option<String>,
    /// The learner's model, replacing its pipeline's `social.model` (relative to the spec
    /// file): one learner pipeline serves every DAgger round.
    #[serde(default)]
    pub learner_model: Option<String>,
    /// The suite whose scenarios are the families, relative to the spec file.
    pub suite: String,
    /// The family (scenario name) kept out of training and validation: then the test split
    /// is that family alone. Without it every family is trained on, and the test split is
    /// every family on `test_seeds` (never used for training or model selection either).
    #[serde(default)]
    pub held_out: Option<String>,
    /// `[first, count]`: training seeds per family.
    pub train_seeds: [u64; 2],
    /// `[first, count]`: validation seeds per family (model selection).
    pub validation_seeds: [u64; 2],
    /// `[first, count]`: test seeds of the held-out family, or of every family without one.
    pub test_seeds: [u64; 2],
    /// Keep every `stride`-th tick of an episode.
    #[serde(default = "one_usize")]
    pub stride: usize,
    /// Skip ticks closer than this to the goal (the planner follows the route there), m.
    #[serde(default = "min_goal")]
    pub min_goal_m: f64,
    /// Draw the people's forecasts into the image (channel 2).
    #[serde(default = "yes")]
    pub forecasts: bool,
    /// The local goal's distance along the route, m (the `cnn-cnp` planner's `lookahead_m`).
    #[serde(default = "lookahead")]
    pub lookahead_m: f64,
    /// Clearance from walls when routing to the local goal (the planner's `obstacle_margin_m`), m.
    #[serde(default = "route_margin")]
    pub obstacle_margin_m: f64,
    /// `[demos.randomise]`: per-episode randomisation of the training and validation
    /// episodes (none by default).
    #[serde(default)]
    pub randomise: crate::randomise::RandomiseSpec,
    /// Resolved `pipeline` (not a TOML key).
    #[serde(skip)]
    pub pipeline_file: PathBuf,
    /// Resolved `suite` (not a TOML key).
    #[serde(skip)]
    pub suite_file: PathBuf,
    /// Resolved `learner` (not a TOML key).
    #[serde(skip)]
    pub learner_file: Option<PathBuf>,
    /// Resolved `learner_model` (not a TOML key).
    #[serde(skip)]
    pub learner_model_file: Option<PathBuf>,
}

fn lookahead() -> f64 {
    4.8
}
fn route_margin() -> f64 {
    0.2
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
            "expert" => {
                let mut spec: ExpertSpec = section.parse()?;
                if spec.stride == 0 {
                    return Err(section.error("stride", "must be ≥ 1"));
                }
                if let Some((key, message)) = spec.randomise.first_invalid() {
                    return Err(section.error(key, message));
                }
                for (key, [first, count]) in [
                    ("train_seeds", spec.train_seeds),
                    ("validation_seeds", spec.validation_seeds),
                    ("test_seeds", spec.test_seeds),
                ] {
                    if count == 0 || count > 100_000 || first.checked_add(count).is_none() {
                        return Err(section.error(key, "needs [first, count] with 1 ≤ count ≤ 100000"));
                    }
                }
                let ranges = [spec.train_seeds, spec.validation_seeds, spec.test_seeds];
                for (i, a) in ranges.iter().enumerate() {
                    for b in &ranges[i + 1..] {
                        if a[0] < b[0] + b[1] && b[0] < a[0] + a[1] {
                            return Err(section.error(
                                "validation_seeds",
                                "the train, validation and test seed ranges must not overlap",
                            ));
                        }
                    }
                }
                for (key, v) in [
                    ("min_goal_m", spec.min_goal_m),
                    ("lookahead_m", spec.lookahead_m),
                    ("obstacle_margin_m", spec.obstacle_margin_m),
                ] {
                    if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                        return Err(section.error(key, format!("must be in 0..=100, got {v}")));
                    }
                }
                spec.pipeline_file = section.resolve_path(&spec.pipeline);
                spec.suite_file = section.resolve_path(&spec.suite);
                spec.learner_file = spec.learner.as_deref().map(|l| section.resolve_path(l));
                spec.learner_model_file = spec.learner_model.as_deref().map(|l| section.resolve_path(l));
                if spec.learner_model.is_some() && spec.learner.is_none() {
                    return Err(section
                        .error("learner_model", "needs `learner`, the pipeline it replaces the model of"));
                }
                let files = [
                    ("pipeline", Some(&spec.pipeline_file)),
                    ("suite", Some(&spec.suite_file)),
                    ("learner", spec.learner_file.as_ref()),
                    ("learner_model", spec.learner_model_file.as_ref()),
                ];
                for (key, file) in files {
                    if let Some(file) = file.filter(|f| !f.is_file()) {
                        return Err(section.file_error(key, format!("{} does not exist", file.display())));
                    }
                }
                Ok(Self::Expert(Box::new(spec)))
            }
            other => Err(section.error(
                "kind",
                format!("unknown kind `{other}`; expected synthetic-bars, eth-ucy or expert"),
            )),
        }
    }
}
