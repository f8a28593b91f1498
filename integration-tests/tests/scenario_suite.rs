//! Every shipped scenario loads, samples its randomness from the seed (different seeds give
//! different episodes, within the documented counts), and runs.

mod common;

use common::config;
use socnav_sim::World;

#[test]
fn every_suite_scenario_loads_and_is_randomised_by_seed() {
    let suite = socnav_cli::eval::Suite::load(&config("suites/francis2023.toml")).unwrap();
    assert!(suite.scenarios.len() >= 12);
    for (s, _) in &suite.scenarios {
        let a = World::new(s, 1).unwrap();
        let b = World::new(s, 2).unwrap();
        let starts = |w: &World| w.crowd.pedestrians.iter().map(|p| p.route[0]).collect::<Vec<_>>();
        assert!(
            starts(&a) != starts(&b) || a.robot.pose != b.robot.pose,
            "{} ignores its seed",
            s.scenario.name
        );
        assert!(!a.crowd.pedestrians.is_empty(), "{}", s.scenario.name);
    }
}

#[test]
fn generated_counts_stay_in_their_documented_ranges() {
    let dense = socnav_sim::Scenario::load(&config("scenarios/dense_crowd.toml")).unwrap();
    let group = socnav_sim::Scenario::load(&config("scenarios/walking_group.toml")).unwrap();
    let mut dense_counts = std::collections::BTreeSet::new();
    let mut group_counts = std::collections::BTreeSet::new();
    for seed in 1..=12 {
        let n = World::new(&dense, seed).unwrap().crowd.pedestrians.len();
        assert!((20..=26).contains(&n), "{n}");
        dense_counts.insert(n);
        let g = World::new(&group, seed).unwrap();
        let n = g.crowd.pedestrians.len();
        assert!((3..=4).contains(&n));
        group_counts.insert(n);
        // Members walk abreast, 0.8 m apart, at one speed.
        let p = &g.crowd.pedestrians;
        assert!((p[0].route[0].distance(p[1].route[0]) - 0.8).abs() < 1e-9);
        assert!(p.iter().all(|m| m.preferred_speed_mps == p[0].preferred_speed_mps));
    }
    assert!(dense_counts.len() > 1 && group_counts.len() == 2, "counts are drawn per seed");
}
