//! `kalman`: a pedestrian forecaster that filters each track's positions with a
//! constant-velocity Kalman filter (white-noise acceleration model) and predicts with the
//! filter's mean and covariance — so σ comes from the filter, not from a rule of thumb.
//!
//! State per track: `[x, y, vx, vy]`; measurement: the track's position with
//! `measurement_std_m`; process noise: acceleration with spectral density
//! `accel_std_mps2²`. The forecast's σ at each point is √(largest eigenvalue) of the predicted
//! position covariance.

use serde::{Deserialize, Serialize};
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

type Mat4 = [[f64; 4]; 4];

#[derive(Clone, Copy, Debug)]
struct Filter {
    id: u32,
    seen: bool,
    time_s: f64,
    x: [f64; 4],
    p: Mat4,
}

fn predict(x: &[f64; 4], p: &Mat4, dt: f64, q: f64) -> ([f64; 4], Mat4) {
    // x' = F x with F = [I dt·I; 0 I]; P' = F P Fᵀ + Q (white-noise acceleration).
    let xn = [x[0] + dt * x[2], x[1] + dt * x[3], x[2], x[3]];
    let mut f = [[0.0; 4]; 4];
    for (i, row) in f.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    f[0][2] = dt;
    f[1][3] = dt;
    let mut fp = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            fp[i][j] = (0..4).map(|k| f[i][k] * p[k][j]).sum();
        }
    }
    let mut pn = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            pn[i][j] = (0..4).map(|k| fp[i][k] * f[j][k]).sum();
        }
    }
    let (dt2, dt3, dt4) = (dt * dt, dt * dt * dt, dt * dt * dt * dt);
    for a in 0..2 {
        pn[a][a] += q * dt4 / 4.0;
        pn[a][a + 2] += q * dt3 / 2.0;
        pn[a + 2][a] += q * dt3 / 2.0;
        pn[a + 2][a + 2] += q * dt2;
    }
    (xn, pn)
}

fn update(x: &mut [f64; 4], p: &mut Mat4, z: Vec2, r: f64) {
    // H = [I 0]; S = P[0..2,0..2] + R; K = P Hᵀ S⁻¹.
    let s = [[p[0][0] + r, p[0][1]], [p[1][0], p[1][1] + r]];
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    if det.abs() < 1e-12 {
        return;
    }
    let si = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
    let mut k = [[0.0; 2]; 4];
    for (i, row) in k.iter_mut().enumerate() {
        for (j, kij) in row.iter_mut().enumerate() {
            *kij = p[i][0] * si[0][j] + p[i][1] * si[1][j];
        }
    }
    let innovation = [z.x - x[0], z.y - x[1]];
    for i in 0..4 {
        x[i] += k[i][0] * innovation[0] + k[i][1] * innovation[1];
    }
    let mut pn = *p;
    for i in 0..4 {
        for j in 0..4 {
            pn[i][j] -= k[i][0] * p[0][j] + k[i][1] * p[1][j];
        }
    }
    *p = pn;
}

fn position_sigma(p: &Mat4) -> f64 {
    let (a, b, c) = (p[0][0], p[0][1], p[1][1]);
    let mean = 0.5 * (a + c);
    let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    (mean + spread).max(0.0).sqrt()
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
        for (key, v) in [
            ("horizon_s", p.horizon_s),
            ("dt_s", p.dt_s),
            ("measurement_std_m", p.measurement_std_m),
            ("accel_std_mps2", p.accel_std_mps2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(cfg.invalid(key, format!("must be > 0, got {v}")));
            }
        }
        let points = (p.horizon_s / p.dt_s).round() as usize;
        if points == 0 || points > MAX_FORECAST_POINTS {
            return Err(cfg.invalid(
                "horizon_s",
                format!("gives {points} points; must be in 1..={MAX_FORECAST_POINTS}"),
            ));
        }
        let empty = Filter { id: 0, seen: false, time_s: 0.0, x: [0.0; 4], p: [[0.0; 4]; 4] };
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
                        x: [a.position.x, a.position.y, a.velocity.x, a.velocity.y],
                        p: [[r, 0.0, 0.0, 0.0], [0.0, r, 0.0, 0.0], [0.0, 0.0, v0, 0.0], [0.0, 0.0, 0.0, v0]],
                    };
                    self.count += 1;
                    self.count - 1
                }
            };
            let f = &mut self.filters[i];
            let dt = (tracks.time_s - f.time_s).max(0.0);
            if dt > 0.0 {
                let (x, p) = predict(&f.x, &f.p, dt, q);
                f.x = x;
                f.p = p;
            }
            update(&mut f.x, &mut f.p, a.position, r);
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
            let agent = out.push_agent(a.id, Vec2::new(f.x[0], f.x[1]), a.radius_m)?;
            let (mut x, mut p) = (f.x, f.p);
            for _ in 0..self.points {
                (x, p) = predict(&x, &p, self.params.dt_s, q);
                agent.push(ForecastPoint { position: Vec2::new(x[0], x[1]), sigma_m: position_sigma(&p) })?;
            }
        }
        Ok(())
    }
}

socnav_core::export_plugin!(forecaster, "kalman", KalmanForecaster::from_config);
