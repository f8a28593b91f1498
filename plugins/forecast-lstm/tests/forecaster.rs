//! The `lstm` stage end to end: constant velocity until a track has 2.8 s of history, then the
//! model on the resampled history (identical to calling the model directly); and every
//! malformed-model case gives a clear error naming the file and the `model` key.

use std::path::{Path, PathBuf};

use socnav_core::config::PipelineInfo;
use socnav_core::{Forecast, Forecaster, RobotState, StageConfig, StageKind, TrackedAgent, Tracks, Vec2};
use socnav_forecast_lstm::{LstmForecaster, FORECAST_CONTRACT};
use socnav_onnx::OnnxModel;

fn here(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn build(model: &Path, extra: &str) -> Result<LstmForecaster, socnav_core::ConfigError> {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let body = format!("plugin = \"lstm\"\nmodel = \"{}\"\n{extra}", model.display());
    let cfg = StageConfig::from_toml_str(StageKind::Forecaster, &body, info)?;
    LstmForecaster::from_config(&cfg)
}

/// A walker on a gentle curve, position at time t.
fn walker(t: f64) -> Vec2 {
    Vec2::new(1.2 * t, 0.3 * (0.4 * t).sin())
}

fn tracks_at(t: f64) -> Tracks {
    let mut tracks = Tracks::EMPTY;
    tracks.time_s = t;
    let v = (walker(t + 1e-3) - walker(t - 1e-3)) * 500.0;
    tracks
        .push(TrackedAgent { id: 7, position: walker(t), velocity: v, radius_m: 0.3, ..Default::default() })
        .unwrap();
    tracks
}

#[test]
fn constant_velocity_first_then_the_model_on_resampled_history() {
    let model_path = here("../../models/lstm/zara1.onnx");
    let mut stage = build(&model_path, "horizon_s = 4.8\ndt_s = 0.4").unwrap();
    let mut out = Forecast::EMPTY;
    for tick in 0..=28 {
        let t = tick as f64 * 0.1;
        let tracks = tracks_at(t);
        stage.forecast(&RobotState::default(), &tracks, &mut out).unwrap();
        let a = &tracks.as_slice()[0];
        let f = &out.as_slice()[0];
        assert_eq!(f.count, 12);
        if tick < 28 {
            // Less than 7 × 0.4 s of history: constant velocity.
            let p = f.points()[11].position;
            assert!((p - (a.position + a.velocity * 4.8)).norm() < 1e-9, "tick {tick}: {p:?}");
        } else {
            // 2.8 s of history: the model on the positions at 0.0, 0.4, … 2.8 s.
            let obs: Vec<f32> =
                (0..8).map(|k| walker(0.4 * k as f64)).flat_map(|p| [p.x as f32, p.y as f32]).collect();
            let mut direct = OnnxModel::load(&model_path, FORECAST_CONTRACT).unwrap();
            let (mut pred, mut sigma) = (Vec::new(), Vec::new());
            direct.run(&[(&[1, 8, 2], &obs)], &mut [&mut pred, &mut sigma]).unwrap();
            for (k, point) in f.points().iter().enumerate() {
                let expected = Vec2::new(pred[2 * k] as f64, pred[2 * k + 1] as f64);
                assert!((point.position - expected).norm() < 1e-4, "point {k}: {point:?} vs {expected:?}");
                assert!((point.sigma_m - sigma[k] as f64).abs() < 1e-5);
            }
        }
    }
}

#[test]
fn interpolates_to_the_pipeline_dt_and_extends_past_the_model_horizon() {
    let mut stage = build(&here("../../models/lstm/zara1.onnx"), "horizon_s = 6.0\ndt_s = 0.2").unwrap();
    let mut out = Forecast::EMPTY;
    for tick in 0..=30 {
        stage.forecast(&RobotState::default(), &tracks_at(tick as f64 * 0.1), &mut out).unwrap();
    }
    let f = &out.as_slice()[0];
    assert_eq!(f.count, 30);
    let pts = f.points();
    // 0.2 s is halfway between now and the model's first point (0.4 s).
    let mid = (f.start + pts[1].position) * 0.5;
    assert!((pts[0].position - mid).norm() < 1e-6);
    // Past 4.8 s the last segment continues at its velocity.
    let v = pts[23].position - pts[21].position; // per 0.4 s
    assert!(((pts[29].position - pts[23].position) - v * 3.0).norm() < 1e-6);
    assert!(pts.iter().all(|p| p.sigma_m > 0.0 && p.position.x.is_finite()));
}

#[test]
fn tracks_that_vanish_are_forgotten_and_start_over() {
    let mut stage = build(&here("../../models/lstm/zara1.onnx"), "forget_after_s = 0.5").unwrap();
    let mut out = Forecast::EMPTY;
    for tick in 0..=30 {
        stage.forecast(&RobotState::default(), &tracks_at(tick as f64 * 0.1), &mut out).unwrap();
    }
    // Gone for 1 s, then back: constant velocity again (a new history).
    let tracks = tracks_at(4.1);
    stage.forecast(&RobotState::default(), &tracks, &mut out).unwrap();
    let a = &tracks.as_slice()[0];
    let p = out.as_slice()[0].points()[11].position;
    assert!((p - (a.position + a.velocity * 4.8)).norm() < 1e-9);
}

fn config_error(model: &Path) -> String {
    build(model, "")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_else(|| panic!("{} was accepted", model.display()))
}

#[test]
fn missing_model_file_is_a_clear_error() {
    let msg = config_error(Path::new("/no/such/model.onnx"));
    assert!(
        msg.contains("forecaster.model")
            && msg.contains("/no/such/model.onnx")
            && msg.contains("does not exist"),
        "{msg}"
    );
}

#[test]
fn wrong_input_name_is_a_clear_error() {
    let msg = config_error(&here("tests/data/wrong_input_name.onnx"));
    assert!(msg.contains("socnav-forecast/1") && msg.contains("unexpected input `positions`"), "{msg}");
}

#[test]
fn wrong_shape_is_a_clear_error() {
    let msg = config_error(&here("tests/data/wrong_shape.onnx"));
    assert!(msg.contains("input `obs_xy` has shape [?, 8, 3], expected [agents, obs_len, 2]"), "{msg}");
}

#[test]
fn a_file_that_is_not_a_model_is_a_clear_error() {
    let msg = config_error(&here("tests/data/garbage.onnx"));
    assert!(msg.contains("could not load model") && msg.contains("garbage.onnx"), "{msg}");
}

#[test]
fn missing_model_key_is_a_clear_error() {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let cfg = StageConfig::from_toml_str(StageKind::Forecaster, "plugin = \"lstm\"", info).unwrap();
    let msg = LstmForecaster::from_config(&cfg).unwrap_err().to_string();
    assert!(msg.contains("forecaster.model") && msg.contains("missing"), "{msg}");
}

#[test]
fn non_finite_model_output_is_a_stage_error() {
    let mut stage = build(&here("tests/data/non_finite.onnx"), "").unwrap();
    let mut out = Forecast::EMPTY;
    let mut last = Ok(());
    for tick in 0..=28 {
        last = stage.forecast(&RobotState::default(), &tracks_at(tick as f64 * 0.1), &mut out);
    }
    let msg = last.unwrap_err().to_string();
    assert!(msg.contains("non_finite.onnx returned"), "{msg}");
}
