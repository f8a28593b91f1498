//! The default pipeline on the shipped scenarios: it reaches the goal without collision.

mod common;

use common::config;

#[test]
fn circle_crossing_ten_fixed_seeds_succeed_without_collision() {
    let pipeline = config("pipelines/default.toml");
    let scenario = config("scenarios/circle_crossing.toml");
    for seed in 1..=10 {
        let o = socnav_cli::run_files(&pipeline, &scenario, seed).unwrap();
        let m = &o.metrics;
        assert!(m.success, "seed {seed}: {m:?}");
        assert_eq!(m.collisions, 0, "seed {seed}: {m:?}");
        assert!(o.faults.is_empty(), "seed {seed}: {:?}", o.faults);
        // A robot at ≤ 1 m/s cannot beat the straight 8 m line, and did not dawdle.
        let t = m.time_to_goal_s.unwrap();
        assert!(t > 7.5 && t < 25.0, "seed {seed}: {t}");
        assert!(m.path_length_m >= 7.4, "seed {seed}: {}", m.path_length_m);
        assert!(m.min_ped_dist_m.unwrap() > 0.0, "seed {seed}");
    }
}

#[test]
fn every_shipped_scenario_is_solved_on_seed_one() {
    let pipeline = config("pipelines/default.toml");
    for name in ["circle_crossing", "frontal_approach", "crossing", "doorway"] {
        let o = socnav_cli::run_files(&pipeline, &config(&format!("scenarios/{name}.toml")), 1).unwrap();
        assert!(o.metrics.success, "{name}: {:?}", o.metrics);
    }
}

#[test]
fn embedded_default_matches_the_files() {
    let from_files = socnav_cli::run_files(
        &config("pipelines/default.toml"),
        &config("scenarios/circle_crossing.toml"),
        3,
    )
    .unwrap();
    let embedded = socnav_cli::run_default(3).unwrap();
    assert!(
        from_files.recording.frames == embedded.recording.frames,
        "embedded configs drifted from configs/"
    );
}

#[test]
fn the_doorway_jamb_dwa_once_slid_into_is_cleared() {
    // Beside the door DWA reads 0.25 m of clearance on its 0.1 m cells where the wall is
    // 0.30 m away, so it takes itself for inside the wall, where a trajectory need only not get
    // deeper; read per cell, it slid into the jamb's corner through cells that all read the
    // same (0.9 cm deep at 0.6 m/s). It reads "deeper" on the interpolated field now.
    let o = socnav_cli::run_files(&config("pipelines/default.toml"), &config("scenarios/doorway.toml"), 65)
        .unwrap();
    assert_eq!(o.metrics.obstacle_collisions, 0, "{:?}", o.metrics);
    assert!(o.metrics.success, "{:?}", o.metrics);
}
