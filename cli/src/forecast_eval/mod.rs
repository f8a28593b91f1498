//! `socnav forecast-eval`: ADE/FDE and 1σ/2σ coverage of an ONNX forecaster on ETH/UCY beside
//! the two baselines it must beat, constant velocity and damped constant velocity, with the
//! Social-GAN protocol (8 observed, 12 predicted frames, 0.4 s, leave-one-scene-out), per scene
//! and the five-scene mean.
//!
//! The baselines are fitted on each fold's validation split, never on its test scene: the
//! damping factor that gives the least ADE there, and for either a σ growing linearly with the
//! horizon (maximum likelihood there), so that a model's coverage has something to stand beside
//! (calibrated: 39.3 % within 1σ and 86.5 % within 2σ of an isotropic 2-D Gaussian).
//!
//! The model is either one `.onnx` file used for every scene, or a folder holding
//! `<scene>.onnx` per fold (the default `models/lstm`): each scene is then scored by the model
//! that never saw it. The model is run through the `socnav-forecast/1` contract, one window's
//! pedestrians per call (as the plugin calls it with one tick's tracks).
//!
//! Or the model is a forecaster stage — any plugin, a third party's library included — built
//! through the registry from a pipeline's `[forecaster]` table (`--pipeline FILE`,
//! [`ModelChoice::Stage`]): each group of windows that share their frames is fed to it as the
//! 8 observed ticks of tracks (positions, velocities by finite differences, 0.4 s apart), and
//! its forecast at the last one is read 0.4 … 4.8 s ahead (`Forecast::at_time`).

use std::path::{Path, PathBuf};

use serde::Serialize;
use socnav_core::{ConfigError, StageConfig};
use socnav_datasets::{
    damped_constant_velocity, fit_damping, DisplacementErrors, LinearSigma, Window, WindowSet, OBS_LEN,
    PRED_LEN, SCENES,
};
use socnav_forecast_lstm::FORECAST_CONTRACT;
use socnav_onnx::{OnnxError, OnnxModel};

mod stage;
pub use stage::score_stage;
use stage::stage_name;

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ForecastEvalError {
    /// The dataset could not be read.
    #[error(transparent)]
    Data(#[from] socnav_datasets::EthUcyError),
    /// The model could not be loaded or run.
    #[error(transparent)]
    Model(#[from] OnnxError),
    /// The forecaster stage could not be built.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The forecaster stage failed on a window.
    #[error("the forecaster stage failed on {scene}: {message}")]
    Stage {
        /// The scene.
        scene: String,
        /// Its error.
        message: String,
    },
    /// The model does not predict the protocol's horizon.
    #[error("{path}: the protocol needs {OBS_LEN} observed and {PRED_LEN} predicted steps; the model has {obs} and {pred}")]
    Horizon {
        /// The model.
        path: PathBuf,
        /// Its observed steps.
        obs: i64,
        /// Its predicted steps.
        pred: i64,
    },
    /// A scene's test split has no window of the protocol's length to score.
    #[error("{scene}: no track in {data} is long enough for one {OBS_LEN} + {PRED_LEN}-step window (an empty or truncated file?); nothing to score")]
    NoWindows {
        /// The scene.
        scene: String,
        /// The dataset root.
        data: String,
    },
}

/// ADE and FDE of one predictor on one scene, m, and how often the truth fell within its σ.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Errors {
    /// Average displacement error, m.
    pub ade_m: f64,
    /// Final displacement error, m.
    pub fde_m: f64,
    /// Share of predicted points whose truth is within 1σ (calibrated: 0.393).
    pub coverage_1sigma: f64,
    /// Share within 2σ (calibrated: 0.865).
    pub coverage_2sigma: f64,
}

impl Errors {
    fn of(e: &DisplacementErrors) -> Self {
        Errors {
            ade_m: e.ade_m(),
            fde_m: e.fde_m(),
            coverage_1sigma: e.coverage_1sigma().unwrap_or(f64::NAN),
            coverage_2sigma: e.coverage_2sigma().unwrap_or(f64::NAN),
        }
    }
}

/// One scene's row.
#[derive(Clone, Debug, Serialize)]
pub struct SceneRow {
    /// The held-out scene.
    pub scene: String,
    /// Pedestrian-windows scored.
    pub windows: usize,
    /// Constant velocity.
    pub constant_velocity: Errors,
    /// Damped constant velocity.
    pub damped_constant_velocity: Errors,
    /// Its factor, fitted on the fold's validation split.
    pub damping_factor: f64,
    /// The model (absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<Errors>,
    /// The model file used for this scene.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_file: Option<String>,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct ForecastReport {
    /// Per scene.
    pub scenes: Vec<SceneRow>,
    /// Unweighted mean over the scenes (the literature's "AVG").
    pub mean: SceneMean,
}

/// Mean over scenes.
#[derive(Clone, Debug, Serialize)]
pub struct SceneMean {
    /// Scenes averaged.
    pub scenes: usize,
    /// Constant velocity.
    pub constant_velocity: Errors,
    /// Damped constant velocity.
    pub damped_constant_velocity: Errors,
    /// The model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<Errors>,
    /// Scenes where the model's ADE is below damped constant velocity's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_beats_damped_scenes: Option<usize>,
}

/// Which model scores which scene.
#[derive(Clone, Debug)]
pub enum ModelChoice {
    /// Constant velocity only.
    None,
    /// This file for every scene.
    File(PathBuf),
    /// `<dir>/<scene>.onnx` for each scene.
    PerScene(PathBuf),
    /// A forecaster stage (a pipeline's `[forecaster]` table), the same for every scene.
    Stage(StageConfig),
}

impl ModelChoice {
    /// A file is used as is; a folder holds one model per scene.
    pub fn from_path(path: &Path) -> Self {
        if path.is_dir() {
            Self::PerScene(path.to_owned())
        } else {
            Self::File(path.to_owned())
        }
    }

    fn for_scene(&self, scene: &str) -> Option<PathBuf> {
        match self {
            Self::None => None,
            Self::File(p) => Some(p.clone()),
            Self::PerScene(dir) => Some(dir.join(format!("{scene}.onnx"))),
            Self::Stage(_) => None,
        }
    }
}

/// Scores `scenes` (all five when empty) of the ETH/UCY root `data`.
pub fn evaluate(
    data: &Path,
    scenes: &[String],
    model: &ModelChoice,
) -> Result<ForecastReport, ForecastEvalError> {
    let chosen: Vec<String> =
        if scenes.is_empty() { SCENES.iter().map(|s| (*s).to_owned()).collect() } else { scenes.to_vec() };
    let mut rows = Vec::new();
    for scene in &chosen {
        let windows = WindowSet::read_split(data, scene, "test")?;
        if windows.is_empty() {
            return Err(ForecastEvalError::NoWindows {
                scene: scene.clone(),
                data: data.display().to_string(),
            });
        }
        let val = WindowSet::read_split(data, scene, "val")?;
        let (constant_velocity, damped_constant_velocity, damping_factor) =
            baselines(&val.tracks, &windows.tracks);
        let file = model.for_scene(scene);
        let learned = match (&file, model) {
            (Some(path), _) => Some(score_model(path, &windows)?),
            (None, ModelChoice::Stage(cfg)) => Some(score_stage(cfg, scene, &windows)?),
            (None, _) => None,
        };
        let file = match model {
            ModelChoice::Stage(cfg) => Some(stage_name(cfg)),
            _ => file.map(|p| p.display().to_string()),
        };
        rows.push(SceneRow {
            scene: scene.clone(),
            windows: windows.len(),
            constant_velocity,
            damped_constant_velocity,
            damping_factor,
            model: learned,
            model_file: file,
        });
    }
    let n = rows.len() as f64;
    let mean_of = |f: &dyn Fn(&SceneRow) -> Option<Errors>| -> Option<Errors> {
        let all: Option<Vec<Errors>> = rows.iter().map(f).collect();
        all.map(|v| {
            let mean = |f: fn(&Errors) -> f64| v.iter().map(f).sum::<f64>() / n;
            Errors {
                ade_m: mean(|e| e.ade_m),
                fde_m: mean(|e| e.fde_m),
                coverage_1sigma: mean(|e| e.coverage_1sigma),
                coverage_2sigma: mean(|e| e.coverage_2sigma),
            }
        })
    };
    let mean = SceneMean {
        scenes: rows.len(),
        constant_velocity: mean_of(&|r| Some(r.constant_velocity)).expect("every row has constant velocity"),
        damped_constant_velocity: mean_of(&|r| Some(r.damped_constant_velocity)).expect("every row has it"),
        model: mean_of(&|r| r.model),
        model_beats_damped_scenes: rows
            .iter()
            .map(|r| r.model.map(|m| usize::from(m.ade_m < r.damped_constant_velocity.ade_m)))
            .sum(),
    };
    Ok(ForecastReport { scenes: rows, mean })
}

/// Constant velocity and damped constant velocity on `test`, each with its linear σ, both
/// fitted on `val`; and the damping factor.
fn baselines(val: &[Window], test: &[Window]) -> (Errors, Errors, f64) {
    let factor = fit_damping(val);
    let score = |f: f64| {
        let sigma = LinearSigma::fit(val, |w| damped_constant_velocity(w, f)).sigmas_m();
        let mut e = DisplacementErrors::default();
        for w in test {
            e.add_with_sigma(&damped_constant_velocity(w, f), &sigma, &w[OBS_LEN..]);
        }
        Errors::of(&e)
    };
    (score(1.0), score(factor), factor)
}

/// ADE/FDE of the model at `path` on `windows`, one call per window: the contract's rows are
/// the agents of one scene, which a social model lets interact.
pub fn score_model(path: &Path, windows: &WindowSet) -> Result<Errors, ForecastEvalError> {
    let mut model = OnnxModel::load(path, FORECAST_CONTRACT)?;
    let (obs, pred) = (model.input_shape(0)[1], model.output_shape(0)[1]);
    if obs != OBS_LEN as i64 || pred != PRED_LEN as i64 {
        return Err(ForecastEvalError::Horizon { path: path.to_owned(), obs, pred });
    }
    let mut errors = DisplacementErrors::default();
    let (mut input, mut pred_xy, mut pred_sigma) = (Vec::new(), Vec::new(), Vec::new());
    for chunk in windows.scenes() {
        input.clear();
        input.extend(chunk.iter().flat_map(|w| w[..OBS_LEN].iter().flat_map(|p| [p[0] as f32, p[1] as f32])));
        model.run(&[(&[chunk.len(), OBS_LEN, 2], &input)], &mut [&mut pred_xy, &mut pred_sigma])?;
        for (i, w) in chunk.iter().enumerate() {
            let predicted: [[f64; 2]; PRED_LEN] = std::array::from_fn(|k| {
                let j = (i * PRED_LEN + k) * 2;
                [pred_xy[j] as f64, pred_xy[j + 1] as f64]
            });
            let sigmas: [f64; PRED_LEN] = std::array::from_fn(|k| pred_sigma[i * PRED_LEN + k] as f64);
            errors.add_with_sigma(&predicted, &sigmas, &w[OBS_LEN..]);
        }
    }
    Ok(Errors::of(&errors))
}

/// The report as two aligned tables: ADE / FDE, then 1σ / 2σ coverage.
pub fn to_text(report: &ForecastReport) -> String {
    let has_model = report.mean.model.is_some();
    let mut s =
        String::from("ETH/UCY, Social-GAN protocol (8 observed → 12 predicted, 0.4 s), ADE / FDE in m\n");
    let header = |s: &mut String, what: &str| {
        s.push_str(&format!(
            "{:<8} {:>8}  {:>17}  {:>24}",
            what, "windows", "constant velocity", "damped cv (factor)"
        ));
        if has_model {
            s.push_str(&format!("  {:>17}", "model"));
        }
        s.push('\n');
    };
    let rows = |s: &mut String, cell: &dyn Fn(&Errors) -> String| {
        for r in &report.scenes {
            let damped = format!("{} ({:.3})", cell(&r.damped_constant_velocity), r.damping_factor);
            s.push_str(&format!(
                "{:<8} {:>8}  {:>17}  {:>24}",
                r.scene,
                r.windows,
                cell(&r.constant_velocity),
                damped
            ));
            if let Some(m) = &r.model {
                s.push_str(&format!("  {:>17}", cell(m)));
            }
            s.push('\n');
        }
        let m = &report.mean;
        s.push_str(&format!(
            "{:<8} {:>8}  {:>17}  {:>24}",
            "mean",
            "",
            cell(&m.constant_velocity),
            cell(&m.damped_constant_velocity)
        ));
        if let Some(model) = &m.model {
            s.push_str(&format!("  {:>17}", cell(model)));
        }
        s.push('\n');
    };
    header(&mut s, "scene");
    rows(&mut s, &|e| format!("{:.3} / {:.3}", e.ade_m, e.fde_m));
    s.push_str("\nshare of points within 1σ / 2σ (calibrated 0.393 / 0.865; the baselines' σ grows linearly, fitted on validation)\n");
    header(&mut s, "scene");
    rows(&mut s, &|e| format!("{:.3} / {:.3}", e.coverage_1sigma, e.coverage_2sigma));
    if let Some(k) = report.mean.model_beats_damped_scenes {
        s.push_str(&format!(
            "\nthe model's ADE is below damped constant velocity's on {k} of {} scenes\n",
            report.mean.scenes
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_test_file_is_an_error_not_nan() {
        let root = std::env::temp_dir().join(format!("socnav-forecast-eval-empty-{}", std::process::id()));
        let split = root.join("zara1").join("test");
        std::fs::create_dir_all(&split).unwrap();
        std::fs::write(split.join("crowds_zara01.txt"), "").unwrap();
        let err = evaluate(&root, &["zara1".to_owned()], &ModelChoice::None).unwrap_err().to_string();
        std::fs::remove_dir_all(&root).ok();
        assert!(err.contains("zara1: no track") && err.contains("nothing to score"), "{err}");
    }
}
