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
        let n = self.len();
        if n == 0 || dt_s <= 0.0 || t_s <= 0.0 {
            let sigma_m = if n > 0 && t_s > 0.0 { self.points[0].sigma_m } else { 0.0 };
            return ForecastPoint { position: self.start, sigma_m };
        }
        let k = t_s / dt_s; // 0 = start, 1 = points[0], ...
        if k >= n as f64 {
            return self.points[n - 1];
        }
        let i = k.floor() as usize;
        let frac = k - i as f64;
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
        match self.as_slice().get(index) {
            Some(agent) => agent.at(ahead_s + self.age_s(now_s), self.dt_s),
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
mod tests {
    use super::*;

    #[test]
    fn interpolates_between_start_and_points() {
        let mut f = Forecast::EMPTY;
        f.dt_s = 0.5;
        let a = f.push_agent(7, Vec2::new(0.0, 0.0), 0.3).unwrap();
        a.push(ForecastPoint { position: Vec2::new(1.0, 0.0), sigma_m: 0.2 }).unwrap();
        a.push(ForecastPoint { position: Vec2::new(2.0, 0.0), sigma_m: 0.4 }).unwrap();
        let a = &f.as_slice()[0];
        assert_eq!(a.at(0.0, 0.5).position, Vec2::new(0.0, 0.0));
        let mid = a.at(0.25, 0.5);
        assert!((mid.position.x - 0.5).abs() < 1e-12 && (mid.sigma_m - 0.1).abs() < 1e-12);
        let mid = a.at(0.75, 0.5);
        assert!((mid.position.x - 1.5).abs() < 1e-12 && (mid.sigma_m - 0.3).abs() < 1e-12);
        assert_eq!(a.at(9.0, 0.5).position, Vec2::new(2.0, 0.0));
        assert!((f.horizon_s() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn counts_past_capacity_are_faults_not_panics() {
        let mut f = Forecast::EMPTY;
        f.dt_s = 0.4;
        f.count = 1000;
        assert!(matches!(f.first_fault(), Some(MessageFault::OverCapacity { field: "forecast.count", .. })));
        assert_eq!(f.as_slice().len(), MAX_AGENTS);
        f.count = 1;
        f.agents[0].count = 1000;
        assert!(matches!(
            f.first_fault(),
            Some(MessageFault::OverCapacity { field: "forecast.agents.count", count: 1000, .. })
        ));
        assert_eq!(f.agents[0].points().len(), MAX_FORECAST_POINTS);
        let _ = f.agents[0].at(100.0, 0.4);
        assert_eq!(f.horizon_s(), MAX_FORECAST_POINTS as f64 * 0.4);
    }

    #[test]
    fn a_zero_time_step_with_points_is_refused() {
        let mut f = Forecast::EMPTY;
        let a = f.push_agent(1, Vec2::ZERO, 0.3).unwrap();
        a.push(ForecastPoint { position: Vec2::new(1.0, 0.0), sigma_m: 0.1 }).unwrap();
        assert!(matches!(f.first_fault(), Some(MessageFault::OutOfRange { field: "forecast.dt_s", .. })));
        f.dt_s = 0.4;
        assert_eq!(f.first_fault(), None);
        // No points at all (e.g. the `static` forecaster's people) needs no time step.
        let mut none = Forecast::EMPTY;
        none.push_agent(1, Vec2::ZERO, 0.3).unwrap();
        assert_eq!(none.first_fault(), None);
    }

    #[test]
    fn capacity_is_enforced() {
        let mut f = Forecast::EMPTY;
        for i in 0..MAX_AGENTS {
            f.push_agent(i as u32, Vec2::ZERO, 0.3).unwrap();
        }
        assert!(f.push_agent(99, Vec2::ZERO, 0.3).is_err());
    }

    #[test]
    fn a_forecast_is_read_at_the_readers_time_not_its_own() {
        let mut f = Forecast { time_s: 10.0, dt_s: 0.5, ..Forecast::EMPTY };
        let a = f.push_agent(4, Vec2::ZERO, 0.3).unwrap();
        for k in 1..=4 {
            a.push(ForecastPoint { position: Vec2::new(k as f64 * 0.5, 0.0), sigma_m: 0.1 * k as f64 })
                .unwrap();
        }
        // Of the same tick: exactly the agent's own reading.
        for ahead in [0.0, 0.3, 0.75, 1.9, 5.0] {
            assert_eq!(f.at_time(0, 10.0, ahead), f.agents[0].at(ahead, 0.5));
        }
        // Made 0.4 s before the reader's now (a lagging real-time forecaster): 0.5 s ahead of
        // now is 0.9 s into the forecast, not 0.5.
        let late = f.at_time(0, 10.4, 0.5);
        assert!((late.position.x - 0.9).abs() < 1e-12, "{late:?}");
        assert_eq!(f.age_s(10.4), 10.4 - 10.0);
        // An index past the valid agents is no forecast, not a panic.
        assert_eq!(f.at_time(7, 10.0, 1.0).position, Vec2::ZERO);
    }

    proptest::proptest! {
        /// The velocity is the position's time derivative: central differences of `at_time`
        /// agree with it away from the points' times (where the slope changes), before the
        /// start, inside the forecast and past its end, also for a forecast made earlier.
        #[test]
        fn the_velocity_is_the_positions_time_derivative(
            xs in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 1..12),
            ahead in -1.0f64..8.0,
            age in 0.0f64..0.3,
        ) {
            let mut f = Forecast { time_s: 3.0, dt_s: 0.4, ..Forecast::EMPTY };
            let a = f.push_agent(1, Vec2::new(0.5, -0.5), 0.3).unwrap();
            for &(x, y) in &xs {
                a.push(ForecastPoint { position: Vec2::new(x, y), sigma_m: 0.1 }).unwrap();
            }
            let now = 3.0 + age;
            let k = (ahead + age) / 0.4;
            proptest::prop_assume!((k - k.round()).abs() > 1e-3);
            let h = 1e-7;
            let fd = (f.at_time(0, now, ahead + h).position - f.at_time(0, now, ahead - h).position) / (2.0 * h);
            let v = f.velocity_at_time(0, now, ahead);
            proptest::prop_assert!((v - fd).norm() < 1e-5, "{v:?} vs {fd:?}");
        }
    }

    #[test]
    fn an_agent_past_the_valid_ones_stands_still() {
        let f = Forecast { dt_s: 0.4, ..Forecast::EMPTY };
        assert_eq!(f.velocity_at_time(3, 0.0, 1.0), Vec2::ZERO);
    }
}
