//! `lstm` forecaster: an LSTM encoder–decoder trained on ETH/UCY (`training/`), run through
//! ONNX Runtime.
//!
//! Each tick it appends every track's position to that track's history, resamples the last
//! `obs_len` positions to the model's step (0.4 s for the shipped models) and runs all tracks
//! with enough history in one batch. The model's points (0.4 s … 4.8 s) are interpolated to the
//! pipeline's `dt_s` and `horizon_s`; beyond the model's horizon the last predicted segment is
//! extended at its velocity, σ likewise. Tracks with less than `(obs_len − 1) · step` seconds
//! of history use constant velocity with the `constant-velocity` plugin's σ model.
//! The model I/O contract is `socnav-forecast/1` (`models/lstm/README.md`).
#![warn(missing_docs)]

mod forecaster;
mod history;

pub use forecaster::{LstmForecaster, LstmParams, FORECAST_CONTRACT};
pub use history::TrackHistory;

use socnav_core::kind;
use socnav_core::{PluginInfo, Registry};

/// Registers `lstm`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Forecaster>(
        PluginInfo::new::<LstmParams>(
            "lstm",
            "LSTM encoder–decoder trained on ETH/UCY, run with ONNX Runtime (constant velocity for new tracks)",
        ),
        |cfg| Ok(Box::new(LstmForecaster::from_config(cfg)?)),
    );
}
