//! `configs/pipelines/teb.toml` (the default pipeline with the Timed Elastic Band instead of
//! DWA) on the shipped scenarios its 10 Hz can tick (CrowdNav's circle crossing steps at 4 Hz),
//! the simulated crowds (not the replayed people of `replay_*.toml`):
//! on seed 1 it reaches the goal without collision wherever DWA does.

mod common;

use common::config;
use rayon::prelude::*;

#[test]
fn teb_solves_seed_one_of_every_scenario_dwa_solves() {
    let mut scenarios: Vec<_> = std::fs::read_dir(config("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| {
            let s = socnav_sim::Scenario::load(p).unwrap();
            // Replayed people (replay_*.toml) walk into a robot that waits, whatever plans it.
            socnav_sim::episode::steps_per_tick(10.0, &s).is_ok() && s.pedestrians.replay.is_none()
        })
        .collect();
    scenarios.sort();
    assert!(scenarios.len() >= 10, "{scenarios:?}");
    let failures: Vec<String> = scenarios
        .par_iter()
        .filter_map(|scenario| {
            let dwa = socnav_cli::run_files(&config("pipelines/default.toml"), scenario, 1).unwrap();
            if !dwa.metrics.success {
                return None;
            }
            let teb = socnav_cli::run_files(&config("pipelines/teb.toml"), scenario, 1).unwrap();
            let m = &teb.metrics;
            let ok = m.success && m.collisions == 0 && teb.faults.is_empty();
            (!ok).then(|| format!("{}: {m:?} {:?}", scenario.display(), teb.faults))
        })
        .collect();
    assert!(failures.is_empty(), "teb failed where dwa succeeds:\n{}", failures.join("\n"));
}

#[test]
fn teb_on_circle_crossing_seed_one_reaches_the_goal_without_collision() {
    let o =
        socnav_cli::run_files(&config("pipelines/teb.toml"), &config("scenarios/circle_crossing.toml"), 1)
            .unwrap();
    let m = &o.metrics;
    assert!(m.success && m.collisions == 0, "{m:?}");
    assert!(m.min_ped_dist_m.unwrap() > 0.0, "{m:?}");
    // Not by creeping: within twice the 8 m straight line at full speed.
    assert!(m.time_to_goal_s.unwrap() < 16.0, "{m:?}");
}
