//! The learned forecaster as a user meets it: `socnav forecast-eval` on ETH/UCY (from
//! `../shared/data/eth_ucy`, beside the checkout), `configs/pipelines/lstm_dwa.toml`, and the
//! errors when ONNX Runtime or the model is missing.

mod common;

use std::path::PathBuf;

use common::{repo, run_seed_one, socnav};

fn eth_ucy() -> PathBuf {
    let dir = repo().join("../shared/data/eth_ucy");
    assert!(dir.is_dir(), "ETH/UCY expected at {} (see models/lstm/README.md)", dir.display());
    dir
}

#[test]
fn forecast_eval_scores_the_lstm_below_constant_velocity() {
    let out = socnav().args(["forecast-eval", "--json", "--data"]).arg(eth_ucy()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let scenes: Vec<&str> =
        v["scenes"].as_array().unwrap().iter().map(|s| s["scene"].as_str().unwrap()).collect();
    assert_eq!(scenes, ["eth", "hotel", "univ", "zara1", "zara2"]);
    let mean = &v["mean"];
    let cv = (
        mean["constant_velocity"]["ade_m"].as_f64().unwrap(),
        mean["constant_velocity"]["fde_m"].as_f64().unwrap(),
    );
    let lstm = (mean["model"]["ade_m"].as_f64().unwrap(), mean["model"]["fde_m"].as_f64().unwrap());
    // Constant velocity under the Social-GAN protocol: 0.52 / 1.14 m (the protocol check).
    assert!((cv.0 - 0.520).abs() < 0.005 && (cv.1 - 1.141).abs() < 0.005, "constant velocity {cv:?}");
    assert!(lstm.0 < cv.0 && lstm.1 < cv.1, "LSTM {lstm:?} is not below constant velocity {cv:?}");
    // Damped constant velocity, its factor fitted on each fold's validation split: people slow
    // down, so it is below one and the baseline below plain constant velocity.
    let damped = mean["damped_constant_velocity"]["ade_m"].as_f64().unwrap();
    assert!(damped < cv.0, "damped {damped} vs constant velocity {cv:?}");
    for row in v["scenes"].as_array().unwrap() {
        let f = row["damping_factor"].as_f64().unwrap();
        assert!((0.5..1.0).contains(&f), "{}: damping factor {f}", row["scene"]);
    }
    // Every predictor reports its coverage; the baselines' σ, fitted on validation, lands near
    // a calibrated Gaussian's 39 % within 1σ on the test scenes' mean.
    for who in ["constant_velocity", "damped_constant_velocity", "model"] {
        for key in ["coverage_1sigma", "coverage_2sigma"] {
            let c = mean[who][key].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&c), "{who}.{key} = {c}");
        }
    }
    let cv_coverage = mean["constant_velocity"]["coverage_1sigma"].as_f64().unwrap();
    assert!((0.25..0.6).contains(&cv_coverage), "constant velocity's 1σ coverage {cv_coverage}");
    assert!(mean["model_beats_damped_scenes"].as_u64().unwrap() <= 5);
}

#[test]
fn forecast_eval_prints_a_table_for_one_scene() {
    let out = socnav().args(["forecast-eval", "--scene", "hotel", "--data"]).arg(eth_ucy()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("hotel") && text.contains("1053") && text.contains("constant velocity"), "{text}");
}

#[test]
fn forecast_eval_scores_any_forecaster_stage_through_the_registry() {
    // The default pipeline's constant-velocity plugin, fed the windows tick by tick, must score
    // exactly what the constant-velocity baseline scores on the same windows.
    let out = socnav()
        .args([
            "forecast-eval",
            "--json",
            "--scene",
            "hotel",
            "--pipeline",
            "configs/pipelines/default.toml",
            "--data",
        ])
        .arg(eth_ucy())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &v["scenes"][0];
    assert_eq!(row["model_file"], "forecaster plugin \"constant-velocity\"");
    for key in ["ade_m", "fde_m"] {
        let (stage, baseline) =
            (row["model"][key].as_f64().unwrap(), row["constant_velocity"][key].as_f64().unwrap());
        assert!((stage - baseline).abs() < 1e-9, "{key}: stage {stage} vs baseline {baseline}");
    }
}

#[test]
fn lstm_dwa_pipeline_runs_an_episode() {
    let v = run_seed_one("configs/pipelines/lstm_dwa.toml", "configs/scenarios/crossing.toml");
    assert_eq!(v["success"], true, "{v}");
    assert_eq!(v["collisions"], 0, "{v}");
}

#[test]
fn missing_onnx_runtime_is_a_clear_error_not_a_panic() {
    let out = socnav()
        .env("ORT_DYLIB_PATH", "/nonexistent/libonnxruntime.so")
        .args(["run", "configs/pipelines/lstm_dwa.toml", "--scenario", "configs/scenarios/crossing.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("lstm_dwa.toml") && err.contains("forecaster.model"), "{err}");
    assert!(err.contains("ORT_DYLIB_PATH=/nonexistent/libonnxruntime.so does not exist"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_onnx_runtime_path_that_is_not_the_library_is_a_clear_error() {
    let not_a_library = repo().join("Cargo.toml");
    let out = socnav()
        .env("ORT_DYLIB_PATH", &not_a_library)
        .args(["forecast-eval", "--scene", "eth", "--data"])
        .arg(eth_ucy())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("could not load ONNX Runtime from") && err.contains("Cargo.toml"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_missing_model_is_a_clear_error() {
    let out = socnav()
        .args(["forecast-eval", "--scene", "eth", "--model", "models/lstm/nope.onnx", "--data"])
        .arg(eth_ucy())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("model file models/lstm/nope.onnx does not exist"), "{err}");
}

#[test]
fn bench_times_constant_velocity_against_the_lstm() {
    let out = socnav()
        .args(["bench", "--forecaster-model", "models/lstm/zara1.onnx", "--ticks", "20", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tracks: Vec<u64> = rows.as_array().unwrap().iter().map(|r| r["tracks"].as_u64().unwrap()).collect();
    assert_eq!(tracks, [5, 20, 50]);
    assert!(rows.as_array().unwrap().iter().all(|r| r["lstm_p50_us"].as_f64().unwrap() > 0.0));
}
