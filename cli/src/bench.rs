//! `socnav bench`: control-tick latency of the default pipeline and simulator throughput at
//! several crowd sizes, measured side by side in one run. Figures, not assertions.
//!
//! Each case is the default circle crossing with `n` people on a circle of radius
//! `max(4, 0.3·n)` m. Episodes restart with the next seed until `ticks` pipeline ticks have
//! been timed. The tick time covers all four stages; the simulator time covers `World::step`
//! and `World::observe` (crowd model, lidar, rasters).

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::{Executor, Observation, PipelineConfig, VelocityCmd};
use socnav_sim::episode::steps_per_tick;
use socnav_sim::{Scenario, World};

use crate::{builtin_registry, RunError, DEFAULT_PIPELINE_TOML, DEFAULT_SCENARIO_TOML};

/// One crowd size's figures.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// People in the scene.
    pub pedestrians: usize,
    /// Pipeline ticks timed.
    pub ticks: usize,
    /// Median tick latency, µs.
    pub tick_p50_us: f64,
    /// 99th-percentile tick latency, µs.
    pub tick_p99_us: f64,
    /// Mean tick latency, µs.
    pub tick_mean_us: f64,
    /// Simulator steps per second (step + observe), single thread.
    pub sim_steps_per_s: f64,
}

/// The `q`-quantile of sorted samples (nearest rank), NaN when empty.
pub(crate) fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

/// The circle crossing `base` with `n` people on a circle of radius `max(4, 0.3·n)` m, the
/// robot crossing it from bottom to top.
pub fn circle_crossing_with(base: &Scenario, n: usize) -> Scenario {
    let mut scenario = base.clone();
    let radius = (0.3 * n as f64).max(4.0);
    if let Some(c) = scenario.pedestrians.circle.as_mut() {
        c.count = n;
        c.radius_m = radius;
    }
    scenario.robot.start = [0.0, -radius];
    scenario.robot.goal = [0.0, radius];
    scenario
}

/// Runs the benchmark for each crowd size.
pub fn run(pedestrian_counts: &[usize], ticks: usize) -> Result<Vec<BenchRow>, RunError> {
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let registry = builtin_registry();
    let mut rows = Vec::new();
    for &n in pedestrian_counts {
        let scenario = circle_crossing_with(&base, n);
        let mut exec = Executor::from_config(&cfg, &registry)?;
        let every = steps_per_tick(cfg.pipeline.rate_hz, &scenario)?;
        let mut obs = Box::<Observation>::default();
        let mut tick_us = Vec::with_capacity(ticks);
        let (mut sim_steps, mut sim_s) = (0usize, 0.0f64);
        let mut seed = 0u64;
        while tick_us.len() < ticks {
            let mut world = World::new(&scenario, seed)?;
            exec.reset();
            let mut cmd = VelocityCmd::ZERO;
            for step in 0..scenario.max_steps() {
                if tick_us.len() >= ticks {
                    break;
                }
                if step % every == 0 {
                    let t = Instant::now();
                    world.observe(&mut obs);
                    sim_s += t.elapsed().as_secs_f64();
                    let t = Instant::now();
                    cmd = exec.tick(&obs).cmd;
                    tick_us.push(t.elapsed().as_secs_f64() * 1e6);
                }
                let t = Instant::now();
                world.step(&cmd);
                sim_s += t.elapsed().as_secs_f64();
                sim_steps += 1;
                if world.robot_at_goal() {
                    break;
                }
            }
            seed += 1;
        }
        let mean = tick_us.iter().sum::<f64>() / tick_us.len() as f64;
        tick_us.sort_by(f64::total_cmp);
        rows.push(BenchRow {
            pedestrians: n,
            ticks: tick_us.len(),
            tick_p50_us: percentile(&tick_us, 0.5),
            tick_p99_us: percentile(&tick_us, 0.99),
            tick_mean_us: mean,
            sim_steps_per_s: sim_steps as f64 / sim_s,
        });
    }
    Ok(rows)
}

/// The rows as an aligned table.
pub fn to_text(rows: &[BenchRow]) -> String {
    let mut s =
        String::from("default pipeline (groundtruth → constant-velocity → goal → dwa), circle crossing\n");
    s.push_str("people  ticks  tick p50 [µs]  tick p99 [µs]  tick mean [µs]  sim steps/s\n");
    for r in rows {
        s.push_str(&format!(
            "{:>6}  {:>5}  {:>13.1}  {:>13.1}  {:>14.1}  {:>11.0}\n",
            r.pedestrians, r.ticks, r.tick_p50_us, r.tick_p99_us, r.tick_mean_us, r.sim_steps_per_s
        ));
    }
    s
}

/// Per-call cost of a forecaster compiled in vs the same forecaster loaded from a library.
#[derive(Clone, Debug, Serialize)]
pub struct AbiRow {
    /// Tracks per call.
    pub tracks: usize,
    /// Calls timed per variant.
    pub calls: usize,
    /// Compiled-in mean, ns per call.
    pub compiled_ns: f64,
    /// Through the C ABI, ns per call.
    pub library_ns: f64,
}

/// Times `constant-velocity` compiled in against `library` (which must export it, e.g.
/// `libforecast_cv_library.so`), interleaving the two in rounds so machine noise hits both.
pub fn abi_overhead(library: &Path, track_counts: &[usize], calls: usize) -> Result<Vec<AbiRow>, RunError> {
    use socnav_core::config::PipelineInfo;
    use socnav_core::{
        kind, Board, Forecast, Observation, Perceived, StageConfig, StageKind, TrackedAgent, Vec2,
    };
    let info = PipelineInfo { name: "bench".into(), rate_hz: 10.0 };
    let registry = builtin_registry();
    let compiled_cfg =
        StageConfig::from_toml_str(StageKind::Forecaster, "plugin = \"constant-velocity\"", info.clone())?;
    let library_cfg = StageConfig::from_toml_str(
        StageKind::Forecaster,
        &format!("library = {:?}", library.display().to_string()),
        info,
    )?;
    let mut compiled = registry.build::<kind::Forecaster>(&compiled_cfg)?;
    let mut loaded = registry.build::<kind::Forecaster>(&library_cfg)?;
    let mut out = Box::<Forecast>::default();
    let obs = Box::<Observation>::default();
    let mut perceived = Box::<Perceived>::default();
    let mut rows = Vec::new();
    for &n in track_counts {
        let tracks = &mut perceived.tracks;
        tracks.clear();
        for i in 0..n.min(socnav_core::MAX_AGENTS) {
            let a = i as f64;
            let agent = TrackedAgent {
                id: i as u32,
                position: Vec2::new(a, -a),
                velocity: Vec2::new(1.0, 0.1 * a),
                radius_m: 0.3,
                ..Default::default()
            };
            tracks.push(agent).expect("within capacity");
        }
        let board = Board::new(&obs).with_perceived(&perceived);
        let (mut t_compiled, mut t_library) = (0.0f64, 0.0f64);
        let rounds = 10;
        for _ in 0..rounds {
            let t = Instant::now();
            for _ in 0..calls / rounds {
                let _ = compiled.step(&board, &mut out);
            }
            t_compiled += t.elapsed().as_secs_f64();
            let t = Instant::now();
            for _ in 0..calls / rounds {
                let _ = loaded.step(&board, &mut out);
            }
            t_library += t.elapsed().as_secs_f64();
        }
        let timed = (calls / rounds * rounds).max(1) as f64;
        rows.push(AbiRow {
            tracks: n,
            calls: calls / rounds * rounds,
            compiled_ns: t_compiled / timed * 1e9,
            library_ns: t_library / timed * 1e9,
        });
    }
    Ok(rows)
}

/// The ABI rows as a table.
pub fn abi_to_text(rows: &[AbiRow]) -> String {
    let mut s = String::from("constant-velocity forecaster: compiled in vs loaded through the C ABI\n");
    s.push_str("tracks   calls  compiled [ns/call]  library [ns/call]  overhead [ns/call]\n");
    for r in rows {
        s.push_str(&format!(
            "{:>6}  {:>6}  {:>18.0}  {:>17.0}  {:>18.0}\n",
            r.tracks,
            r.calls,
            r.compiled_ns,
            r.library_ns,
            r.library_ns - r.compiled_ns
        ));
    }
    s
}

/// One transport's hop latency for one payload.
#[derive(Clone, Debug, Serialize)]
pub struct HopRow {
    /// How the message travels.
    pub transport: String,
    /// Payload type.
    pub payload: String,
    /// Payload size, bytes.
    pub bytes: usize,
    /// Median one-hop latency, µs.
    pub p50_us: f64,
    /// 99th-percentile one-hop latency, µs.
    pub p99_us: f64,
}

fn row(transport: &str, payload: &str, bytes: usize, mut ns: Vec<f64>) -> HopRow {
    ns.sort_by(f64::total_cmp);
    HopRow {
        transport: transport.into(),
        payload: payload.into(),
        bytes,
        p50_us: percentile(&ns, 0.5) / 1e3,
        p99_us: percentile(&ns, 0.99) / 1e3,
    }
}

/// In-process hand-over to another thread: a boxed copy through a channel, ping-pong.
fn thread_hops<T: Copy + Default + Send + 'static>(rounds: usize) -> Vec<f64> {
    let (to_echo, echo_rx) = std::sync::mpsc::channel::<Box<T>>();
    let (to_main, main_rx) = std::sync::mpsc::channel::<Box<T>>();
    let echo = std::thread::spawn(move || {
        for m in echo_rx.iter().take(rounds) {
            let _ = to_main.send(Box::new(*m));
        }
    });
    let msg = Box::<T>::default();
    let mut out = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t = Instant::now();
        let _ = to_echo.send(Box::new(*msg));
        let _ = main_rx.recv();
        out.push(t.elapsed().as_nanos() as f64 / 2.0);
    }
    let _ = echo.join();
    out
}

fn hops_for<T: socnav_transport::WirePayload + Send>(
    name: &str,
    rounds: usize,
) -> Result<Vec<HopRow>, RunError> {
    use socnav_transport::latency::iceoryx2_hops;
    use socnav_transport::{Envelope, Ipc, Local};
    let bytes = std::mem::size_of::<Envelope<T>>();
    let tag = format!("bench_{}_{}", name.to_lowercase(), std::process::id());
    let err = |e: socnav_transport::TransportError| RunError::Transport(e.to_string());
    Ok(vec![
        row("in-process (thread hand-over)", name, bytes, thread_hops::<Envelope<T>>(rounds)),
        row(
            "iceoryx2 local",
            name,
            bytes,
            iceoryx2_hops::<Local, T>(&format!("{tag}_local"), rounds).map_err(err)?,
        ),
        row(
            "iceoryx2 ipc",
            name,
            bytes,
            iceoryx2_hops::<Ipc, T>(&format!("{tag}_ipc"), rounds).map_err(err)?,
        ),
    ])
}

/// Hop latency of `LaserScan` and `Forecast` envelopes: in-process vs iceoryx2 local vs ipc.
pub fn transport_hops(rounds: usize) -> Result<Vec<HopRow>, RunError> {
    socnav_transport::init_logging();
    let mut rows = hops_for::<socnav_core::LaserScan>("LaserScan", rounds)?;
    rows.extend(hops_for::<socnav_core::Forecast>("Forecast", rounds)?);
    Ok(rows)
}

/// The hop rows as a table.
pub fn hops_to_text(rows: &[HopRow]) -> String {
    let mut s = String::from("one hop (publish → wake → receive), ping-pong between two threads\n");
    s.push_str("transport                       payload      bytes   p50 [µs]   p99 [µs]\n");
    for r in rows {
        s.push_str(&format!(
            "{:<30}  {:<10} {:>7}  {:>9.1}  {:>9.1}\n",
            r.transport, r.payload, r.bytes, r.p50_us, r.p99_us
        ));
    }
    s
}
