//! [`score_stage`]: any forecaster stage — a registered plugin or a library, built through the
//! registry — scored on the Social-GAN windows, fed to it tick by tick as tracks.

use socnav_core::{
    kind, Board, Forecast, Observation, Perceived, StageConfig, TrackedAgent, Vec2, MAX_AGENTS,
};
use socnav_datasets::{DisplacementErrors, WindowSet, OBS_LEN, PRED_LEN, STEP_S};

use super::{Errors, ForecastEvalError};

/// How the report names a stage: its plugin or library.
pub(super) fn stage_name(cfg: &StageConfig) -> String {
    match cfg.library() {
        Some(lib) => format!("forecaster library {}", lib.display()),
        None => format!("forecaster plugin \"{}\"", cfg.plugin()),
    }
}

/// ADE/FDE and coverage of the forecaster stage `cfg` on `windows`: each group of windows
/// sharing their frames (at most a `Tracks` message's worth at a time) is one episode of 8
/// ticks for the stage, reset first; its forecast at the last observed tick is compared with
/// the 12 true future positions.
pub fn score_stage(cfg: &StageConfig, scene: &str, windows: &WindowSet) -> Result<Errors, ForecastEvalError> {
    let mut stage = crate::builtin_registry().build::<kind::Forecaster>(cfg)?;
    let failed = |e: socnav_core::StageError| ForecastEvalError::Stage {
        scene: scene.to_owned(),
        message: e.to_string(),
    };
    let (mut obs, mut perceived, mut forecast) =
        (Box::<Observation>::default(), Box::<Perceived>::default(), Box::<Forecast>::default());
    let mut errors = DisplacementErrors::default();
    for group in windows.scenes().flat_map(|chunk| chunk.chunks(MAX_AGENTS)) {
        stage.reset();
        for t in 0..OBS_LEN {
            let now_s = t as f64 * STEP_S;
            obs.robot.time_s = now_s;
            let tracks = &mut perceived.tracks;
            tracks.clear();
            tracks.time_s = now_s;
            for (i, w) in group.iter().enumerate() {
                let (a, b) = if t == 0 { (w[0], w[1]) } else { (w[t - 1], w[t]) };
                let agent = TrackedAgent {
                    id: i as u32,
                    position: Vec2::new(w[t][0], w[t][1]),
                    velocity: Vec2::new(b[0] - a[0], b[1] - a[1]) / STEP_S,
                    radius_m: 0.3,
                    ..Default::default()
                };
                tracks.push(agent).map_err(|e| failed(e.into()))?;
            }
            forecast.clear();
            stage.step(&Board::new(&obs).with_perceived(&perceived), &mut forecast).map_err(failed)?;
        }
        let now_s = obs.robot.time_s;
        for (i, w) in group.iter().enumerate() {
            let at = |k: usize| forecast.at_time(i, now_s, (k + 1) as f64 * STEP_S);
            let predicted: [[f64; 2]; PRED_LEN] = std::array::from_fn(|k| {
                let p = at(k).position;
                [p.x, p.y]
            });
            let sigmas: [f64; PRED_LEN] = std::array::from_fn(|k| at(k).sigma_m);
            errors.add_with_sigma(&predicted, &sigmas, &w[OBS_LEN..]);
        }
    }
    Ok(Errors::of(&errors))
}
