//! `kalman`: a pedestrian forecaster that filters each track's positions with a
//! constant-velocity Kalman filter (white-noise acceleration model) and predicts with the
//! filter's mean and covariance — so σ comes from the filter, not from a rule of thumb.
//!
//! State per track: `[x, y, vx, vy]`; measurement: the track's position with
//! `measurement_std_m`; process noise: acceleration with spectral density
//! `accel_std_mps2²`. The forecast's σ at each point is √(largest eigenvalue) of the predicted
//! position covariance. The filter itself is socnav-core's [`CvKalman`], which plugins share.

use serde::{Deserialize, Serialize};
use socnav_algorithms::kalman::CvKalman;
use socnav_core::{
    ConfigError, Forecast, ForecastPoint, Forecaster, RobotState, StageConfig, StageError, Tracks, Vec2,
    MAX_AGENTS, MAX_FORECAST_POINTS,
};

/// Parameters, from the pipeline's `[forecaster]` table.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanParams {
    /// How far ahead to predict, s.
    pub horizon_s: f64,
    /// Time between predicted points, s.
    pub dt_s: f64,
    /// Standard deviation of the position measurements, m.
    pub measurement_std_m: f64,
    /// Standard deviation of the unmodelled acceleration, m/s².
    pub accel_std_mps2: f64,
}

impl Default for KalmanParams {
    fn default() -> Self {
        Self { horizon_s: 4.8, dt_s: 0.4, measurement_std_m: 0.05, accel_std_mps2: 0.2 }
    }
}

#[derive(Clone, Copy, Debug)]
struct Filter {
    id: u32,
    seen: bool,
    time_s: f64,
    kf: CvKalman,
}

/// The Kalman-filter forecaster.
pub struct KalmanForecaster {
    params: KalmanParams,
    points: usize,
    filters: [Filter; MAX_AGENTS],
    count: usize,
}

impl KalmanForecaster {
    /// Builds the forecaster from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: KalmanParams = cfg.parse()?;
        // Errors name the file, line and key: `…/pipeline.toml:14: forecaster.dt_s: must be > 0, got -1`.
        cfg.require_positive(&[
            ("horizon_s", p.horizon_s),
            ("dt_s", p.dt_s),
            ("measurement_std_m", p.measurement_std_m),
            ("accel_std_mps2", p.accel_std_mps2),
        ])?;
        let points = (p.horizon_s / p.dt_s).round() as usize;
        if points == 0 || points > MAX_FORECAST_POINTS {
            return Err(cfg.invalid(
                "horizon_s",
                format!("gives {points} points; must be in 1..={MAX_FORECAST_POINTS}"),
            ));
        }
        let empty =
            Filter { id: 0, seen: false, time_s: 0.0, kf: CvKalman::new(Vec2::ZERO, Vec2::ZERO, 0.0, 0.0) };
        Ok(Self { params: p, points, filters: [empty; MAX_AGENTS], count: 0 })
    }

    fn filter_for(&mut self, id: u32) -> Option<usize> {
        (0..self.count).find(|&i| self.filters[i].id == id)
    }
}

impl Forecaster for KalmanForecaster {
    fn reset(&mut self) {
        self.count = 0;
    }

    fn forecast(
        &mut self,
        _robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        let q = self.params.accel_std_mps2 * self.params.accel_std_mps2;
        let r = self.params.measurement_std_m * self.params.measurement_std_m;
        for f in &mut self.filters[..self.count] {
            f.seen = false;
        }
        for a in tracks.as_slice() {
            if !a.position.is_finite() {
                return Err(StageError::InvalidInput(format!("track {} has a non-finite position", a.id)));
            }
            let i = match self.filter_for(a.id) {
                Some(i) => i,
                None => {
                    // Drop the oldest unseen filter when full; start from the track's own velocity.
                    if self.count == MAX_AGENTS {
                        self.filters.copy_within(1.., 0);
                        self.count -= 1;
                    }
                    let v0 = 1.0; // prior velocity variance, (m/s)²
                    self.filters[self.count] = Filter {
                        id: a.id,
                        seen: false,
                        time_s: tracks.time_s,
                        kf: CvKalman::new(a.position, a.velocity, r, v0),
                    };
                    self.count += 1;
                    self.count - 1
                }
            };
            let f = &mut self.filters[i];
            let dt = (tracks.time_s - f.time_s).max(0.0);
            if dt > 0.0 {
                f.kf.predict(dt, q);
            }
            f.kf.update(a.position, r);
            f.time_s = tracks.time_s;
            f.seen = true;
        }
        // Forget tracks that vanished.
        let mut kept = 0;
        for i in 0..self.count {
            if self.filters[i].seen {
                self.filters[kept] = self.filters[i];
                kept += 1;
            }
        }
        self.count = kept;

        out.time_s = tracks.time_s;
        out.dt_s = self.params.dt_s;
        for a in tracks.as_slice() {
            let Some(i) = self.filter_for(a.id) else { continue };
            let f = self.filters[i];
            let agent = out.push_agent(a.id, f.kf.position(), a.radius_m)?;
            let mut kf = f.kf;
            for _ in 0..self.points {
                kf.predict(self.params.dt_s, q);
                agent.push(ForecastPoint { position: kf.position(), sigma_m: kf.position_sigma() })?;
            }
        }
        Ok(())
    }
}

socnav_core::export_plugin!(forecaster, "kalman", KalmanForecaster::from_config);
