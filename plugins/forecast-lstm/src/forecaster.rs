//! [`LstmForecaster`]: histories in, one batched ONNX call, `Forecast` out.

use std::collections::HashMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use socnav_algorithms::extrapolation::{ConstantVelocity, ConstantVelocityParams};
use socnav_core::{
    ConfigError, Forecast, ForecastPoint, Forecaster, RobotState, StageConfig, StageError, Tracks, Vec2,
    MAX_AGENTS,
};
use socnav_onnx::{Contract, Dim, OnnxModel, Port};

use crate::history::TrackHistory;

/// The model contract: `obs_xy [agents, obs_len, 2]` in, `pred_xy [agents, pred_len, 2]` and
/// `pred_sigma [agents, pred_len]` out, world frame, metres.
pub const FORECAST_CONTRACT: Contract = Contract {
    name: "socnav-forecast/1",
    inputs: &[Port { name: "obs_xy", dims: &[Dim::Dynamic("agents"), Dim::Model("obs_len"), Dim::Fixed(2)] }],
    optional_inputs: &[],
    outputs: &[
        Port { name: "pred_xy", dims: &[Dim::Dynamic("agents"), Dim::Model("pred_len"), Dim::Fixed(2)] },
        Port { name: "pred_sigma", dims: &[Dim::Dynamic("agents"), Dim::Model("pred_len")] },
    ],
};

/// Parameters of [`LstmForecaster`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LstmParams {
    /// The ONNX model, relative to the pipeline file.
    pub model: String,
    /// How far ahead to predict, s.
    pub horizon_s: f64,
    /// Time between predicted points, s.
    pub dt_s: f64,
    /// A track unseen for longer than this starts a new history, s.
    pub forget_after_s: f64,
    /// Constant-velocity fallback: σ of the first instant, m.
    pub sigma0_m: f64,
    /// Constant-velocity fallback: growth of σ per second, m/s.
    pub sigma_growth_mps: f64,
    /// Constant-velocity fallback: extra growth per second and per m/s of speed.
    pub sigma_growth_per_speed: f64,
}

impl Default for LstmParams {
    fn default() -> Self {
        let cv = ConstantVelocityParams::default();
        Self {
            model: String::new(),
            horizon_s: cv.horizon_s,
            dt_s: cv.dt_s,
            forget_after_s: 1.0,
            sigma0_m: cv.sigma0_m,
            sigma_growth_mps: cv.sigma_growth_mps,
            sigma_growth_per_speed: cv.sigma_growth_per_speed,
        }
    }
}

impl LstmParams {
    /// The constant-velocity part (output horizon and step, the fallback's σ).
    fn constant_velocity(&self) -> ConstantVelocityParams {
        ConstantVelocityParams {
            horizon_s: self.horizon_s,
            dt_s: self.dt_s,
            sigma0_m: self.sigma0_m,
            sigma_growth_mps: self.sigma_growth_mps,
            sigma_growth_per_speed: self.sigma_growth_per_speed,
        }
    }
}

/// The `lstm` forecaster.
#[derive(Debug)]
pub struct LstmForecaster {
    forget_after_s: f64,
    constant_velocity: ConstantVelocity,
    model: OnnxModel,
    obs_len: usize,
    pred_len: usize,
    step_s: f64,
    histories: HashMap<u32, TrackHistory>,
    /// Histories of tracks forgotten (or of the last episode), emptied, for new tracks to
    /// reuse: a track that appears allocates nothing once as many have been seen before.
    spare_histories: Vec<TrackHistory>,
    history_capacity: usize,
    window: Vec<Vec2>,
    input: Vec<f32>,
    batch_ids: Vec<usize>,
}

impl LstmForecaster {
    /// Builds the stage from its TOML table: loads and checks the model.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: LstmParams = cfg.parse()?;
        if p.model.is_empty() {
            return Err(cfg.invalid(
                "model",
                "missing: the ONNX model file, e.g. model = \"../../models/lstm/zara1.onnx\"",
            ));
        }
        // Output step, horizon and the fallback's σ are validated as constant velocity's.
        let constant_velocity = ConstantVelocity::new(p.constant_velocity(), cfg)?;
        cfg.require_non_negative(&[("forget_after_s", p.forget_after_s)])?;
        let path: PathBuf = cfg.params().resolve_path(&p.model);
        let model = OnnxModel::load(&path, FORECAST_CONTRACT)
            .map_err(|e| cfg.params().file_error("model", e.to_string()))?;
        let obs_len = model.input_shape(0)[1] as usize;
        let pred_len = model.output_shape(0)[1] as usize;
        if obs_len < 2 || model.output_shape(1)[1] as usize != pred_len {
            return Err(cfg.params().file_error(
                "model",
                format!("{}: needs obs_len ≥ 2 and pred_xy/pred_sigma of the same length", path.display()),
            ));
        }
        let step_s = match model.metadata("socnav.dt_s") {
            None => 0.4,
            Some(text) => {
                text.trim().parse::<f64>().ok().filter(|s| *s > 0.0 && s.is_finite()).ok_or_else(|| {
                    cfg.params().file_error(
                        "model",
                        format!("{}: metadata socnav.dt_s = `{text}` is not a step > 0", path.display()),
                    )
                })?
            }
        };
        let period_s = cfg.pipeline().period_s();
        let history_capacity = ((obs_len - 1) as f64 * step_s / period_s).ceil() as usize + 3;
        Ok(Self {
            forget_after_s: p.forget_after_s,
            constant_velocity,
            model,
            obs_len,
            pred_len,
            step_s,
            histories: HashMap::with_capacity(2 * MAX_AGENTS),
            spare_histories: Vec::with_capacity(2 * MAX_AGENTS),
            history_capacity,
            window: vec![Vec2::ZERO; obs_len],
            input: Vec::with_capacity(MAX_AGENTS * obs_len * 2),
            batch_ids: Vec::with_capacity(MAX_AGENTS),
        })
    }

    fn update_histories(&mut self, tracks: &Tracks) {
        let now = tracks.time_s;
        let span_s = (self.obs_len - 1) as f64 * self.step_s;
        let forget = self.forget_after_s;
        let spare = &mut self.spare_histories;
        self.histories.retain(|_, h| {
            let keep = now - h.last_seen_s <= forget;
            if !keep {
                // An empty history in its place (no allocation) until the entry goes.
                let mut old = std::mem::take(h);
                old.clear();
                spare.push(old);
            }
            keep
        });
        for a in tracks.as_slice() {
            let capacity = self.history_capacity;
            let spare = &mut self.spare_histories;
            let h = self
                .histories
                .entry(a.id)
                .or_insert_with(|| spare.pop().unwrap_or_else(|| TrackHistory::with_capacity(capacity)));
            h.push(now, a.position, span_s);
        }
    }

    /// Model position and σ at `t_s` after now for batch row `row` of the model's output
    /// (`xy`, `sigma`), from the current position `start` (t = 0) through the model's points,
    /// extended linearly after the last one.
    fn model_at(&self, xy: &[f32], sigma: &[f32], row: usize, start: Vec2, t_s: f64) -> ForecastPoint {
        let n = self.pred_len;
        let point = |j: usize| -> (Vec2, f64) {
            // j = 0 is now; j ≥ 1 is model point j − 1.
            if j == 0 {
                return (start, self.constant_velocity.params().sigma0_m);
            }
            let i = row * n + (j - 1);
            (Vec2::new(xy[2 * i] as f64, xy[2 * i + 1] as f64), sigma[i] as f64)
        };
        let k = t_s / self.step_s;
        let (j0, frac) =
            if k >= n as f64 { (n - 1, k - (n - 1) as f64) } else { (k.floor() as usize, k.fract()) };
        let (p0, s0) = point(j0);
        let (p1, s1) = point(j0 + 1);
        ForecastPoint { position: p0 + (p1 - p0) * frac, sigma_m: (s0 + (s1 - s0) * frac).max(0.0) }
    }
}

impl Forecaster for LstmForecaster {
    fn reset(&mut self) {
        for (_, mut h) in self.histories.drain() {
            h.clear();
            self.spare_histories.push(h);
        }
    }

    fn forecast(
        &mut self,
        _robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        self.update_histories(tracks);
        self.input.clear();
        self.batch_ids.clear();
        for (index, a) in tracks.as_slice().iter().enumerate() {
            let h = &self.histories[&a.id];
            if h.covers(self.obs_len, self.step_s) {
                h.resample(self.step_s, &mut self.window);
                self.input.extend(self.window.iter().flat_map(|p| [p.x as f32, p.y as f32]));
                self.batch_ids.push(index);
            }
        }
        if !self.batch_ids.is_empty() {
            // Into tensors bound once per batch size (`OnnxModel::bind`): after the first ticks
            // with each number of tracks, no allocation.
            let n = self.batch_ids.len();
            let failed = |e: socnav_onnx::OnnxError| StageError::Failed(e.to_string());
            self.model
                .bind(&[&[n, self.obs_len, 2]], &[&[n, self.pred_len, 2], &[n, self.pred_len]])
                .map_err(failed)?;
            match self.model.bound_input(0) {
                Some(input) if input.len() == self.input.len() => input.copy_from_slice(&self.input),
                _ => return Err(StageError::Failed("the bound input does not fit the tracks".into())),
            }
            self.model.run_bound().map_err(failed)?;
            let (xy, sigma) = (self.model.bound_output(0), self.model.bound_output(1));
            if let Some(bad) = xy.iter().chain(sigma).find(|v| !v.is_finite()) {
                return Err(StageError::Failed(format!(
                    "model {} returned {bad}",
                    self.model.path().display()
                )));
            }
        }
        // Constant velocity for every track, then the model's points for those it ran on.
        self.constant_velocity.extrapolate(tracks, true, out)?;
        let dt_s = self.constant_velocity.params().dt_s;
        // The model's output where it wrote it (read only when it ran: a batch).
        let (xy, sigma) = (self.model.bound_output(0), self.model.bound_output(1));
        for (row, &index) in self.batch_ids.iter().enumerate() {
            let agent = &mut out.agents[index];
            let start = agent.start;
            for (k, point) in agent.points[..agent.count as usize].iter_mut().enumerate() {
                *point = self.model_at(xy, sigma, row, start, (k + 1) as f64 * dt_s);
            }
        }
        Ok(())
    }
}
