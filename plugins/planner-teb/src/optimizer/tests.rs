//! The pedestrian term's shortcuts (the forecast's box, the squared distance) against the full
//! residual, bit for bit.

use proptest::prelude::*;
use socnav_algorithms::distance_field::DistanceField;
use socnav_core::{Forecast, ForecastPoint, Pose2, Vec2};

use super::test_scenes::{forecast, wobbly_band, Fixture};
use super::{closest_apart, ForecastBox, Scene, Term};
use crate::band::Band;
use crate::params::TebParams;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// Far people, near ones and ones within a hair of the hinge's reach (the robot's path
    /// drawn through points at the reach's distance), with and without the forecast's box: the
    /// residual is the one the closest approach's length gives.
    #[test]
    fn the_pedestrian_terms_shortcut_is_the_full_residual_bit_for_bit(
        a0 in (-3.0f64..3.0, -3.0f64..3.0),
        heading in -3.2f64..3.2,
        length in 0.0f64..1.0,
        person in (-3.0f64..3.0, -3.0f64..3.0),
        velocity in (-1.5f64..1.5, -1.5f64..1.5),
        dt in 0.02f64..1.0,
        dist in 0.0f64..1.5,
        hair in -1e-9f64..1e-9,
        on_the_edge in any::<bool>(),
        with_box in any::<bool>(),
    ) {
        let p = TebParams { dynamic_obstacle_dist: dist, ..TebParams::default() };
        let (radius_m, person_radius_m) = (0.3, 0.3);
        let reach = dist + radius_m + person_radius_m;
        let start = Vec2::new(a0.0, a0.1);
        let q = Vec2::new(person.0, person.1);
        // On the edge: the person stands still exactly `reach` (give or take a hair) from the
        // robot's start, off to the side it leaves from.
        let (q, velocity) = if on_the_edge {
            (start + Vec2::from_angle(heading + std::f64::consts::FRAC_PI_2) * (reach * (1.0 + hair)), Vec2::ZERO)
        } else {
            (q, Vec2::new(velocity.0, velocity.1))
        };
        let mut forecast = Forecast { time_s: 0.0, dt_s: 0.4, ..Forecast::EMPTY };
        let agent = forecast.push_agent(0, q, person_radius_m).unwrap();
        for k in 1..=12 {
            agent.push(ForecastPoint { position: q + velocity * (0.4 * k as f64), sigma_m: 0.0 }).unwrap();
        }
        let end = start + Vec2::from_angle(heading) * length;
        let band = Band { poses: vec![Pose2::new(start.x, start.y, heading), Pose2::new(end.x, end.y, heading)], dts: vec![dt] };
        let field = DistanceField::default();
        let boxes = if with_box { vec![ForecastBox::of(&forecast.agents[0])] } else { Vec::new() };
        let scene = Scene {
            p: &p,
            field: &field,
            forecast: &forecast,
            now_s: 0.0,
            relevant: &[0],
            boxes: &boxes,
            radius_m,
            start_velocity: (0.0, 0.0),
            via: &[],
            holonomic: false,
        };
        let mut r = [f64::NAN; 2];
        scene.eval(&Term::Pedestrian(0, 0, None), &band, &mut r);
        let q0 = forecast.at_time(0, 0.0, 0.0).position;
        let q1 = forecast.at_time(0, 0.0, dt).position;
        let gap = closest_apart(start, end, q0, q1).1.norm() - radius_m - person_radius_m;
        let full = p.weight_dynamic_obstacle.sqrt() * (dist - gap).max(0.0);
        prop_assert_eq!(r[0].to_bits(), full.to_bits(), "{} against {}", r[0], full);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    /// The cost with the far people's terms left out ([`Scene::far_people`]) is the sum over
    /// every term, bit for bit, for people near, far and at the edge of the band's reach.
    #[test]
    fn leaving_out_the_far_peoples_terms_changes_no_bit_of_the_cost(
        wobble in proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3, -1.0f64..1.0, 0.05f64..0.8), 3..20),
        people in proptest::collection::vec(((-6.0f64..10.0, -6.0f64..6.0), (-1.2f64..1.2, -1.2f64..1.2)), 1..6),
        dist in 0.0f64..1.5,
    ) {
        let n = wobble.len();
        let band = wobbly_band(&wobble);
        let p = TebParams { dynamic_obstacle_dist: dist, ..TebParams::default() };
        let fixture = Fixture::new(p, DistanceField::default(), forecast(&people, 0.1), n);
        let scene = fixture.scene((0.0, 0.0), false);
        let mut list = super::TermList::default();
        scene.terms(&band, &mut list);
        let mut r = [0.0; 2];
        let every_term: f64 = list
            .terms
            .iter()
            .map(|(t, _)| {
                let m = scene.eval(t, &band, &mut r);
                r[..m].iter().map(|x| x * x).sum::<f64>()
            })
            .sum();
        let cost = scene.cost_of(&list.terms, &band, &mut super::Scratch::default());
        prop_assert_eq!(cost.to_bits(), every_term.to_bits(), "{} against {}", cost, every_term);
    }
}
