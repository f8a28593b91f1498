//! The stage contracts (docs/PLUGINS.md), checked against every plugin of each kind — compiled
//! in and loaded from a library — on the same inputs; where a plugin exists both ways, the two
//! must give bit-identical outputs.

mod common;

use common::{config, example_library, third_party_library};
use socnav_core::config::PipelineInfo;
use socnav_core::{
    kind, Board, Forecast, LaserScan, LocalPlan, Observation, Perceived, Registry, StageConfig, StageKind,
    StageOf, VelocityCmd,
};

fn registry() -> Registry {
    socnav_cli::builtin_registry()
}

fn info() -> PipelineInfo {
    PipelineInfo { name: "conformance".into(), rate_hz: 10.0 }
}

fn cfg(kind: StageKind, source: &str) -> StageConfig {
    StageConfig::from_toml_str(kind, source, info()).unwrap()
}

fn library(lib: &std::path::Path) -> String {
    format!("library = {:?}", lib.display().to_string())
}

/// A few ticks of a world: the scenario's observations while the robot drives straight.
fn observations(n: usize) -> Vec<Box<Observation>> {
    let scenario = socnav_sim::Scenario::load(&config("scenarios/doorway.toml")).unwrap();
    let mut world = socnav_sim::World::new(&scenario, 3).unwrap();
    let mut out = Vec::new();
    for _ in 0..n {
        let mut obs = Box::<Observation>::default();
        world.observe(&mut obs);
        out.push(obs);
        for _ in 0..3 {
            world.step(&VelocityCmd::unicycle(0.6, 0.05));
        }
    }
    // Sensor trouble on the last tick: NaN and inf beams.
    if let Some(last) = out.last_mut() {
        last.scan.ranges_m[0] = f32::NAN;
        last.scan.ranges_m[1] = f32::INFINITY;
    }
    out
}

fn perceived(obs: &[Box<Observation>]) -> Vec<Box<Perceived>> {
    let mut p = registry()
        .build::<kind::Perception>(&cfg(StageKind::Perception, "plugin = \"groundtruth\""))
        .unwrap();
    obs.iter()
        .map(|o| {
            let mut out = Box::<Perceived>::default();
            p.step(&Board::new(o), &mut out).unwrap();
            out
        })
        .collect()
}

fn forecasts(obs: &[Box<Observation>], per: &[Box<Perceived>]) -> Vec<Box<Forecast>> {
    let mut f = registry()
        .build::<kind::Forecaster>(&cfg(StageKind::Forecaster, "plugin = \"constant-velocity\""))
        .unwrap();
    obs.iter()
        .zip(per)
        .map(|(o, p)| {
            let mut out = Box::<Forecast>::default();
            f.step(&Board::new(o).with_perceived(p), &mut out).unwrap();
            out
        })
        .collect()
}

fn run_perception(p: &mut dyn StageOf<kind::Perception>, obs: &[Box<Observation>]) -> Vec<Vec<u8>> {
    p.reset();
    obs.iter()
        .map(|o| {
            let mut out = Box::<Perceived>::default();
            p.step(&Board::new(o), &mut out).unwrap();
            assert!(out.tracks.count as usize <= socnav_core::MAX_AGENTS);
            assert!(out.tracks.as_slice().iter().all(|a| a.position.is_finite() && a.velocity.is_finite()));
            assert!(out.image.width as usize <= socnav_core::MAX_IMAGE_SIDE);
            let mut bytes = format!("{:?}", out.tracks.as_slice()).into_bytes();
            bytes.extend_from_slice(out.image.data());
            bytes
        })
        .collect()
}

fn run_forecaster(
    f: &mut dyn StageOf<kind::Forecaster>,
    obs: &[Box<Observation>],
    per: &[Box<Perceived>],
) -> Vec<String> {
    f.reset();
    let mut outputs = Vec::new();
    for (o, p) in obs.iter().zip(per) {
        let mut out = Box::<Forecast>::default();
        f.step(&Board::new(o).with_perceived(p), &mut out).unwrap();
        assert_eq!(out.count, p.tracks.count, "one forecast per track");
        assert!(out.dt_s > 0.0);
        for (a, t) in out.as_slice().iter().zip(p.tracks.as_slice()) {
            assert_eq!(a.id, t.id, "forecasts follow the tracks' order and ids");
            assert!(a.count >= 1 && a.count as usize <= socnav_core::MAX_FORECAST_POINTS);
            assert!(a
                .points()
                .iter()
                .all(|q| q.position.is_finite() && q.sigma_m.is_finite() && q.sigma_m >= 0.0));
        }
        outputs.push(format!("{:?}", out.as_slice()));
    }
    let mut empty = Box::<Forecast>::default();
    f.step(&Board::new(&obs[0]).with_perceived(&Perceived::default()), &mut empty).unwrap();
    assert_eq!(empty.count, 0, "no tracks, no forecasts");
    outputs
}

fn run_social(
    s: &mut dyn StageOf<kind::Social>,
    obs: &[Box<Observation>],
    per: &[Box<Perceived>],
    fc: &[Box<Forecast>],
) -> Vec<String> {
    s.reset();
    let mut outputs = Vec::new();
    for ((o, p), f) in obs.iter().zip(per).zip(fc) {
        let mut out = Box::<LocalPlan>::default();
        s.step(&Board::new(o).with_perceived(p).with_forecast(f), &mut out).unwrap();
        assert!(out.count >= 1);
        let pts = out.as_slice();
        assert!(pts.windows(2).all(|w| w[1].t_s > w[0].t_s), "waypoints are timed in order");
        assert!(pts.iter().all(|q| q.position.is_finite() && q.sigma_m >= 0.0));
        outputs.push(format!("{pts:?}"));
    }
    // At the goal: a plan without NaN.
    let mut at_goal = obs[0].clone();
    at_goal.robot.goal = at_goal.robot.pose.position;
    let mut out = Box::<LocalPlan>::default();
    s.step(&Board::new(&at_goal).with_perceived(&per[0]).with_forecast(&fc[0]), &mut out).unwrap();
    assert!(out.as_slice().iter().all(|q| q.position.is_finite()));
    outputs
}

fn run_kinematic(
    k: &mut dyn StageOf<kind::Kinematic>,
    obs: &[Box<Observation>],
    per: &[Box<Perceived>],
    fc: &[Box<Forecast>],
) -> Vec<String> {
    k.reset();
    let mut social = registry().build::<kind::Social>(&cfg(StageKind::Social, "plugin = \"goal\"")).unwrap();
    let mut outputs = Vec::new();
    for ((o, p), f) in obs.iter().zip(per).zip(fc) {
        let mut plan = Box::<LocalPlan>::default();
        let board = Board::new(o).with_perceived(p).with_forecast(f);
        social.step(&board, &mut plan).unwrap();
        let mut out = VelocityCmd::ZERO;
        k.step(&board.with_plan(&plan), &mut out).unwrap();
        assert!(out.vx_mps.is_finite() && out.vy_mps.is_finite() && out.omega_rad_s.is_finite());
        outputs.push(format!("{out:?}"));
    }
    // Degenerate inputs: empty plan, empty image, empty scan.
    // (A board with no upstream outputs reads them as empty messages.)
    let mut out = VelocityCmd::ZERO;
    let mut bare = obs[0].clone();
    bare.scan = LaserScan::EMPTY;
    k.step(&Board::new(&bare), &mut out).unwrap();
    assert!(out.vx_mps.is_finite() && out.omega_rad_s.is_finite());
    outputs
}

#[test]
fn perception_plugins_conform() {
    let obs = observations(6);
    let r = registry();
    let compiled = run_perception(
        &mut *r.build::<kind::Perception>(&cfg(StageKind::Perception, "plugin = \"groundtruth\"")).unwrap(),
        &obs,
    );
    let lib = library(&example_library("perception_groundtruth_library"));
    let loaded =
        run_perception(&mut *r.build::<kind::Perception>(&cfg(StageKind::Perception, &lib)).unwrap(), &obs);
    assert!(compiled == loaded, "groundtruth: compiled-in and library outputs differ");
    let compiled = run_perception(
        &mut *r.build::<kind::Perception>(&cfg(StageKind::Perception, "plugin = \"lidar\"")).unwrap(),
        &obs,
    );
    let lib = library(&example_library("perception_lidar_library"));
    let loaded =
        run_perception(&mut *r.build::<kind::Perception>(&cfg(StageKind::Perception, &lib)).unwrap(), &obs);
    assert!(compiled == loaded, "lidar: compiled-in and library outputs differ");
}

/// `model = "…"` for the `lstm` forecaster (the only one with a required parameter).
fn lstm_model_line() -> String {
    format!("model = {:?}", common::repo().join("models/lstm/zara1.onnx").display().to_string())
}

/// The smallest table that builds forecaster `name`.
fn forecaster_table(name: &str) -> String {
    match name {
        "lstm" => format!("plugin = \"lstm\"\n{}", lstm_model_line()),
        other => format!("plugin = {other:?}"),
    }
}

#[test]
fn forecaster_plugins_conform() {
    let obs = observations(6);
    let per = perceived(&obs);
    let r = registry();
    for name in r.names(StageKind::Forecaster) {
        let mut f =
            r.build::<kind::Forecaster>(&cfg(StageKind::Forecaster, &forecaster_table(&name))).unwrap();
        let first = run_forecaster(&mut *f, &obs, &per);
        assert_eq!(first, run_forecaster(&mut *f, &obs, &per), "{name}: reset + same inputs must repeat");
    }
    let compiled = run_forecaster(
        &mut *r
            .build::<kind::Forecaster>(&cfg(StageKind::Forecaster, "plugin = \"constant-velocity\""))
            .unwrap(),
        &obs,
        &per,
    );
    let lib = library(&example_library("forecast_cv_library"));
    let loaded = run_forecaster(
        &mut *r.build::<kind::Forecaster>(&cfg(StageKind::Forecaster, &lib)).unwrap(),
        &obs,
        &per,
    );
    assert_eq!(compiled, loaded, "constant-velocity: compiled-in and library outputs differ");
    // lstm needs 2.8 s of history before the model takes over from constant velocity.
    let (long_obs, long_per) = {
        let o = observations(40);
        let p = perceived(&o);
        (o, p)
    };
    let build = |table: &str| r.build::<kind::Forecaster>(&cfg(StageKind::Forecaster, table)).unwrap();
    let compiled = run_forecaster(&mut *build(&forecaster_table("lstm")), &long_obs, &long_per);
    let lib = format!("{}\n{}", library(&example_library("forecast_lstm_library")), lstm_model_line());
    let loaded = run_forecaster(&mut *build(&lib), &long_obs, &long_per);
    assert_eq!(compiled, loaded, "lstm: compiled-in and library outputs differ");
    let cv = run_forecaster(&mut *build("plugin = \"constant-velocity\""), &long_obs, &long_per);
    assert_ne!(compiled.last(), cv.last(), "lstm: the model never took over from constant velocity");
    // The third-party plugin, only available as a library.
    let kalman = library(&third_party_library());
    let mut k = r.build::<kind::Forecaster>(&cfg(StageKind::Forecaster, &kalman)).unwrap();
    let first = run_forecaster(&mut *k, &obs, &per);
    assert_eq!(first, run_forecaster(&mut *k, &obs, &per), "kalman: reset + same inputs must repeat");
}

#[test]
fn social_plugins_conform() {
    let obs = observations(6);
    let per = perceived(&obs);
    let fc = forecasts(&obs, &per);
    let r = registry();
    let compiled = run_social(
        &mut *r.build::<kind::Social>(&cfg(StageKind::Social, "plugin = \"goal\"")).unwrap(),
        &obs,
        &per,
        &fc,
    );
    let lib = library(&example_library("social_goal_library"));
    let loaded =
        run_social(&mut *r.build::<kind::Social>(&cfg(StageKind::Social, &lib)).unwrap(), &obs, &per, &fc);
    assert_eq!(compiled, loaded, "goal: compiled-in and library outputs differ");
    let model = format!(
        "model = {:?}",
        common::repo().join("models/cnp/eth_ucy_forecast.onnx").display().to_string()
    );
    let mut cnp =
        r.build::<kind::Social>(&cfg(StageKind::Social, &format!("plugin = \"cnn-cnp\"\n{model}"))).unwrap();
    let compiled = run_social(&mut *cnp, &obs, &per, &fc);
    assert_eq!(compiled, run_social(&mut *cnp, &obs, &per, &fc), "cnn-cnp: reset + same inputs must repeat");
    let lib = format!("{}\n{model}", library(&example_library("social_cnp_library")));
    let loaded =
        run_social(&mut *r.build::<kind::Social>(&cfg(StageKind::Social, &lib)).unwrap(), &obs, &per, &fc);
    assert_eq!(compiled, loaded, "cnn-cnp: compiled-in and library outputs differ");
}

#[test]
fn kinematic_plugins_conform() {
    let obs = observations(6);
    let per = perceived(&obs);
    let fc = forecasts(&obs, &per);
    let r = registry();
    let dwa = "plugin = \"dwa\"\nmax_vel_x = 1.0";
    let compiled = run_kinematic(
        &mut *r.build::<kind::Kinematic>(&cfg(StageKind::Kinematic, dwa)).unwrap(),
        &obs,
        &per,
        &fc,
    );
    let lib = format!("{}\nmax_vel_x = 1.0", library(&example_library("planner_dwa_library")));
    let loaded = run_kinematic(
        &mut *r.build::<kind::Kinematic>(&cfg(StageKind::Kinematic, &lib)).unwrap(),
        &obs,
        &per,
        &fc,
    );
    assert_eq!(compiled, loaded, "dwa: compiled-in and library outputs differ");
    let teb = "plugin = \"teb\"\nmax_vel_x = 1.0";
    let compiled = run_kinematic(
        &mut *r.build::<kind::Kinematic>(&cfg(StageKind::Kinematic, teb)).unwrap(),
        &obs,
        &per,
        &fc,
    );
    let lib = format!("{}\nmax_vel_x = 1.0", library(&example_library("planner_teb_library")));
    let loaded = run_kinematic(
        &mut *r.build::<kind::Kinematic>(&cfg(StageKind::Kinematic, &lib)).unwrap(),
        &obs,
        &per,
        &fc,
    );
    assert_eq!(compiled, loaded, "teb: compiled-in and library outputs differ");
}
