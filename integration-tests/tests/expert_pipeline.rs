//! `configs/pipelines/expert.toml` (the privileged expert and its plan tracker): in-process it
//! gets through the scenarios the goal planner cannot (the narrow hallway, the walking group)
//! and deviates earlier than the goal planner in a frontal approach; without privileged access
//! it refuses clearly instead of planning blind, and it never changes the world it copies.

mod common;

use common::config;
use socnav_core::{Executor, Observation, PipelineConfig};
use socnav_sim::episode::{run_episode, EpisodeOptions};
use socnav_sim::metrics::SocialMetrics;
use socnav_sim::{Scenario, World};

fn run(pipeline: &str, scenario: &str, seed: u64) -> socnav_sim::EpisodeOutcome {
    socnav_cli::run_files(&config(pipeline), &config(scenario), seed).unwrap()
}

#[test]
fn the_expert_passes_where_the_goal_planner_times_out() {
    for scenario in ["scenarios/narrow_hallway.toml", "scenarios/walking_group.toml"] {
        let goal = run("pipelines/default.toml", scenario, 1);
        let expert = run("pipelines/expert.toml", scenario, 1);
        assert!(!goal.metrics.success, "{scenario}: the goal planner now succeeds; pick a harder case");
        let m = &expert.metrics;
        assert!(
            m.success && m.collisions == 0 && expert.faults.is_empty(),
            "{scenario}: {m:?} {:?}",
            expert.faults
        );
    }
}

#[test]
fn the_expert_moves_aside_earlier_than_the_goal_planner() {
    let scenario = "scenarios/frontal_approach.toml";
    let goal = SocialMetrics::compute(&run("pipelines/default.toml", scenario, 2).recording);
    let expert = SocialMetrics::compute(&run("pipelines/expert.toml", scenario, 2).recording);
    assert_eq!((expert.success, expert.human_collision), (1.0, 0.0), "{expert:?}");
    assert!(expert.early_deviation_m > goal.early_deviation_m, "expert {expert:?}\ngoal {goal:?}");
}

#[test]
fn without_privileged_access_the_expert_faults_with_a_clear_message() {
    let cfg = PipelineConfig::load(&config("pipelines/expert.toml")).unwrap();
    let mut exec = Executor::from_config(&cfg, &socnav_cli::builtin_registry()).unwrap();
    let scenario = Scenario::load(&config("scenarios/frontal_approach.toml")).unwrap();
    let mut world = World::new(&scenario, 1).unwrap();
    let mut obs = Box::<Observation>::default();
    world.observe(&mut obs);
    // A plain tick is what a stage process or a robot gives: no simulation.
    let report = exec.tick(&obs);
    let fault = report.fault.expect("the expert must refuse to plan without the simulator");
    assert!(fault.to_string().contains("needs privileged simulator access"), "{fault}");
    assert_eq!(report.cmd, socnav_core::VelocityCmd::ZERO);
}

#[test]
fn an_expert_episode_is_deterministic() {
    let cfg = PipelineConfig::load(&config("pipelines/expert.toml")).unwrap();
    let scenario = Scenario::load(&config("scenarios/crossing.toml")).unwrap();
    let mut exec = Executor::from_config(&cfg, &socnav_cli::builtin_registry()).unwrap();
    let a = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 4 }).unwrap();
    let b = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 4 }).unwrap();
    assert_eq!(a.recording.frames, b.recording.frames);
}
