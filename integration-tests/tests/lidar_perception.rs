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
    let s = socnav_cli::perception_eval::evaluate(&scenario, None, 0.0, None, &[1, 2], 0.5).unwrap();
    assert!(s.precision > 0.95 && s.recall > 0.9 && s.mota > 0.9, "{s:?}");
    assert!(s.position_rmse_m < 0.15 && s.velocity_rmse_mps < 0.3, "{s:?}");
    assert!(s.id_switches <= 2, "{s:?}");
    // Noise costs some accuracy but the tracker holds.
    let noisy = socnav_cli::perception_eval::evaluate(&scenario, None, 0.03, None, &[1, 2], 0.5).unwrap();
    assert!(noisy.mota > 0.8, "{noisy:?}");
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
