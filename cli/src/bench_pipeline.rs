//! `socnav bench PIPELINE`: per-stage and whole-tick latency (p50 / p99 / max) of any pipeline
//! at several crowd sizes, interleaved with the default pipeline in the same run, so that the
//! ratio between the two means something on a noisy machine. Figures, not assertions.
//!
//! Each case is the default circle crossing with `n` people (as [`crate::bench`]). The two
//! pipelines take turns in blocks of [`BLOCK_TICKS`] ticks, each in its own world, episodes
//! restarting with the next seed, until each has timed `ticks` ticks. Stages that use the
//! simulator's privileged access (the expert) get it, as in `socnav eval`.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::executor::Controller;
use socnav_core::{Executor, Observation, PipelineConfig, StageKind, VelocityCmd};
use socnav_sim::episode::steps_per_tick;
use socnav_sim::{Scenario, World};

use crate::bench::{circle_crossing_with, percentile};
use crate::{builtin_registry, RunError, DEFAULT_PIPELINE_TOML, DEFAULT_SCENARIO_TOML};

/// Ticks one pipeline runs before the other takes its turn.
pub const BLOCK_TICKS: usize = 50;

/// One pipeline's figures for one stage (or the whole tick) at one crowd size.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StageLatencyRow {
    /// The pipeline's name.
    pub pipeline: String,
    /// People in the scene.
    pub pedestrians: usize,
    /// `perception`, `forecaster`, `social`, `kinematic`, or `tick` (all four and the executor).
    pub stage: String,
    /// Ticks timed.
    pub ticks: usize,
    /// Median, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// Longest, µs.
    pub max_us: f64,
    /// Ticks the executor reported a fault on (the robot stopped).
    pub faults: usize,
}

/// One pipeline driving its own world, timed tick by tick.
struct Timed {
    name: String,
    exec: Executor,
    scenario: Scenario,
    every: usize,
    world: World,
    seed: u64,
    step: usize,
    cmd: VelocityCmd,
    obs: Box<Observation>,
    /// Per tick: the four stages, then the whole tick, µs.
    samples: [Vec<f64>; 5],
    faults: usize,
}

impl Timed {
    fn new(cfg: &PipelineConfig, scenario: &Scenario) -> Result<Self, RunError> {
        let mut exec = Executor::from_config(cfg, &builtin_registry())?;
        exec.reset();
        Ok(Self {
            name: cfg.pipeline.name.clone(),
            exec,
            every: steps_per_tick(cfg.pipeline.rate_hz, scenario)?,
            world: World::new(scenario, 0)?,
            scenario: scenario.clone(),
            seed: 0,
            step: 0,
            cmd: VelocityCmd::ZERO,
            obs: Box::default(),
            samples: Default::default(),
            faults: 0,
        })
    }

    fn ticks(&self) -> usize {
        self.samples[4].len()
    }

    /// Runs the simulation until `more` further ticks have been timed.
    fn run(&mut self, more: usize) -> Result<(), RunError> {
        let target = self.ticks() + more;
        while self.ticks() < target {
            if self.step >= self.scenario.max_steps() || self.world.robot_at_goal() {
                self.seed += 1;
                self.world = World::new(&self.scenario, self.seed)?;
                self.exec.reset();
                self.step = 0;
            }
            if self.step.is_multiple_of(self.every) {
                self.world.observe(&mut self.obs);
                let t = Instant::now();
                let report = self.exec.tick_in_simulation(&self.obs, &self.world);
                let tick_us = t.elapsed().as_secs_f64() * 1e6;
                self.cmd = report.cmd;
                self.faults += report.fault.is_some() as usize;
                for (k, timing) in self.exec.timings().iter().enumerate() {
                    self.samples[k].push(timing.last_ns as f64 / 1e3);
                }
                self.samples[4].push(tick_us);
            }
            self.world.step(&self.cmd);
            self.step += 1;
        }
        Ok(())
    }

    fn rows(mut self, pedestrians: usize) -> Vec<StageLatencyRow> {
        let stages = StageKind::ALL.iter().map(|k| k.table_name()).chain(["tick"]);
        let faults = self.faults;
        let name = self.name.clone();
        self.samples
            .iter_mut()
            .zip(stages)
            .map(|(v, stage)| {
                v.sort_by(f64::total_cmp);
                StageLatencyRow {
                    pipeline: name.clone(),
                    pedestrians,
                    stage: stage.to_owned(),
                    ticks: v.len(),
                    p50_us: percentile(v, 0.5),
                    p99_us: percentile(v, 0.99),
                    max_us: v.last().copied().unwrap_or(f64::NAN),
                    faults,
                }
            })
            .collect()
    }
}

/// Times `pipeline` and the default pipeline, interleaved, at each crowd size.
pub fn run(
    pipeline: &Path,
    pedestrian_counts: &[usize],
    ticks: usize,
) -> Result<Vec<StageLatencyRow>, RunError> {
    if ticks == 0 {
        return Err(RunError::Arguments("--ticks must be at least 1".into()));
    }
    let measured = PipelineConfig::load(pipeline)?;
    let default = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let mut rows = Vec::new();
    for &n in pedestrian_counts {
        let scenario = circle_crossing_with(&base, n);
        let mut pair = [Timed::new(&default, &scenario)?, Timed::new(&measured, &scenario)?];
        while pair.iter().any(|t| t.ticks() < ticks) {
            for t in &mut pair {
                let more = BLOCK_TICKS.min(ticks.saturating_sub(t.ticks()));
                t.run(more)?;
            }
        }
        let [default, measured] = pair;
        rows.extend(default.rows(n));
        rows.extend(measured.rows(n));
    }
    Ok(rows)
}

/// The rows as an aligned table, with each pipeline's whole tick against the default's.
pub fn to_text(rows: &[StageLatencyRow]) -> String {
    let mut s = String::from(
        "per-stage latency, circle crossing, interleaved with the default pipeline in the same run\n",
    );
    s.push_str("pipeline              people  stage        ticks   p50 [µs]   p99 [µs]   max [µs]  faults\n");
    for r in rows {
        s.push_str(&format!(
            "{:<20}  {:>6}  {:<10}  {:>6}  {:>9.1}  {:>9.1}  {:>9.1}  {:>6}\n",
            r.pipeline, r.pedestrians, r.stage, r.ticks, r.p50_us, r.p99_us, r.max_us, r.faults
        ));
    }
    for n in rows.iter().map(|r| r.pedestrians).collect::<std::collections::BTreeSet<_>>() {
        let ticks: Vec<&StageLatencyRow> =
            rows.iter().filter(|r| r.pedestrians == n && r.stage == "tick").collect();
        if let [default, measured] = ticks[..] {
            s.push_str(&format!(
                "{n} people: {} / {} = {:.2}× at p50, {:.2}× at p99\n",
                measured.pipeline,
                default.pipeline,
                measured.p50_us / default.p50_us,
                measured.p99_us / default.p99_us
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stage_and_the_tick_of_both_pipelines_is_timed_at_each_crowd_size() {
        let teb = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/pipelines/teb.toml");
        let rows = run(&teb, &[2, 6], 60).unwrap();
        assert_eq!(rows.len(), 2 * 2 * 5);
        for r in &rows {
            assert_eq!(r.ticks, 60, "{r:?}");
            assert!(r.p50_us <= r.p99_us && r.p99_us <= r.max_us, "{r:?}");
        }
        let pipelines: std::collections::BTreeSet<&str> = rows.iter().map(|r| r.pipeline.as_str()).collect();
        assert_eq!(pipelines, ["default", "teb"].into());
        // The whole tick costs at least its slowest stage.
        for chunk in rows.chunks(5) {
            let slowest = chunk[..4].iter().map(|r| r.p50_us).fold(0.0, f64::max);
            assert!(chunk[4].stage == "tick" && chunk[4].p50_us >= slowest * 0.99, "{chunk:?}");
        }
        let text = to_text(&rows);
        assert!(text.contains("teb / default"), "{text}");
        assert!(matches!(run(&teb, &[2], 0), Err(RunError::Arguments(_))));
    }
}
