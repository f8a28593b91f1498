//! `socnav bench --planners`: solve time per control cycle of the `dwa` and `teb` kinematic
//! planners on the same inputs, interleaved tick by tick (the order alternating) so machine
//! noise hits both.
//!
//! Each case is the circle crossing with `n` people (the obstacles: forecast pedestrians) on a
//! circle of radius `max(4, 0.3·n)` m, driven by the default pipeline. Every tick, both
//! planners — built from the kinematic tables of `configs/pipelines/default.toml` and
//! `configs/pipelines/teb.toml` — plan from the default pipeline's perception, forecast and
//! local plan; their commands are discarded. Episodes restart with the next seed until `ticks`
//! ticks have been timed.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::{kind, Board, Executor, Observation, PipelineConfig, StageOf, VelocityCmd};
use socnav_sim::episode::steps_per_tick;
use socnav_sim::{Scenario, World};

use crate::bench::{circle_crossing_with, percentile};
use crate::{builtin_registry, RunError, DEFAULT_PIPELINE_TOML, DEFAULT_SCENARIO_TOML};

/// One crowd size's figures.
#[derive(Clone, Debug, Serialize)]
pub struct PlannerRow {
    /// People (dynamic obstacles) in the scene.
    pub obstacles: usize,
    /// Cycles timed per planner.
    pub ticks: usize,
    /// dwa median, µs per cycle.
    pub dwa_p50_us: f64,
    /// dwa 99th percentile, µs per cycle.
    pub dwa_p99_us: f64,
    /// teb median, µs per cycle.
    pub teb_p50_us: f64,
    /// teb 99th percentile, µs per cycle.
    pub teb_p99_us: f64,
}

/// Times both planners at each obstacle count; `teb_pipeline` supplies teb's parameters.
pub fn run(
    obstacle_counts: &[usize],
    ticks: usize,
    teb_pipeline: &Path,
) -> Result<Vec<PlannerRow>, RunError> {
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let teb_cfg = PipelineConfig::load(teb_pipeline)?;
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let registry = builtin_registry();
    let mut dwa = registry.build::<kind::Kinematic>(&cfg.kinematic)?;
    let mut teb = registry.build::<kind::Kinematic>(&teb_cfg.kinematic)?;
    let mut rows = Vec::new();
    for &n in obstacle_counts {
        let scenario = circle_crossing_with(&base, n);
        let mut exec = Executor::from_config(&cfg, &registry)?;
        let every = steps_per_tick(cfg.pipeline.rate_hz, &scenario)?;
        let mut obs = Box::<Observation>::default();
        let (mut dwa_us, mut teb_us) = (Vec::with_capacity(ticks), Vec::with_capacity(ticks));
        let mut seed = 0u64;
        while dwa_us.len() < ticks {
            let mut world = World::new(&scenario, seed)?;
            exec.reset();
            dwa.reset();
            teb.reset();
            let mut cmd = VelocityCmd::ZERO;
            for step in 0..scenario.max_steps() {
                if dwa_us.len() >= ticks {
                    break;
                }
                if step % every == 0 {
                    world.observe(&mut obs);
                    cmd = exec.tick(&obs).cmd;
                    let slots = exec.slots();
                    let board = Board::new(&obs)
                        .with_perceived(&slots.perceived)
                        .with_forecast(&slots.forecast)
                        .with_plan(&slots.plan);
                    let mut out = VelocityCmd::ZERO;
                    let mut time = |planner: &mut Box<dyn StageOf<kind::Kinematic>>, into: &mut Vec<f64>| {
                        let t = Instant::now();
                        let _ = planner.step(&board, &mut out);
                        into.push(t.elapsed().as_secs_f64() * 1e6);
                    };
                    if dwa_us.len() % 2 == 0 {
                        time(&mut dwa, &mut dwa_us);
                        time(&mut teb, &mut teb_us);
                    } else {
                        time(&mut teb, &mut teb_us);
                        time(&mut dwa, &mut dwa_us);
                    }
                }
                world.step(&cmd);
                if world.robot_at_goal() {
                    break;
                }
            }
            seed += 1;
        }
        dwa_us.sort_by(f64::total_cmp);
        teb_us.sort_by(f64::total_cmp);
        rows.push(PlannerRow {
            obstacles: n,
            ticks: dwa_us.len(),
            dwa_p50_us: percentile(&dwa_us, 0.5),
            dwa_p99_us: percentile(&dwa_us, 0.99),
            teb_p50_us: percentile(&teb_us, 0.5),
            teb_p99_us: percentile(&teb_us, 0.99),
        });
    }
    Ok(rows)
}

/// The rows as an aligned table.
pub fn to_text(rows: &[PlannerRow]) -> String {
    let mut s = String::from("kinematic planners on the same inputs (circle crossing, obstacles = people)\n");
    s.push_str("obstacles  cycles  dwa p50 [µs]  dwa p99 [µs]  teb p50 [µs]  teb p99 [µs]\n");
    for r in rows {
        s.push_str(&format!(
            "{:>9}  {:>6}  {:>12.0}  {:>12.0}  {:>12.0}  {:>12.0}\n",
            r.obstacles, r.ticks, r.dwa_p50_us, r.dwa_p99_us, r.teb_p50_us, r.teb_p99_us
        ));
    }
    s
}
