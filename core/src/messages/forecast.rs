//! [`Forecast`]: predicted future positions of each tracked agent.

use super::check::{all_finite, within_capacity};
use super::{CapacityError, CheckMessage, MessageFault, MAX_AGENTS, MAX_FORECAST_POINTS};
use crate::geometry::Vec2;

/// One predicted position and its isotropic standard deviation.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForecastPoint {
    /// Predicted position in the world frame, m.
    pub position: Vec2,
    /// Standard deviation of the prediction, m.
    pub sigma_m: f64,
}

/// Prediction for one agent: `points[k]` is its position at `(k + 1) * dt_s` after the
/// forecast's `time_s`; `start` is where it is at `time_s`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentForecast {
    /// The track id this forecast belongs to.
    pub id: u32,
    /// Number of valid future points.
    pub count: u32,
    /// Agent radius, m.
    pub radius_m: f64,
    /// Position at the forecast time, m.
    pub start: Vec2,
    /// Future points; only the first `count` are meaningful.
    pub points: [ForecastPoint; MAX_FORECAST_POINTS],
}

impl AgentForecast {
    /// An empty forecast for no agent.
    pub const EMPTY: AgentForecast = AgentForecast {
        id: 0,
        count: 0,
        radius_m: 0.0,
        start: Vec2::ZERO,
        points: [ForecastPoint { position: Vec2::ZERO, sigma_m: 0.0 }; MAX_FORECAST_POINTS],
    };

    /// The valid future points.
    pub fn points(&self) -> &[ForecastPoint] {
        &self.points[..self.len()]
    }

    /// Number of valid future points (`count`, never more than the capacity).
    pub fn len(&self) -> usize {
        (self.count as usize).min(MAX_FORECAST_POINTS)
    }

    /// True when no future point is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the agent, where it is now or at any forecast point, comes within `distance_m`
    /// of `point`: how the kinematic planners tell who can matter this tick (each with its
    /// own reach).
    pub fn comes_within(&self, point: Vec2, distance_m: f64) -> bool {
        std::iter::once(self.start)
            .chain(self.points().iter().map(|q| q.position))
            .any(|q| q.distance(point) <= distance_m)
    }

    /// Predicted position and σ at `t_s` after the forecast time, linearly interpolated
    /// between points (`dt_s` apart) and held constant after the last one.
    pub fn at(&self, t_s: f64, dt_s: f64) -> ForecastPoint {
        self.at_instant(&ForecastInstant::new(t_s, dt_s))
    }

    /// [`at`](Self::at) at a time whose place along the points is worked out already (the
    /// same for every agent of a forecast): the same point, bit for bit.
    #[inline]
    pub fn at_instant(&self, instant: &ForecastInstant) -> ForecastPoint {
        let n = self.len();
        if n == 0 || !instant.after_start {
            let sigma_m = if n > 0 && instant.t_positive { self.points[0].sigma_m } else { 0.0 };
            return ForecastPoint { position: self.start, sigma_m };
        }
        if instant.k >= n as f64 {
            return self.points[n - 1];
        }
        let (i, frac) = (instant.i, instant.frac);
        let (a, a_sigma) = if i == 0 {
            (self.start, 0.0)
        } else {
            (self.points[i - 1].position, self.points[i - 1].sigma_m)
        };
        let b = self.points[i];
        ForecastPoint { position: a.lerp(b.position, frac), sigma_m: a_sigma + (b.sigma_m - a_sigma) * frac }
    }

    /// The predicted velocity at `t_s`, m/s: the time derivative of [`at`](Self::at)'s
    /// position — the slope of the segment `t_s` falls in, zero before the forecast starts
    /// and after its last point (where `at` holds still). At a point itself, the slope of the
    /// segment that starts there.
    pub fn velocity_at(&self, t_s: f64, dt_s: f64) -> Vec2 {
        let n = self.len();
        if n == 0 || dt_s <= 0.0 || t_s <= 0.0 {
            return Vec2::ZERO;
        }
        let k = t_s / dt_s;
        if k >= n as f64 {
            return Vec2::ZERO;
        }
        let i = k.floor() as usize;
        let a = if i == 0 { self.start } else { self.points[i - 1].position };
        (self.points[i].position - a) / dt_s
    }
}

/// Where a time `t_s` after the forecast time falls along points `dt_s` apart: the point
/// index and the fraction between points, worked out once and read for each agent that shares
/// `dt_s` ([`AgentForecast::at_instant`]), instead of a division and a floor per agent.
#[derive(Clone, Copy, Debug)]
pub struct ForecastInstant {
    /// `t_s > 0`.
    t_positive: bool,
    /// Neither `t_s ≤ 0` nor `dt_s ≤ 0`: the time is along the points, not at their start.
    after_start: bool,
    /// `t_s / dt_s`: 0 at the start, 1 at the first point.
    k: f64,
    /// `⌊k⌋` (saturating; read only when `k` is within the points).
    i: usize,
    /// `k − ⌊k⌋`.
    frac: f64,
}

impl ForecastInstant {
    /// The place of `t_s` along points `dt_s` apart.
    pub fn new(t_s: f64, dt_s: f64) -> Self {
        let t_positive = t_s > 0.0;
        if dt_s <= 0.0 || t_s <= 0.0 {
            return Self { t_positive, after_start: false, k: 0.0, i: 0, frac: 0.0 };
        }
        let k = t_s / dt_s;
        let i = k.floor() as usize;
        Self { t_positive, after_start: true, k, i, frac: k - i as f64 }
    }
}

/// Forecasts for every tracked agent at `time_s`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Forecast {
    /// Time the forecast starts from, seconds since the episode start.
    pub time_s: f64,
    /// Time between consecutive future points, s.
    pub dt_s: f64,
    /// Number of valid agent forecasts.
    pub count: u32,
    /// Explicit padding.
    pub _reserved: u32,
    /// Per-agent forecasts; only the first `count` are meaningful.
    pub agents: [AgentForecast; MAX_AGENTS],
}

impl Default for Forecast {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Forecast {
    /// No agents.
    pub const EMPTY: Forecast = Forecast {
        time_s: 0.0,
        dt_s: 0.0,
        count: 0,
        _reserved: 0,
        agents: [AgentForecast::EMPTY; MAX_AGENTS],
    };

    /// Removes every agent forecast.
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// How long before `now_s` (the reader's clock) this forecast was made, s: 0 when the
    /// forecast is of the same tick (lockstep), more when it was made earlier (a real-time
    /// pipeline whose forecaster lags the robot's state).
    pub fn age_s(&self, now_s: f64) -> f64 {
        (now_s - self.time_s).max(0.0)
    }

    /// Where agent `index` is predicted `ahead_s` after `now_s` (the reader's clock: its
    /// robot state's time), with σ: read at `ahead_s` plus the forecast's [`age_s`](Self::age_s)
    /// along its points, `dt_s` apart. For a forecast of the same tick this is
    /// `agents[index].at(ahead_s, dt_s)` exactly. An index past the valid agents reads as no
    /// forecast: the start of an empty one.
    pub fn at_time(&self, index: usize, now_s: f64, ahead_s: f64) -> ForecastPoint {
        self.at_instant(index, &self.instant(now_s, ahead_s))
    }

    /// Where `ahead_s` after `now_s` falls along this forecast's points, for
    /// [`at_instant`](Self::at_instant): worked out once for every agent.
    pub fn instant(&self, now_s: f64, ahead_s: f64) -> ForecastInstant {
        ForecastInstant::new(ahead_s + self.age_s(now_s), self.dt_s)
    }

    /// [`at_time`](Self::at_time) at an `instant` of this forecast: the same point, bit for bit.
    #[inline]
    pub fn at_instant(&self, index: usize, instant: &ForecastInstant) -> ForecastPoint {
        match self.as_slice().get(index) {
            Some(agent) => agent.at_instant(instant),
            None => ForecastPoint::default(),
        }
    }

    /// The velocity of agent `index` `ahead_s` after `now_s`, read as [`at_time`](Self::at_time)
    /// reads the position (its time derivative; zero for an index past the valid agents).
    pub fn velocity_at_time(&self, index: usize, now_s: f64, ahead_s: f64) -> Vec2 {
        match self.as_slice().get(index) {
            Some(agent) => agent.velocity_at(ahead_s + self.age_s(now_s), self.dt_s),
            None => Vec2::ZERO,
        }
    }

    /// Appends an agent and returns it for filling in, or fails when full.
    pub fn push_agent(
        &mut self,
        id: u32,
        start: Vec2,
        radius_m: f64,
    ) -> Result<&mut AgentForecast, CapacityError> {
        let n = self.count as usize;
        if n >= MAX_AGENTS {
            return Err(CapacityError { message: "Forecast", capacity: MAX_AGENTS });
        }
        self.count += 1;
        let a = &mut self.agents[n];
        a.id = id;
        a.start = start;
        a.radius_m = radius_m;
        a.count = 0;
        Ok(a)
    }

    /// The valid agent forecasts.
    pub fn as_slice(&self) -> &[AgentForecast] {
        &self.agents[..(self.count as usize).min(MAX_AGENTS)]
    }

    /// Horizon covered by the forecast, s.
    pub fn horizon_s(&self) -> f64 {
        self.as_slice().iter().map(|a| a.len()).max().unwrap_or(0) as f64 * self.dt_s
    }
}

impl AgentForecast {
    /// Appends a future point, or fails when [`MAX_FORECAST_POINTS`] are held.
    pub fn push(&mut self, p: ForecastPoint) -> Result<(), CapacityError> {
        let n = self.count as usize;
        if n >= MAX_FORECAST_POINTS {
            return Err(CapacityError { message: "AgentForecast", capacity: MAX_FORECAST_POINTS });
        }
        self.points[n] = p;
        self.count += 1;
        Ok(())
    }
}

impl CheckMessage for Forecast {
    fn check(&self) -> Result<(), MessageFault> {
        within_capacity("forecast.count", self.count, MAX_AGENTS)?;
        all_finite("forecast.time_s", &[self.time_s])?;
        all_finite("forecast.dt_s", &[self.dt_s])?;
        let has_points = self.as_slice().iter().any(|a| a.count > 0);
        if has_points && self.dt_s <= 0.0 {
            // `at` would hold every agent at its start: a forecast that predicts nothing.
            return Err(MessageFault::OutOfRange {
                field: "forecast.dt_s",
                value: self.dt_s,
                expected: "> 0",
            });
        }
        for a in self.as_slice() {
            within_capacity("forecast.agents.count", a.count, MAX_FORECAST_POINTS)?;
            all_finite("forecast.start", &[a.start.x, a.start.y])?;
            all_finite("forecast.radius_m", &[a.radius_m])?;
            for p in a.points() {
                all_finite("forecast.position", &[p.position.x, p.position.y])?;
                all_finite("forecast.sigma_m", &[p.sigma_m])?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
