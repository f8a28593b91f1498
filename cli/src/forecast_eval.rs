//! `socnav forecast-eval`: ADE/FDE of constant velocity and of an ONNX forecaster on ETH/UCY,
//! with the Social-GAN protocol (8 observed, 12 predicted frames, 0.4 s, leave-one-scene-out),
//! per scene and the five-scene mean.
//!
//! The model is either one `.onnx` file used for every scene, or a folder holding
//! `<scene>.onnx` per fold (the default `models/lstm`): each scene is then scored by the model
//! that never saw it. The model is run through the `socnav-forecast/1` contract, one window's
//! pedestrians per call (as the plugin calls it with one tick's tracks).

use std::path::{Path, PathBuf};

use serde::Serialize;
use socnav_datasets::{constant_velocity, DisplacementErrors, WindowSet, OBS_LEN, PRED_LEN, SCENES};
use socnav_forecast_lstm::FORECAST_CONTRACT;
use socnav_onnx::{OnnxError, OnnxModel};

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

/// ADE and FDE of one predictor on one scene, m.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Errors {
    /// Average displacement error, m.
    pub ade_m: f64,
    /// Final displacement error, m.
    pub fde_m: f64,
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
    /// The model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<Errors>,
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
        let mut cv = DisplacementErrors::default();
        for w in &windows.tracks {
            cv.add(&constant_velocity(w), &w[OBS_LEN..]);
        }
        let file = model.for_scene(scene);
        let learned = match &file {
            Some(path) => Some(score_model(path, &windows)?),
            None => None,
        };
        rows.push(SceneRow {
            scene: scene.clone(),
            windows: windows.len(),
            constant_velocity: Errors { ade_m: cv.ade_m(), fde_m: cv.fde_m() },
            model: learned,
            model_file: file.map(|p| p.display().to_string()),
        });
    }
    let n = rows.len() as f64;
    let mean_of = |f: &dyn Fn(&SceneRow) -> Option<Errors>| -> Option<Errors> {
        let all: Option<Vec<Errors>> = rows.iter().map(f).collect();
        all.map(|v| Errors {
            ade_m: v.iter().map(|e| e.ade_m).sum::<f64>() / n,
            fde_m: v.iter().map(|e| e.fde_m).sum::<f64>() / n,
        })
    };
    let mean = SceneMean {
        scenes: rows.len(),
        constant_velocity: mean_of(&|r| Some(r.constant_velocity)).expect("every row has constant velocity"),
        model: mean_of(&|r| r.model),
    };
    Ok(ForecastReport { scenes: rows, mean })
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
            errors.add(&predicted, &w[OBS_LEN..]);
        }
    }
    Ok(Errors { ade_m: errors.ade_m(), fde_m: errors.fde_m() })
}

/// The report as an aligned table.
pub fn to_text(report: &ForecastReport) -> String {
    let has_model = report.mean.model.is_some();
    let mut s =
        String::from("ETH/UCY, Social-GAN protocol (8 observed → 12 predicted, 0.4 s), ADE / FDE in m\n");
    s.push_str(&format!("{:<8} {:>8}  {:>17}", "scene", "windows", "constant velocity"));
    if has_model {
        s.push_str(&format!("  {:>17}", "model"));
    }
    s.push('\n');
    let cell = |e: &Errors| format!("{:.3} / {:.3}", e.ade_m, e.fde_m);
    for r in &report.scenes {
        s.push_str(&format!("{:<8} {:>8}  {:>17}", r.scene, r.windows, cell(&r.constant_velocity)));
        if let Some(m) = &r.model {
            s.push_str(&format!("  {:>17}", cell(m)));
        }
        s.push('\n');
    }
    s.push_str(&format!("{:<8} {:>8}  {:>17}", "mean", "", cell(&report.mean.constant_velocity)));
    if let Some(m) = &report.mean.model {
        s.push_str(&format!("  {:>17}", cell(m)));
    }
    s.push('\n');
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
