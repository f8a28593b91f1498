//! The lidar perception end to end: the robot navigates on tracks from the scan alone, the
//! tracking scores are high where people are visible, and bad beams never fault the stage.

mod common;

use common::config;
use socnav_core::{Executor, PipelineConfig};
use socnav_sim::episode::{run_episode, EpisodeOptions};

#[test]
fn lidar_pipeline_reaches_the_goal_on_the_crossing() {
    let o = socnav_cli::run_files(&config("pipelines/lidar_dwa.toml"), &config("scenarios/crossing.toml"), 1)
        .unwrap();
    assert!(o.metrics.success, "{:?}", o.metrics);
    assert!(o.faults.is_empty(), "{:?}", o.faults);
}

#[test]
fn tracking_scores_on_the_crossing() {
    let scenario = socnav_sim::Scenario::load(&config("scenarios/crossing.toml")).unwrap();
    let s = socnav_cli::perception_eval::evaluate(None, &scenario, None, 0.0, None, &[1, 2], 0.5).unwrap();
    assert!(s.precision > 0.95 && s.recall > 0.9 && s.mota > 0.9, "{s:?}");
    assert!(s.position_rmse_m < 0.15 && s.velocity_rmse_mps < 0.3, "{s:?}");
    assert!(s.id_switches <= 2, "{s:?}");
    // Noise costs some accuracy but the tracker holds.
    let noisy =
        socnav_cli::perception_eval::evaluate(None, &scenario, None, 0.03, None, &[1, 2], 0.5).unwrap();
    assert!(noisy.mota > 0.8, "{noisy:?}");
}

#[test]
fn people_walking_abreast_are_each_tracked_from_afar() {
    // Four people 0.8 m apart walking towards the robot from 12 m: each one a track for
    // nearly the whole episode (it was 0.23 of the time when the gaps between them, seen
    // through by the beams, did not split the segment).
    let scenario = socnav_sim::Scenario::load(&config("scenarios/walking_group.toml")).unwrap();
    let s = socnav_cli::perception_eval::evaluate(None, &scenario, None, 0.0, None, &[1, 2], 0.5).unwrap();
    assert!(s.recall > 0.95 && s.precision > 0.95, "{s:?}");
    assert!(s.fragmentations <= 2 && s.id_switches <= 2, "{s:?}");
}

#[test]
fn twenty_people_crossing_visible_ones_are_found_and_occluded_ones_coast() {
    let scenario = socnav_sim::Scenario::load(&config("scenarios/circle_crossing.toml")).unwrap();
    let s =
        socnav_cli::perception_eval::evaluate(None, &scenario, Some(20), 0.03, None, &[1, 2], 0.5).unwrap();
    assert_eq!(s.people, 20);
    assert_eq!(s.visible_people_ticks + s.occluded_people_ticks, s.people_ticks);
    assert!(s.occluded_people_ticks > 0, "a crowd hides some of itself: {s:?}");
    assert!(s.recall_visible >= 0.9, "{s:?}");
    assert!(s.recall_occluded > 0.25, "tracks coast behind others: {s:?}");
    assert!(s.mean_track_length_s > 3.0, "{s:?}");
}

#[test]
fn teb_escaping_a_late_seen_person_never_drives_into_a_wall() {
    // Blind corner, seed 61: the person is seen 1.4 m away round the corner; TEB's escape
    // took the band that met the forecast person latest — one that ran into the wall.
    let o = socnav_cli::run_files(
        &config("pipelines/lidar_teb.toml"),
        &config("scenarios/blind_corner.toml"),
        61,
    )
    .unwrap();
    assert_eq!(o.metrics.obstacle_collisions, 0, "{:?}", o.metrics);
}

#[test]
fn nan_inf_and_dropped_beams_never_fault_the_stage() {
    let mut scenario = socnav_sim::Scenario::load(&config("scenarios/doorway.toml")).unwrap();
    scenario.lidar.noise_std_m = 0.02;
    scenario.lidar.dropout_probability = 0.3;
    let cfg = PipelineConfig::load(&config("pipelines/lidar_dwa.toml")).unwrap();
    let mut exec = Executor::from_config(&cfg, &socnav_cli::builtin_registry()).unwrap();
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 2 }).unwrap();
    assert!(o.faults.is_empty(), "{:?}", o.faults.first());
    assert!(o.recording.frames.iter().all(|f| f.robot.x.is_finite()));
}

#[test]
fn perception_eval_scores_any_perception_stage_through_the_registry() {
    // Ground truth as the stage under test: every person within range is found, occluded or
    // not, and where they are exactly — what the lidar is measured against.
    let scenario = socnav_sim::Scenario::load(&config("scenarios/circle_crossing.toml")).unwrap();
    let cfg = PipelineConfig::load(&config("pipelines/default.toml")).unwrap();
    assert_eq!(cfg.perception.plugin(), "groundtruth");
    let s = socnav_cli::perception_eval::evaluate(
        Some(&cfg.perception),
        &scenario,
        Some(20),
        0.03,
        None,
        &[1],
        0.5,
    )
    .unwrap();
    assert!(s.recall_visible > 0.999 && s.recall_occluded > 0.999, "{s:?}");
    assert!(s.position_rmse_m < 1e-9, "{s:?}");
    // The lidar on the same episodes is not perfect, so the two really are different stages.
    let lidar =
        socnav_cli::perception_eval::evaluate(None, &scenario, Some(20), 0.03, None, &[1], 0.5).unwrap();
    assert!(lidar.recall_occluded < s.recall_occluded, "{lidar:?}");
}
