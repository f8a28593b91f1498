//! `socnav perception-eval`: a perception stage scored against simulator truth — the `lidar`
//! plugin by default, or any perception stage (`--pipeline FILE`: its `[perception]` table,
//! built through the registry, so a third party's plugin or library is scored the same way).
//!
//! The robot drives under the default pipeline (so every variant sees the same kind of
//! episode) while the perception under test runs on the same observations. Each tick its
//! confirmed tracks are matched to the true people (greedy nearest first, within
//! `match_m`). Counted over all ticks: true positives, false positives (tracks without a
//! person), misses (people within lidar range without a track — occluded people included, as
//! MOTA does), and
//! identity switches (a person matched to another track id than last time).
//! MOTA = 1 − (misses + false positives + switches) / people-ticks (Bernardin & Stiefelhagen
//! 2008); RMSEs are over matched pairs.
//!
//! Occlusion apart: a person is *visible* in a scan when at least two of its returns end on
//! them ([`socnav_perception_lidar::occlusion::returns_on`]), *occluded* otherwise; recall is
//! also reported for each (what a detector can be asked for is the first; the second says
//! how well tracks coast behind others). Continuity: a *fragmentation* is a tick at which a
//! person who had a track the tick before has none (Li, Huang & Nevatia 2009); track length
//! is the time from a confirmed track's first to last report.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::{
    kind, Board, Executor, Observation, Perceived, PipelineConfig, StageConfig, StageKind, VelocityCmd,
};
use socnav_perception_lidar::occlusion::returns_on;
use socnav_sim::episode::steps_per_tick;
use socnav_sim::{Scenario, World};

use crate::{builtin_registry, RunError, DEFAULT_PIPELINE_TOML};

/// The scores of one variant.
#[derive(Clone, Debug, Serialize)]
pub struct PerceptionScores {
    /// Most people in the scene at once.
    pub people: usize,
    /// Lidar range noise σ, m.
    pub noise_std_m: f64,
    /// Lidar beams.
    pub beams: usize,
    /// Ticks scored.
    pub ticks: usize,
    /// Σ over ticks of the people present.
    pub people_ticks: usize,
    /// Matched pairs.
    pub true_positives: usize,
    /// Tracks without a person.
    pub false_positives: usize,
    /// People without a track.
    pub misses: usize,
    /// Identity switches.
    pub id_switches: usize,
    /// TP / (TP + FP).
    pub precision: f64,
    /// TP / (TP + misses).
    pub recall: f64,
    /// Multiple-object tracking accuracy.
    pub mota: f64,
    /// Position RMSE of matched pairs, m.
    pub position_rmse_m: f64,
    /// Velocity RMSE of matched pairs, m/s.
    pub velocity_rmse_mps: f64,
    /// Σ over ticks of the people visible to the lidar (see the module docs).
    pub visible_people_ticks: usize,
    /// Σ over ticks of the people in range but hidden from it.
    pub occluded_people_ticks: usize,
    /// Recall over visible people.
    pub recall_visible: f64,
    /// Recall over occluded people (tracks coasting behind others).
    pub recall_occluded: f64,
    /// Times a person who had a track lost it.
    pub fragmentations: usize,
    /// Confirmed tracks reported.
    pub tracks: usize,
    /// Mean time from a confirmed track's first to last report, s.
    pub mean_track_length_s: f64,
    /// Mean perception time per scan, µs.
    pub scan_mean_us: f64,
    /// 99th-percentile perception time per scan, µs.
    pub scan_p99_us: f64,
}

/// Evaluates a perception stage on `scenario` over `seeds`: `perception` is a stage table (a
/// built-in plugin, a third party's, or a `library = "…"`), built through the registry;
/// `None` is the `lidar` plugin with default parameters, told the sensor's noise.
pub fn evaluate(
    perception: Option<&StageConfig>,
    base: &Scenario,
    people: Option<usize>,
    noise_std_m: f64,
    beams: Option<usize>,
    seeds: &[u64],
    match_m: f64,
) -> Result<PerceptionScores, RunError> {
    let mut scenario = base.clone();
    scenario.lidar.noise_std_m = noise_std_m;
    if let Some(b) = beams {
        scenario.lidar.beams = b.min(socnav_core::MAX_BEAMS);
    }
    if let (Some(n), Some(c)) = (people, scenario.pedestrians.circle.as_mut()) {
        c.count = n;
        c.radius_m = (0.3 * n as f64).max(c.radius_m);
        let r = c.radius_m;
        scenario.robot.start = [0.0, -r];
        scenario.robot.goal = [0.0, r];
    }
    let registry = builtin_registry();
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    // The perception is told its sensor's noise, as a robot's configuration would be.
    let lidar_cfg = StageConfig::from_toml_str(
        StageKind::Perception,
        &format!(
            "plugin = \"lidar\"\nrange_sigma_m = {:?}\nmax_range_m = {:?}",
            noise_std_m.max(0.01),
            scenario.lidar.range_max_m
        ),
        cfg.info(),
    )?;
    let mut lidar = registry.build::<kind::Perception>(perception.unwrap_or(&lidar_cfg))?;
    let mut exec = Executor::from_config(&cfg, &registry)?;
    let every = steps_per_tick(cfg.pipeline.rate_hz, &scenario)?;
    let mut obs = Box::<Observation>::default();
    let mut out = Box::<Perceived>::default();
    let (mut ticks, mut people_ticks, mut tp, mut fp, mut misses, mut switches) = (0, 0, 0, 0, 0, 0);
    let (mut pos_sq, mut vel_sq) = (0.0, 0.0);
    let mut times_us = Vec::new();
    let mut n_people = 0;
    let (mut visible_ticks, mut occluded_ticks, mut tp_visible, mut tp_occluded, mut fragmentations) =
        (0, 0, 0, 0, 0);
    let mut track_lengths_s: Vec<f64> = Vec::new();
    for &seed in seeds {
        let mut world = World::new(&scenario, seed)?;
        exec.reset();
        lidar.reset();
        let mut last_match: std::collections::HashMap<u32, u32> = Default::default();
        let mut tracked_last_tick: std::collections::HashMap<u32, bool> = Default::default();
        let mut track_life_s: std::collections::BTreeMap<u32, (f64, f64)> = Default::default();
        let mut cmd = VelocityCmd::ZERO;
        for step in 0..scenario.max_steps() {
            if step % every == 0 {
                world.observe(&mut obs);
                cmd = exec.tick(&obs).cmd;
                let t = Instant::now();
                lidar.step(&Board::new(&obs), &mut out)?;
                times_us.push(t.elapsed().as_secs_f64() * 1e6);
                // People within the lidar's range are expected (occluded ones included).
                let robot = obs.robot.pose.position;
                let truth: Vec<_> = obs
                    .ground_truth_agents
                    .as_slice()
                    .iter()
                    .filter(|g| g.position.distance(robot) <= scenario.lidar.range_max_m)
                    .copied()
                    .collect();
                let truth = truth.as_slice();
                n_people = n_people.max(obs.ground_truth_agents.len());
                let tracks = out.tracks.as_slice();
                let now_s = obs.robot.time_s;
                for t in tracks {
                    track_life_s.entry(t.id).and_modify(|(_, last)| *last = now_s).or_insert((now_s, now_s));
                }
                let visible: Vec<bool> = truth
                    .iter()
                    .map(|g| returns_on(&obs.scan, obs.robot.pose, g.position, g.radius_m) >= 2)
                    .collect();
                ticks += 1;
                people_ticks += truth.len();
                visible_ticks += visible.iter().filter(|v| **v).count();
                occluded_ticks += visible.iter().filter(|v| !**v).count();
                let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
                for (gi, g) in truth.iter().enumerate() {
                    for (ti, t) in tracks.iter().enumerate() {
                        let d = g.position.distance(t.position);
                        if d <= match_m {
                            pairs.push((d, gi, ti));
                        }
                    }
                }
                pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
                let (mut g_used, mut t_used) = (vec![false; truth.len()], vec![false; tracks.len()]);
                for (d, gi, ti) in pairs {
                    if g_used[gi] || t_used[ti] {
                        continue;
                    }
                    g_used[gi] = true;
                    t_used[ti] = true;
                    tp += 1;
                    if visible[gi] {
                        tp_visible += 1;
                    } else {
                        tp_occluded += 1;
                    }
                    pos_sq += d * d;
                    vel_sq += (truth[gi].velocity - tracks[ti].velocity).norm_squared();
                    if let Some(prev) = last_match.insert(truth[gi].id, tracks[ti].id) {
                        if prev != tracks[ti].id {
                            switches += 1;
                        }
                    }
                }
                for (g, &tracked) in truth.iter().zip(&g_used) {
                    if tracked_last_tick.insert(g.id, tracked) == Some(true) && !tracked {
                        fragmentations += 1;
                    }
                }
                misses += g_used.iter().filter(|u| !**u).count();
                fp += t_used.iter().filter(|u| !**u).count();
            }
            world.step(&cmd);
            if world.robot_at_goal() {
                break;
            }
        }
        track_lengths_s.extend(track_life_s.values().map(|(first, last)| last - first));
    }
    let ratio = |a: usize, b: usize| if b == 0 { f64::NAN } else { a as f64 / b as f64 };
    let mean = times_us.iter().sum::<f64>() / times_us.len().max(1) as f64;
    times_us.sort_by(f64::total_cmp);
    let p99 = crate::bench::percentile(&times_us, 0.99);
    Ok(PerceptionScores {
        people: n_people,
        noise_std_m,
        beams: scenario.lidar.beams,
        ticks,
        people_ticks,
        true_positives: tp,
        false_positives: fp,
        misses,
        id_switches: switches,
        precision: ratio(tp, tp + fp),
        recall: ratio(tp, tp + misses),
        mota: 1.0 - ratio(misses + fp + switches, people_ticks),
        position_rmse_m: (pos_sq / tp.max(1) as f64).sqrt(),
        velocity_rmse_mps: (vel_sq / tp.max(1) as f64).sqrt(),
        visible_people_ticks: visible_ticks,
        occluded_people_ticks: occluded_ticks,
        recall_visible: ratio(tp_visible, visible_ticks),
        recall_occluded: ratio(tp_occluded, occluded_ticks),
        fragmentations,
        tracks: track_lengths_s.len(),
        mean_track_length_s: track_lengths_s.iter().sum::<f64>() / track_lengths_s.len().max(1) as f64,
        scan_mean_us: mean,
        scan_p99_us: p99,
    })
}

/// The rows as a table.
pub fn to_text(scenario: &str, rows: &[PerceptionScores]) -> String {
    let mut s = format!("lidar perception vs simulator truth · {scenario}\n");
    s.push_str("people  noise[m]  beams  precision  recall  visible  occluded   MOTA  IDsw  frag  track[s]  pos RMSE[m]  vel RMSE[m/s]  scan mean/p99 [µs]\n");
    for r in rows {
        s.push_str(&format!(
            "{:>6}  {:>8.3}  {:>5}  {:>9.3}  {:>6.3}  {:>7.3}  {:>8.3}  {:>5.3}  {:>4}  {:>4}  {:>8.1}  {:>11.3}  {:>13.3}  {:>8.0} / {:.0}\n",
            r.people,
            r.noise_std_m,
            r.beams,
            r.precision,
            r.recall,
            r.recall_visible,
            r.recall_occluded,
            r.mota,
            r.id_switches,
            r.fragmentations,
            r.mean_track_length_s,
            r.position_rmse_m,
            r.velocity_rmse_mps,
            r.scan_mean_us,
            r.scan_p99_us
        ));
    }
    s
}
