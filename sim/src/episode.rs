//! Runs one episode: a pipeline [`Executor`] driving the robot of an [`EpisodeStepper`] until
//! the goal is reached or time runs out, recording every step.
//!
//! The pipeline ticks every `round(period / dt)` simulation steps (at least every step); a
//! stage fault stops the robot for that tick and is recorded, the episode goes on. It ends at
//! the goal, at the time limit, or — with `[scoring] terminate_on_collision` — at the first
//! collision.

use socnav_core::executor::{Controller, StageTiming};
use socnav_core::{Executor, Observation, VelocityCmd};

use crate::metrics::EpisodeMetrics;
use crate::recording::Recording;
use crate::scenario::Scenario;
use crate::stage_frame::StageFrame;
use crate::stepper::EpisodeStepper;
use crate::world::SpawnError;

/// What to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct EpisodeOptions {
    /// Seed of the episode's randomisation.
    pub seed: u64,
}

/// How much of each tick a recording keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RecordDetail {
    /// The motion: robot, people, command, faults (what the metrics need).
    #[default]
    Motion,
    /// The motion and, at every tick, the stages' outputs (forecast and plan where the
    /// controller holds them, and the scan): what `--record` writes for a viewer.
    Stages,
}

/// A stage fault during the episode.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultRecord {
    /// When, s.
    pub t_s: f64,
    /// What the executor reported.
    pub message: String,
}

/// Everything one episode produced.
#[derive(Clone, Debug)]
pub struct EpisodeOutcome {
    /// The recording.
    pub recording: Recording,
    /// Its metrics.
    pub metrics: EpisodeMetrics,
    /// Stage faults, in order.
    pub faults: Vec<FaultRecord>,
    /// Per-stage timing, in `StageKind::ALL` order.
    pub timings: [StageTiming; 4],
    /// Pipeline ticks run.
    pub ticks: u64,
}

/// Simulation steps per pipeline tick, refusing a rate that does not fit the scenario: faster
/// than its step (the stages would assume a shorter period than they get), a period that is
/// not a whole number of steps, or one longer than the episode (one tick, then the robot
/// coasts).
pub fn steps_per_tick(rate_hz: f64, scenario: &Scenario) -> Result<usize, SpawnError> {
    let dt_s = scenario.scenario.dt_s;
    let steps = (1.0 / rate_hz) / dt_s;
    let whole = steps.round();
    let problem = if whole < 1.0 {
        Some(format!("ticks faster than the simulator steps; use at most {} Hz", 1.0 / dt_s))
    } else if (steps - whole).abs() > 1e-6 * whole {
        Some(format!("its period {} s is not a whole number of steps", 1.0 / rate_hz))
    } else if whole * dt_s > scenario.scenario.duration_s {
        Some(format!(
            "its period {} s is longer than the episode ({} s)",
            1.0 / rate_hz,
            scenario.scenario.duration_s
        ))
    } else {
        None
    };
    match problem {
        Some(problem) => {
            Err(SpawnError::PipelineRate { scenario: scenario.scenario.name.clone(), dt_s, rate_hz, problem })
        }
        None => Ok(whole as usize),
    }
}

/// Runs one episode of `scenario` with `executor`.
pub fn run_episode(
    scenario: &Scenario,
    executor: &mut Executor,
    options: EpisodeOptions,
) -> Result<EpisodeOutcome, SpawnError> {
    run_episode_with(scenario, executor, options)
}

/// Runs one episode of `scenario` with any [`Controller`].
pub fn run_episode_with(
    scenario: &Scenario,
    executor: &mut impl Controller,
    options: EpisodeOptions,
) -> Result<EpisodeOutcome, SpawnError> {
    run_episode_recorded(scenario, executor, options, RecordDetail::Motion)
}

/// [`run_episode_with`], keeping `detail` in the recording.
pub fn run_episode_recorded(
    scenario: &Scenario,
    executor: &mut impl Controller,
    options: EpisodeOptions,
    detail: RecordDetail,
) -> Result<EpisodeOutcome, SpawnError> {
    let every = steps_per_tick(executor.info().rate_hz, scenario)?;
    let mut stepper = EpisodeStepper::new(scenario, options.seed, &executor.info().name)?;
    executor.reset();
    let mut faults = Vec::new();
    let mut obs = Box::<Observation>::default();
    let mut cmd = VelocityCmd::ZERO;
    let mut ticks = 0;
    let terminate_on_collision = scenario.scoring.terminate_on_collision;
    // The lidar's ray casting only for a pipeline that reads the scan (nothing else depends on
    // it: the scan's noise has a stream of its own).
    let sensors = crate::world::Sensors { scan: executor.reads_scan(), image: true };
    for step in 0..stepper.max_steps() {
        let mut fault = None;
        if step % every == 0 {
            stepper.observe_selected(&mut obs, sensors);
            let report = executor.tick_in_simulation(&obs, stepper.world());
            ticks += 1;
            if detail == RecordDetail::Stages {
                let mut stages = None;
                executor.read_outputs(&mut |forecast, plan| {
                    stages = Some(StageFrame::capture(Some((forecast, plan)), Some(&obs.scan)));
                });
                stepper.attach_stages(stages.unwrap_or_else(|| StageFrame::capture(None, Some(&obs.scan))));
            }
            cmd = report.cmd;
            if let Some(f) = report.fault {
                let message = f.to_string();
                faults.push(FaultRecord { t_s: stepper.world().time_s, message: message.clone() });
                fault = Some(message);
            }
        }
        let report = stepper.step(&cmd, fault);
        if report.at_goal || (terminate_on_collision && stepper.in_contact()) {
            break;
        }
    }
    let recording = stepper.into_recording();
    let metrics = EpisodeMetrics::compute(&recording);
    Ok(EpisodeOutcome { recording, metrics, faults, timings: executor.timings(), ticks })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        let text = "[scenario]\nname = \"t\"\nduration_s = 10.0\ndt_s = 0.1\n\n[robot]\nstart = [0.0, 0.0]\ngoal = [5.0, 0.0]\n\n[pedestrians]\nmodel = \"sfm\"\n";
        Scenario::parse(std::path::Path::new("t.toml"), text).unwrap()
    }

    /// Drives straight ahead at 1 m/s.
    struct Straight(socnav_core::config::PipelineInfo);

    impl Controller for Straight {
        fn info(&self) -> &socnav_core::config::PipelineInfo {
            &self.0
        }
        fn reset(&mut self) {}
        fn tick(&mut self, _obs: &Observation) -> socnav_core::executor::TickReport {
            socnav_core::executor::TickReport { cmd: VelocityCmd::unicycle(1.0, 0.0), fault: None }
        }
    }

    #[test]
    fn terminate_on_collision_ends_the_episode_at_the_first_contact() {
        // A person stands on the robot's line, 3 m ahead: contact after about 2.4 s.
        let text = |scoring: &str| {
            format!(
                "[scenario]\nname = \"t\"\nduration_s = 10.0\ndt_s = 0.1\n\n[robot]\nstart = [0.0, 0.0]\ngoal = [8.0, 0.0]\n\
                 max_accel_mps2 = 100.0\n\n[pedestrians]\nmodel = \"sfm\"\n\n[[pedestrians.agent]]\nstart = [3.0, 0.0]\ngoal = [3.0, 0.0]\n\n{scoring}"
            )
        };
        let run = |scoring: &str| {
            let s = Scenario::parse(std::path::Path::new("t.toml"), &text(scoring)).unwrap();
            let mut c =
                Straight(socnav_core::config::PipelineInfo { name: "straight".into(), rate_hz: 10.0 });
            run_episode_with(&s, &mut c, EpisodeOptions { seed: 1 }).unwrap()
        };
        let goes_on = run("");
        assert!(goes_on.metrics.human_collisions >= 1);
        assert!(goes_on.recording.frames.len() > 40, "{}", goes_on.recording.frames.len());
        let ends = run("[scoring]\ncollision = \"swept\"\nterminate_on_collision = true\n");
        assert_eq!(ends.metrics.human_collisions, 1);
        assert!(!ends.metrics.success && !ends.metrics.timeout, "ended by the collision, not by time");
        let last = ends.recording.frames.last().unwrap();
        assert!((2.0..3.0).contains(&last.t_s), "ended at {} s", last.t_s);
        assert_eq!(ends.recording.header.scoring.collision, crate::scoring::CollisionCheck::Swept);
        // Its recording, ended by the collision, reads back (it is not a truncated file).
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("terminated.jsonl");
        ends.recording.write_jsonl(&file).unwrap();
        let back = crate::Recording::read_jsonl(&file).unwrap();
        assert_eq!(back.frames.len(), ends.recording.frames.len());
    }

    #[test]
    fn a_pipeline_rate_that_does_not_fit_the_scenario_is_refused() {
        let s = scenario();
        assert_eq!(steps_per_tick(10.0, &s).unwrap(), 1);
        assert_eq!(steps_per_tick(5.0, &s).unwrap(), 2);
        for (rate_hz, words) in [
            (1000.0, "faster than the simulator steps"),
            (4.0, "not a whole number of steps"),
            (0.01, "longer than the episode"),
        ] {
            let err = steps_per_tick(rate_hz, &s).unwrap_err().to_string();
            assert!(err.contains(words), "{rate_hz}: {err}");
        }
    }
}
