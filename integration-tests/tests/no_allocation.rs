//! The stage contract's "no allocation per tick", checked for every built-in stage rather than
//! asserted in a comment: a counting allocator around the system one counts this thread's
//! allocations inside each stage's tick (the executor's own runners, so exactly what a pipeline
//! runs) over 60 ticks of a 10-person circle crossing, for every shipped pipeline. The warm-up
//! is the same 60 ticks run once before, then `reset`: buffers that grow the first time the
//! crowd comes closest (more people in reach, more scan returns) keep their capacity, so the
//! counted pass is the steady state a robot runs in. Every built-in plugin must appear in one of them, and must allocate
//! nothing — except the ones in [`KNOWN_TO_ALLOCATE`], named with the reason; one of those that
//! stops allocating fails the test too, so the list cannot go stale.

mod common;

use std::collections::BTreeMap;

use common::config;
use socnav_alloc_count::counted;
use socnav_core::executor::{run_stage, Pipeline, StageTiming};
use socnav_core::{
    Board, Forecast, LocalPlan, Observation, Perceived, PipelineConfig, StageKind, VelocityCmd,
};

#[global_allocator]
static GLOBAL: socnav_alloc_count::Counting = socnav_alloc_count::Counting;

/// Built-in stages that still allocate per tick, and why. None now: the expert, the last one,
/// forks the world into memory it keeps (`Simulation::with_fork`).
const KNOWN_TO_ALLOCATE: [(&str, &str); 0] = [];

const TICKS: usize = 60;

/// Allocations per counted tick of each stage of the pipeline at `file` (plugin name → count).
fn allocations_per_tick(file: &str) -> Vec<(StageKind, String, f64)> {
    let path = config(&format!("pipelines/{file}"));
    let text = std::fs::read_to_string(&path).unwrap();
    let cfg = PipelineConfig::parse(&path, &text).unwrap();
    let mut pipeline = Pipeline::build(&cfg, &socnav_cli::builtin_registry()).unwrap();
    let names: Vec<String> = [&cfg.perception, &cfg.forecaster, &cfg.social, &cfg.kinematic]
        .iter()
        .map(|s| s.plugin().to_owned())
        .collect();
    // CrowdNav's own pipeline runs at its scenario's 0.25 s step.
    let scenario_file = if file.starts_with("crowdnav") {
        "scenarios/crowdnav_circle_crossing.toml"
    } else {
        "scenarios/circle_crossing.toml"
    };
    let base = socnav_sim::Scenario::load(&config(scenario_file)).unwrap();
    let scenario = socnav_cli::bench::circle_crossing_with(&base, 10);
    let steps = socnav_sim::episode::steps_per_tick(cfg.info().rate_hz, &scenario).unwrap();
    let mut totals = [0usize; 4];
    for pass in ["warm-up", "counted"] {
        let mut world = socnav_sim::World::new(&scenario, 1).unwrap();
        assert!(pipeline.reset().is_none(), "{file}: a stage failed to reset");
        let counts = run_ticks(&mut pipeline, &mut world, steps);
        if pass == "counted" {
            totals = counts;
        }
    }
    StageKind::ALL
        .iter()
        .zip(names)
        .zip(totals)
        .map(|((kind, name), n)| (*kind, name, n as f64 / TICKS as f64))
        .collect()
}

/// [`TICKS`] ticks of `pipeline` driving the robot in `world`: the allocations of each stage.
fn run_ticks(pipeline: &mut Pipeline, world: &mut socnav_sim::World, steps: usize) -> [usize; 4] {
    let mut obs = Box::<Observation>::default();
    let (mut perceived, mut forecast, mut plan) =
        (Box::<Perceived>::default(), Box::new(Forecast::EMPTY), Box::new(LocalPlan::EMPTY));
    let mut cmd = VelocityCmd::ZERO;
    let mut timing = StageTiming::default();
    let mut totals = [0usize; 4];
    for _ in 0..TICKS {
        world.observe(&mut obs);
        let board = Board::new(&obs);
        let (r, n) = counted(|| run_stage(&mut *pipeline.perception, &mut timing, &board, &mut perceived));
        r.unwrap();
        totals[0] += n;
        let board = board.with_perceived(&perceived);
        let (r, n) = counted(|| run_stage(&mut *pipeline.forecaster, &mut timing, &board, &mut forecast));
        r.unwrap();
        totals[1] += n;
        let simulation: &dyn socnav_core::Simulation = &*world;
        let board = board.with_forecast(&forecast).with_simulation(Some(simulation));
        let (r, n) = counted(|| run_stage(&mut *pipeline.social, &mut timing, &board, &mut plan));
        r.unwrap();
        totals[2] += n;
        let board = board.with_plan(&plan);
        let (r, n) = counted(|| run_stage(&mut *pipeline.kinematic, &mut timing, &board, &mut cmd));
        r.unwrap();
        totals[3] += n;
        for _ in 0..steps {
            world.step(&cmd);
        }
    }
    totals
}

#[test]
fn every_built_in_stage_allocates_nothing_per_tick_after_warm_up() {
    let files = [
        "default.toml",
        "lidar_dwa.toml",
        "static_dwa.toml",
        "teb.toml",
        "orca_robot.toml",
        "sfm_robot.toml",
        "crowdnav_orca.toml",
        "lstm_dwa.toml",
        "cnp_dwa.toml",
        "expert.toml",
    ];
    let mut seen: BTreeMap<(StageKind, String), (f64, &str)> = BTreeMap::new();
    for file in files {
        for (kind, name, per_tick) in allocations_per_tick(file) {
            let entry = seen.entry((kind, name)).or_insert((per_tick, file));
            if per_tick > entry.0 {
                *entry = (per_tick, file);
            }
        }
    }
    let mut report = String::new();
    let mut failures = Vec::new();
    for ((kind, name), (per_tick, file)) in &seen {
        report.push_str(&format!("{kind:?} {name}: {per_tick:.3} allocations per tick (worst in {file})\n"));
        let known = KNOWN_TO_ALLOCATE.iter().find(|(n, _)| n == name);
        match (known, *per_tick > 0.0) {
            (None, true) => failures.push(format!("{name} allocates {per_tick:.1} times per tick in {file}")),
            (Some(_), false) => {
                failures.push(format!("{name} no longer allocates per tick: take it off KNOWN_TO_ALLOCATE"))
            }
            _ => {}
        }
    }
    println!("{report}");
    // Every built-in plugin was run by one of the pipelines above.
    let registry = socnav_cli::builtin_registry();
    for kind in StageKind::ALL {
        for name in registry.names(kind) {
            if !seen.contains_key(&(kind, name.clone())) {
                failures.push(format!("{kind:?} plugin {name} is in no pipeline of this test: add one"));
            }
        }
    }
    assert!(failures.is_empty(), "{}\n{report}", failures.join("\n"));
}
