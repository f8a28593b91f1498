//! `socnav bench --planners`: solve time per control cycle of the `dwa` and `teb` kinematic
//! planners on the same inputs — teb as configured and teb with analytic derivatives
//! (`derivatives = "analytic"`) — interleaved tick by tick (the order rotating) so machine
//! noise hits all three.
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
    /// teb with `derivatives = "analytic"`, median, µs per cycle.
    pub teb_analytic_p50_us: f64,
    /// The same, 99th percentile.
    pub teb_analytic_p99_us: f64,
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
    let analytic_cfg = teb_cfg.kinematic.with_param("derivatives", toml::Value::String("analytic".into()));
    let mut analytic = registry.build::<kind::Kinematic>(&analytic_cfg)?;
    let mut rows = Vec::new();
    for &n in obstacle_counts {
        let scenario = circle_crossing_with(&base, n);
        let mut exec = Executor::from_config(&cfg, &registry)?;
        let every = steps_per_tick(cfg.pipeline.rate_hz, &scenario)?;
        let mut obs = Box::<Observation>::default();
        let mut us: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(ticks));
        let mut seed = 0u64;
        while us[0].len() < ticks {
            let mut world = World::new(&scenario, seed)?;
            exec.reset();
            dwa.reset();
            teb.reset();
            analytic.reset();
            let mut cmd = VelocityCmd::ZERO;
            for step in 0..scenario.max_steps() {
                if us[0].len() >= ticks {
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
                    let turn = us[0].len() % 3;
                    let planners: [&mut Box<dyn StageOf<kind::Kinematic>>; 3] =
                        [&mut dwa, &mut teb, &mut analytic];
                    for k in 0..3 {
                        let i = (turn + k) % 3;
                        let t = Instant::now();
                        let _ = planners[i].step(&board, &mut out);
                        us[i].push(t.elapsed().as_secs_f64() * 1e6);
                    }
                }
                world.step(&cmd);
                if world.robot_at_goal() {
                    break;
                }
            }
            seed += 1;
        }
        for times in &mut us {
            times.sort_by(f64::total_cmp);
        }
        rows.push(PlannerRow {
            obstacles: n,
            ticks: us[0].len(),
            dwa_p50_us: percentile(&us[0], 0.5),
            dwa_p99_us: percentile(&us[0], 0.99),
            teb_p50_us: percentile(&us[1], 0.5),
            teb_p99_us: percentile(&us[1], 0.99),
            teb_analytic_p50_us: percentile(&us[2], 0.5),
            teb_analytic_p99_us: percentile(&us[2], 0.99),
        });
    }
    Ok(rows)
}

/// The rows as an aligned table.
pub fn to_text(rows: &[PlannerRow]) -> String {
    let mut s = String::from("kinematic planners on the same inputs (circle crossing, obstacles = people)\n");
    s.push_str("obstacles  cycles  dwa p50 [µs]  dwa p99 [µs]  teb p50 [µs]  teb p99 [µs]  teb analytic p50 [µs]  teb analytic p99 [µs]\n");
    for r in rows {
        s.push_str(&format!(
            "{:>9}  {:>6}  {:>12.0}  {:>12.0}  {:>12.0}  {:>12.0}  {:>21.0}  {:>21.0}\n",
            r.obstacles,
            r.ticks,
            r.dwa_p50_us,
            r.dwa_p99_us,
            r.teb_p50_us,
            r.teb_p99_us,
            r.teb_analytic_p50_us,
            r.teb_analytic_p99_us
        ));
    }
    s
}
