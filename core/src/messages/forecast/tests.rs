//! The forecast's readers: interpolation, the reader's clock, velocities, capacity checks.

use super::*;
use proptest::prelude::{prop_oneof, Just};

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
        a.push(ForecastPoint { position: Vec2::new(k as f64 * 0.5, 0.0), sigma_m: 0.1 * k as f64 }).unwrap();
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

/// The reading as `AgentForecast::at` computed it before [`ForecastInstant`] (a division and a
/// floor per call), kept to hold the shared instant to it.
fn at_before_instants(a: &AgentForecast, t_s: f64, dt_s: f64) -> ForecastPoint {
    let n = a.len();
    if n == 0 || dt_s <= 0.0 || t_s <= 0.0 {
        let sigma_m = if n > 0 && t_s > 0.0 { a.points[0].sigma_m } else { 0.0 };
        return ForecastPoint { position: a.start, sigma_m };
    }
    let k = t_s / dt_s;
    if k >= n as f64 {
        return a.points[n - 1];
    }
    let i = k.floor() as usize;
    let frac = k - i as f64;
    let (p, p_sigma) =
        if i == 0 { (a.start, 0.0) } else { (a.points[i - 1].position, a.points[i - 1].sigma_m) };
    let b = a.points[i];
    ForecastPoint { position: p.lerp(b.position, frac), sigma_m: p_sigma + (b.sigma_m - p_sigma) * frac }
}

fn bits(q: ForecastPoint) -> [u64; 3] {
    [q.position.x.to_bits(), q.position.y.to_bits(), q.sigma_m.to_bits()]
}

proptest::proptest! {
    /// One instant, worked out once, read for agents of every length (none included) gives
    /// each of them what reading it alone did, bit for bit: before the start, at it, between
    /// points, on them, past the last, and with no or a negative time step.
    #[test]
    fn one_instant_reads_every_agent_as_reading_each_alone(
        lengths in proptest::collection::vec(0usize..14, 1..6),
        t_s in prop_oneof![Just(0.0f64), Just(-0.4), Just(0.8), Just(1.2), -1.0f64..7.0],
        dt_s in prop_oneof![Just(0.4f64), Just(0.0), Just(-0.4), 0.05f64..1.0],
        seed in 0.0f64..1.0,
    ) {
        let mut f = Forecast { dt_s, ..Forecast::EMPTY };
        for (id, &n) in lengths.iter().enumerate() {
            let a = f.push_agent(id as u32, Vec2::new(seed, -seed), 0.3).unwrap();
            for k in 0..n.min(MAX_FORECAST_POINTS) {
                let x = (k as f64 + seed) * 0.37;
                let position = Vec2::new(x.sin() * 3.0, x * 0.9);
                a.push(ForecastPoint { position, sigma_m: 0.05 * x }).unwrap();
            }
        }
        let instant = ForecastInstant::new(t_s, dt_s);
        for a in f.as_slice() {
            proptest::prop_assert_eq!(bits(a.at_instant(&instant)), bits(at_before_instants(a, t_s, dt_s)));
            proptest::prop_assert_eq!(bits(a.at(t_s, dt_s)), bits(at_before_instants(a, t_s, dt_s)));
        }
    }
}
