//! `socnav bench --forecaster-model M`: per-tick cost of the `constant-velocity` and `lstm`
//! forecasters on the same tracks, interleaved tick by tick so machine noise hits both.
//!
//! `n` people walk straight lines at 10 Hz; after 3 s (every track has the LSTM's 2.8 s of
//! history) each tick calls both forecasters once. The LSTM's time covers the history update,
//! resampling, one batched ONNX Runtime call for all tracks and the interpolation to
//! `Forecast`.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::config::PipelineInfo;
use socnav_core::{
    kind, Board, Forecast, Observation, Perceived, StageConfig, StageKind, TrackedAgent, Tracks, Vec2,
};

use crate::bench::percentile;
use crate::{builtin_registry, RunError};

/// One crowd size's figures.
#[derive(Clone, Debug, Serialize)]
pub struct ForecasterRow {
    /// Tracks per tick.
    pub tracks: usize,
    /// Ticks timed per forecaster.
    pub ticks: usize,
    /// constant-velocity median, µs per tick.
    pub cv_p50_us: f64,
    /// lstm median, µs per tick.
    pub lstm_p50_us: f64,
    /// lstm 99th percentile, µs per tick.
    pub lstm_p99_us: f64,
}

fn tracks_at(n: usize, t: f64) -> Tracks {
    let mut tracks = Tracks::EMPTY;
    tracks.time_s = t;
    for i in 0..n {
        let angle = i as f64 * 2.4;
        let v = Vec2::new(angle.cos(), angle.sin()) * (0.8 + 0.02 * i as f64);
        let start = Vec2::new((i % 8) as f64, (i / 8) as f64);
        let agent = TrackedAgent {
            id: i as u32,
            position: start + v * t,
            velocity: v,
            radius_m: 0.3,
            ..Default::default()
        };
        tracks.push(agent).expect("bench crowds fit in Tracks");
    }
    tracks
}

/// Times both forecasters at each crowd size.
pub fn run(model: &Path, track_counts: &[usize], ticks: usize) -> Result<Vec<ForecasterRow>, RunError> {
    let registry = builtin_registry();
    let info = PipelineInfo { name: "bench".into(), rate_hz: 10.0 };
    let build = |body: String| StageConfig::from_toml_str(StageKind::Forecaster, &body, info.clone());
    let cv_cfg = build("plugin = \"constant-velocity\"".into())?;
    let lstm_cfg = build(format!("plugin = \"lstm\"\nmodel = {:?}", model.display().to_string()))?;
    let obs = Box::<Observation>::default();
    let mut perceived = Box::<Perceived>::default();
    let mut out = Box::<Forecast>::default();
    let mut rows = Vec::new();
    for &n in track_counts {
        let mut cv = registry.build::<kind::Forecaster>(&cv_cfg)?;
        let mut lstm = registry.build::<kind::Forecaster>(&lstm_cfg)?;
        for tick in 0..30 {
            perceived.tracks = tracks_at(n, tick as f64 * 0.1);
            lstm.step(&Board::new(&obs).with_perceived(&perceived), &mut out)?;
        }
        let (mut cv_us, mut lstm_us) = (Vec::with_capacity(ticks), Vec::with_capacity(ticks));
        for tick in 30..30 + ticks {
            perceived.tracks = tracks_at(n, tick as f64 * 0.1);
            let board = Board::new(&obs).with_perceived(&perceived);
            let t = Instant::now();
            cv.step(&board, &mut out)?;
            cv_us.push(t.elapsed().as_secs_f64() * 1e6);
            let t = Instant::now();
            lstm.step(&board, &mut out)?;
            lstm_us.push(t.elapsed().as_secs_f64() * 1e6);
        }
        cv_us.sort_by(f64::total_cmp);
        lstm_us.sort_by(f64::total_cmp);
        rows.push(ForecasterRow {
            tracks: n,
            ticks,
            cv_p50_us: percentile(&cv_us, 0.5),
            lstm_p50_us: percentile(&lstm_us, 0.5),
            lstm_p99_us: percentile(&lstm_us, 0.99),
        });
    }
    Ok(rows)
}

/// The rows as an aligned table.
pub fn to_text(model: &Path, rows: &[ForecasterRow]) -> String {
    let mut s = format!("forecaster tick, constant-velocity vs lstm ({}), interleaved\n", model.display());
    s.push_str("tracks  ticks  cv p50 [µs]  lstm p50 [µs]  lstm p99 [µs]\n");
    for r in rows {
        s.push_str(&format!(
            "{:>6}  {:>5}  {:>11.1}  {:>13.1}  {:>13.1}\n",
            r.tracks, r.ticks, r.cv_p50_us, r.lstm_p50_us, r.lstm_p99_us
        ));
    }
    s
}
