//! The `lstm` stage allocates nothing in a tick once warmed up: its model runs on tensors bound
//! once per batch size (`OnnxModel::bind`), where the `ort` crate's own `Session::run` of the
//! same batch allocates its tensor handle and output map each call (as socnav's plain
//! `OnnxModel::run`, which adds nothing to it) — and nothing in the histories, resampling,
//! batching or the forecast.

use std::path::{Path, PathBuf};

use socnav_alloc_count::counted;
use socnav_core::config::PipelineInfo;
use socnav_core::{Forecast, Forecaster, RobotState, StageConfig, StageKind, TrackedAgent, Tracks, Vec2};
use socnav_forecast_lstm::{LstmForecaster, FORECAST_CONTRACT};
use socnav_onnx::OnnxModel;

#[global_allocator]
static GLOBAL: socnav_alloc_count::Counting = socnav_alloc_count::Counting;

fn model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/lstm/zara1.onnx")
}

/// 20 walkers on parallel lines, at time `t`.
fn crowd(t: f64) -> Tracks {
    let mut tracks = Tracks::EMPTY;
    tracks.time_s = t;
    for id in 0..20 {
        let velocity = Vec2::new(1.0 + 0.02 * id as f64, 0.1);
        let position = Vec2::new(0.0, id as f64) + velocity * t;
        tracks.push(TrackedAgent { id, position, velocity, radius_m: 0.3, ..Default::default() }).unwrap();
    }
    tracks
}

#[test]
fn a_tick_allocates_nothing_where_the_plain_model_run_would() {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let body = format!("plugin = \"lstm\"\nmodel = \"{}\"\n", model().display());
    let cfg = StageConfig::from_toml_str(StageKind::Forecaster, &body, info).unwrap();
    let mut stage = LstmForecaster::from_config(&cfg).unwrap();
    let mut out = Forecast::EMPTY;
    let robot = RobotState::default();
    // 4 s of history: every track is on the model from 2.8 s.
    for tick in 0..40 {
        stage.forecast(&robot, &crowd(tick as f64 * 0.1), &mut out).unwrap();
    }
    let mut per_tick = Vec::new();
    for tick in 40..60 {
        let tracks = crowd(tick as f64 * 0.1);
        let (r, n) = counted(|| stage.forecast(&robot, &tracks, &mut out));
        r.unwrap();
        per_tick.push(n);
    }
    // The same batch through socnav's wrapper, and through ort's session with nothing around it.
    let mut wrapped = OnnxModel::load(&model(), FORECAST_CONTRACT).unwrap();
    let input = vec![0.5f32; 20 * 8 * 2];
    let (mut pred, mut sigma) = (Vec::new(), Vec::new());
    wrapped.run(&[(&[20, 8, 2], &input)], &mut [&mut pred, &mut sigma]).unwrap();
    let ((), wrapper) =
        counted(|| wrapped.run(&[(&[20, 8, 2], &input)], &mut [&mut pred, &mut sigma]).unwrap());
    let mut session = ort::session::Session::builder(socnav_onnx::runtime().unwrap())
        .unwrap()
        .commit_from_file(model())
        .unwrap();
    let bare = |session: &mut ort::session::Session| {
        let tensor = ort::value::TensorRef::from_array_view(([20usize, 8, 2], &input[..])).unwrap();
        let outputs = session.run(ort::inputs![tensor]).unwrap();
        let (_, xy) = outputs["pred_xy"].try_extract_tensor::<f32>().unwrap();
        xy[0]
    };
    bare(&mut session);
    let (_, ort_alone) = counted(|| bare(&mut session));
    assert!(ort_alone > 0, "ort's run allocates nothing now: the bound run is no longer needed");
    assert_eq!(wrapper, ort_alone, "socnav's wrapper allocates {wrapper} per run, ort alone {ort_alone}");
    assert!(per_tick.iter().all(|&n| n == 0), "per tick {per_tick:?} (ort's run alone: {ort_alone})");
}
