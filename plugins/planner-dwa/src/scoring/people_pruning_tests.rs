//! The people grid's pruning ([`crate::people`]) checked against the scoring's costs: whoever it
//! leaves out or skips would have cost nothing; likewise the braking checks after a stop at the
//! goal.

use super::{comfort_cost, intrusion_cost};
use crate::braking::braking_times;
use crate::params::DwaParams;
use crate::people::{free_of, sample, PeopleSamples, PersonSample};
use proptest::prelude::*;
use socnav_core::{Forecast, ForecastPoint, Vec2};

/// The costs of a robot at `q` for `s`, by the scoring loop's formula, with no skipping.
fn costs(p: &DwaParams, radius_m: f64, q: Vec2, s: &PersonSample) -> (f64, f64) {
    let gap = q.distance(s.at.position)
        - radius_m
        - s.radius_m
        - p.ped_margin_m
        - p.ped_sigma_scale * s.at.sigma_m.min(p.ped_sigma_cap_m);
    (intrusion_cost(gap), comfort_cost(gap, p.ped_cost_scaling_factor, p.ped_inflation_radius))
}

/// One person walking straight from `(x, y)` at `(vx, vy)`, their σ growing by `sigma_growth`
/// per second, forecast 12 points 0.4 s apart.
fn walking((x, y, vx, vy, sigma_growth): (f64, f64, f64, f64, f64)) -> Forecast {
    let mut forecast = Forecast::EMPTY;
    forecast.dt_s = 0.4;
    let a = forecast.push_agent(3, Vec2::new(x, y), 0.3).unwrap();
    for j in 1..=12 {
        let t = j as f64 * 0.4;
        a.push(ForecastPoint { position: Vec2::new(x + vx * t, y + vy * t), sigma_m: sigma_growth * t })
            .unwrap();
    }
    forecast
}

proptest! {
    /// Whoever the grid leaves out at a time, or the loop skips as clear, would have cost
    /// nothing — for any robot position a trajectory can reach by then.
    #[test]
    fn a_person_left_out_or_skipped_costs_nothing(
        person in (-6.0..6.0f64, -6.0..6.0f64, -1.5..1.5f64, -1.5..1.5f64, 0.0..1.5f64),
        robot in (0.0..std::f64::consts::TAU, 0.0..1.0f64),
        steps in 1usize..40,
        k_frac in 0.0..1.0f64,
        reach_mps in 0.0..1.5f64,
    ) {
        let p = DwaParams::default();
        let forecast = walking(person);
        let radius_m = 0.3;
        let mut samples = PeopleSamples::default();
        samples.begin_tick(Vec2::ZERO, 0.0, reach_mps);
        let grid = samples.grid(&p, &forecast, &[0], radius_m, steps);
        let dt = p.sim_time / steps as f64;
        let (_, _, brake_steps) = braking_times(&p, steps, dt);
        let k = 1 + ((steps + brake_steps - 1) as f64 * k_frac) as usize;
        let t = if k <= steps {
            k as f64 * dt
        } else {
            let (end_time, extra, n) = braking_times(&p, steps, dt);
            end_time + (k - steps) as f64 * extra / n as f64
        };
        // Somewhere the robot can be at t: at most reach × t from its start.
        let (angle, fraction) = robot;
        let q = Vec2::new(angle.cos(), angle.sin()) * (reach_mps * t * fraction);
        let full = sample(&p, &forecast, 0, radius_m, &forecast.instant(0.0, t));
        let kept = samples.at(grid, k).people;
        if kept.is_empty() || free_of(q, &kept[0]) {
            prop_assert_eq!(costs(&p, radius_m, q, &full), (0.0, 0.0));
        }
    }

    /// The same for the braking checks after a trajectory stopped at the goal early: whoever
    /// they leave out would have cost nothing, and whoever they keep is read as sampling that
    /// person at that time alone reads them, bit for bit.
    #[test]
    fn a_person_left_out_after_a_stop_at_the_goal_costs_nothing(
        person in (-6.0..6.0f64, -6.0..6.0f64, -1.5..1.5f64, -1.5..1.5f64, 0.0..1.5f64),
        robot in (0.0..std::f64::consts::TAU, 0.0..1.0f64),
        steps in 2usize..40,
        simulated_frac in 0.0..1.0f64,
        k_frac in 0.0..1.0f64,
        reach_mps in 0.0..1.5f64,
    ) {
        let p = DwaParams::default();
        let forecast = walking(person);
        let radius_m = 0.3;
        let mut samples = PeopleSamples::default();
        samples.begin_tick(Vec2::ZERO, 0.0, reach_mps);
        let simulated = 1 + ((steps - 2) as f64 * simulated_frac) as usize;
        // A grid first, as the scoring makes one before any stop: the stop's times follow it.
        samples.grid(&p, &forecast, &[0], radius_m, steps);
        let stop = samples.after_stop(&p, &forecast, &[0], radius_m, steps, simulated);
        let dt = p.sim_time / steps as f64;
        let (end_time, extra, n) = braking_times(&p, simulated, dt);
        prop_assume!(n > 0);
        let k = 1 + ((n - 1) as f64 * k_frac) as usize;
        let t = end_time + k as f64 * extra / n as f64;
        let (angle, fraction) = robot;
        let q = Vec2::new(angle.cos(), angle.sin()) * (reach_mps * t * fraction);
        let full = sample(&p, &forecast, 0, radius_m, &forecast.instant(0.0, t));
        let at = samples.at_stop(stop, k);
        prop_assert_eq!(at.discount.to_bits(), (-t / p.ped_time_constant_s).exp().to_bits());
        match at.people.first() {
            Some(kept) => {
                prop_assert_eq!(kept.at.position.x.to_bits(), full.at.position.x.to_bits());
                prop_assert_eq!(kept.at.position.y.to_bits(), full.at.position.y.to_bits());
                prop_assert_eq!(kept.at.sigma_m.to_bits(), full.at.sigma_m.to_bits());
            }
            None => prop_assert_eq!(costs(&p, radius_m, q, &full), (0.0, 0.0)),
        }
    }
}
