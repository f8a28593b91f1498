//! teb's feasibility check, continuous in time: when a band's beginning first puts the robot's
//! disc on an obstacle or on a forecast person at the band's own time — the person's disc
//! widened by `sigma_scale` forecast σ, so that a robot does not wait where a person who is
//! forecast to pass beside it may well walk.

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::Forecast;

use crate::band::Band;

/// What [`first_collision_s`] checks against.
pub struct Feasibility<'a> {
    /// How much of the band is checked, s.
    pub lookahead_s: f64,
    /// The robot's radius, m.
    pub radius_m: f64,
    /// Static clearance.
    pub field: &'a DistanceField,
    /// People.
    pub forecast: &'a Forecast,
    /// The robot state's time, s: the band's times count from it.
    pub now_s: f64,
    /// A person's disc grows by this many σ of their forecast.
    pub sigma_scale: f64,
}

/// When, within the first `lookahead_s` of `band` (sampled every 5 cm and every 50 ms), the
/// robot's disc first touches an obstacle or a forecast person; `None` when it never does.
pub fn first_collision_s(band: &Band, check: &Feasibility<'_>) -> Option<f64> {
    let Feasibility { lookahead_s, radius_m, field, forecast, now_s, sigma_scale } = *check;
    let mut t0_s = 0.0;
    for (k, &dt_s) in band.dts.iter().enumerate() {
        if t0_s >= lookahead_s {
            break;
        }
        let (a, b) = (band.poses[k].position, band.poses[k + 1].position);
        let samples = ((a.distance(b) / 0.05).max(dt_s / 0.05).ceil() as usize).clamp(1, 1000);
        for i in 1..=samples {
            let f = i as f64 / samples as f64;
            let (p, t_s) = (a.lerp(b, f), t0_s + f * dt_s);
            if t_s > lookahead_s + 1e-9 {
                return None;
            }
            let hits_person = forecast.as_slice().iter().enumerate().any(|(j, q)| {
                let f = forecast.at_time(j, now_s, t_s);
                p.distance(f.position) < radius_m + q.radius_m + sigma_scale * f.sigma_m
            });
            if field.distance_m(p) < radius_m || hits_person {
                return Some(t_s);
            }
        }
        t0_s += dt_s;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::{ForecastPoint, Pose2, Vec2};

    /// A person walking from `start` along −x at 1 m/s (0.4 s steps), σ fixed at `sigma_m`.
    fn walking_left(start: Vec2, sigma_m: f64) -> Forecast {
        let mut forecast = Forecast::EMPTY;
        forecast.dt_s = 0.4;
        let a = forecast.push_agent(1, start, 0.3).unwrap();
        for k in 1..=12 {
            a.push(ForecastPoint { position: start - Vec2::new(0.4 * k as f64, 0.0), sigma_m }).unwrap();
        }
        forecast
    }

    /// A 0.3 m robot standing at the origin for 4 s.
    fn standing_robot() -> Band {
        Band { poses: vec![Pose2::new(0.0, 0.0, 0.0); 2], dts: vec![4.0] }
    }

    /// The check over 4 s, people's discs not widened.
    fn four_seconds_of<'a>(field: &'a DistanceField, forecast: &'a Forecast) -> Feasibility<'a> {
        Feasibility { lookahead_s: 4.0, radius_m: 0.3, field, forecast, now_s: 0.0, sigma_scale: 0.0 }
    }

    #[test]
    fn a_person_walking_into_a_standing_robot_is_found_at_the_time_of_contact() {
        // From 3 m away at 1 m/s: touches the 0.6 m of radii after 2.4 s.
        let forecast = walking_left(Vec2::new(3.0, 0.0), 0.0);
        let (standing, field) = (standing_robot(), DistanceField::default());
        let mut check = four_seconds_of(&field, &forecast);
        let t = first_collision_s(&standing, &check).expect("a collision");
        assert!((t - 2.4).abs() <= 0.05 + 1e-9, "{t}");
        check.lookahead_s = 2.0;
        assert_eq!(first_collision_s(&standing, &check), None);
    }

    #[test]
    fn an_uncertain_forecast_widens_the_person() {
        // Forecast to pass 0.8 m beside the robot (0.2 m clear), σ 0.5 m.
        let forecast = walking_left(Vec2::new(3.0, 0.8), 0.5);
        let (standing, field) = (standing_robot(), DistanceField::default());
        let mut check = four_seconds_of(&field, &forecast);
        assert_eq!(first_collision_s(&standing, &check), None);
        check.sigma_scale = 1.0;
        assert!(first_collision_s(&standing, &check).is_some());
    }
}
