//! `socnav bench --recording`: what recording costs — file size and write time of a 10 000-frame
//! episode with 20 people as JSON Lines, MCAP with zstd chunks and MCAP uncompressed, and the
//! overhead of `socnav eval --record-dir` on evaluation throughput (32 circle-crossing episodes
//! a round, in pairs with and without, 2 × rounds + 1 pairs). Figures, not assertions; rounds
//! interleaved, medians printed.
//!
//! The long episode is the default pipeline's circle crossing with 20 people, recorded with the
//! stages' outputs (forecasts, plan, scan at every tick, as `--record` keeps them), its frames
//! repeated (times shifted) until there are 10 000: real content at the length asked for.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::PipelineConfig;
use socnav_sim::episode::{run_episode_recorded, EpisodeOptions, RecordDetail};
use socnav_sim::metrics::SocialMetrics;
use socnav_sim::{Recording, Scenario};

use crate::bench::circle_crossing_with;
use crate::eval::{evaluate_recorded, Suite};
use crate::{builtin_registry, RunError, DEFAULT_PIPELINE_TOML, DEFAULT_SCENARIO_TOML};

/// One way of writing the long recording.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FormatRow {
    /// `jsonl`, `mcap-zstd` or `mcap-none`.
    pub format: String,
    /// File size, MB.
    pub size_mb: f64,
    /// Write time, median over the rounds, ms.
    pub write_ms: f64,
}

/// Everything `--recording` measures.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RecordingBench {
    /// Frames of the long recording.
    pub frames: usize,
    /// People per frame.
    pub pedestrians: usize,
    /// One row per format.
    pub formats: Vec<FormatRow>,
    /// Episodes per evaluation round.
    pub eval_episodes: usize,
    /// `socnav eval` without recording, episodes per second (median).
    pub eval_plain_eps: f64,
    /// `socnav eval --record-dir` (an MCAP per episode), episodes per second (median).
    pub eval_recorded_eps: f64,
    /// How much slower recording makes the evaluation, %: the median over the pairs of runs.
    pub eval_overhead_pct: f64,
    /// Each pair's overhead, %, in the order run.
    pub eval_overhead_pct_pairs: Vec<f64>,
    /// The same cost timed inside each episode's worker thread: the time writing its MCAP as
    /// a share of the time running it (with its stages kept), %, over all rounds' episodes.
    /// Both are timed moments apart on one thread, so a slow spell of this machine, which
    /// moves the A/B figure above by ±10 %, hits both alike.
    pub eval_write_share_pct: f64,
    /// How much longer running an episode takes when it keeps its stages' outputs at every tick
    /// (as a recorded one does) than when it keeps only the motion, %: timed in the same thread,
    /// the two runs of each episode moments apart.
    pub eval_stages_kept_pct: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The long recording: one episode with `people`, recorded with its stages, repeated to `frames`.
fn long_recording(people: usize, frames: usize) -> Result<Recording, RunError> {
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let scenario = circle_crossing_with(&base, people);
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let mut exec = socnav_core::Executor::from_config(&cfg, &builtin_registry())?;
    let episode =
        run_episode_recorded(&scenario, &mut exec, EpisodeOptions { seed: 1 }, RecordDetail::Stages)?;
    let source = episode.recording;
    let span_s = source.frames.last().map_or(0.0, |f| f.t_s) + source.header.dt_s;
    let mut rec = Recording { header: source.header.clone(), frames: Vec::with_capacity(frames) };
    for k in 0..frames {
        let lap = k / source.frames.len();
        let mut f = source.frames[k % source.frames.len()].clone();
        f.t_s += lap as f64 * span_s;
        rec.frames.push(f);
    }
    Ok(rec)
}

/// Runs the benchmark with `rounds` interleaved rounds, writing its files under `dir`.
pub fn run(rounds: usize, dir: &Path) -> Result<RecordingBench, RunError> {
    let io = |e: String| RunError::Arguments(e);
    std::fs::create_dir_all(dir).map_err(|e| io(format!("{}: {e}", dir.display())))?;
    let (people, frames) = (20, 10_000);
    let rec = long_recording(people, frames)?;
    let formats: [(&str, &str, Option<mcap::Compression>); 3] = [
        ("jsonl", "long.jsonl", None),
        ("mcap-zstd", "long.mcap", Some(mcap::Compression::Zstd)),
        ("mcap-none", "long-raw.mcap", None),
    ];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); formats.len()];
    for _ in 0..rounds.max(1) {
        for (k, (name, file, compression)) in formats.iter().enumerate() {
            let path = dir.join(file);
            let t = Instant::now();
            if *name == "jsonl" {
                rec.write_jsonl(&path).map_err(|e| io(e.to_string()))?;
            } else {
                crate::mcap_recording::write_mcap_compressed(&rec, &[], &path, *compression)
                    .map_err(|e| io(e.to_string()))?;
            }
            times[k].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let formats = formats
        .iter()
        .zip(times)
        .map(|((name, file, _), t)| {
            let size = std::fs::metadata(dir.join(file)).map(|m| m.len()).unwrap_or(0);
            FormatRow { format: (*name).into(), size_mb: size as f64 / 1e6, write_ms: median(t) }
        })
        .collect();

    // Evaluation throughput with and without an MCAP per episode, interleaved.
    let cfg = PipelineConfig::parse(Path::new("configs/pipelines/default.toml"), DEFAULT_PIPELINE_TOML)?;
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let episodes = 32;
    let suite = Suite { name: "bench".into(), scenarios: vec![(base, episodes)] };
    let jobs: Vec<(usize, u64)> = (1..=episodes as u64).map(|s| (0, s)).collect();
    let (mut plain, mut recorded, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let record_dir = dir.join("eval");
    let time_eps = |record: Option<&Path>| -> Result<f64, RunError> {
        let t = Instant::now();
        evaluate_recorded(&cfg, &suite, &jobs, false, record)?;
        Ok(jobs.len() as f64 / t.elapsed().as_secs_f64())
    };
    // Pairs of runs, which one goes first alternating, so that neither gains from the order;
    // the overhead is the median of the pairs' ratios (a slow spell of the machine hits both).
    for round in 0..(2 * rounds + 1).max(1) {
        let (p, r) = if round % 2 == 0 {
            let p = time_eps(None)?;
            (p, time_eps(Some(&record_dir))?)
        } else {
            let r = time_eps(Some(&record_dir))?;
            (time_eps(None)?, r)
        };
        plain.push(p);
        recorded.push(r);
        ratios.push(p / r);
    }
    let (write_share_pct, stages_kept_pct) =
        write_share_pct(&cfg, &suite.scenarios[0].0, &jobs, rounds, &record_dir)?;
    let pairs_pct: Vec<f64> = ratios.iter().map(|r| (r - 1.0) * 100.0).collect();
    let overhead_pct = (median(ratios) - 1.0) * 100.0;
    let (plain, recorded) = (median(plain), median(recorded));
    Ok(RecordingBench {
        frames,
        pedestrians: people,
        formats,
        eval_episodes: jobs.len(),
        eval_plain_eps: plain,
        eval_recorded_eps: recorded,
        eval_overhead_pct: overhead_pct,
        eval_overhead_pct_pairs: pairs_pct,
        eval_write_share_pct: write_share_pct,
        eval_stages_kept_pct: stages_kept_pct,
    })
}

/// Each episode of `jobs` run with its stages kept and written as MCAP under `dir`, on every
/// core as `socnav eval` runs them, `rounds` times: the time writing as a share of the time
/// running, %; and, each episode also run unrecorded just before, how much longer keeping the
/// stages makes running it, %. The write is timed as `socnav eval --record-dir` pays for it:
/// its metrics are computed beforehand, as every evaluated episode's are, and handed to the
/// writer.
fn write_share_pct(
    cfg: &PipelineConfig,
    scenario: &Scenario,
    jobs: &[(usize, u64)],
    rounds: usize,
    dir: &Path,
) -> Result<(f64, f64), RunError> {
    use rayon::prelude::*;
    let registry = builtin_registry();
    let (mut run_s, mut write_s, mut motion_s) = (0.0, 0.0, 0.0);
    for _ in 0..rounds.max(1) {
        let times: Result<Vec<(f64, f64, f64)>, RunError> = jobs
            .par_iter()
            .map_init(
                || socnav_core::Executor::from_config(cfg, &registry),
                |exec, &(_, seed)| {
                    let exec = exec.as_mut().map_err(|e| RunError::Arguments(e.to_string()))?;
                    // The same episode as `socnav eval` runs it unrecorded (the motion only).
                    let t = Instant::now();
                    let plain =
                        run_episode_recorded(scenario, exec, EpisodeOptions { seed }, RecordDetail::Motion)?;
                    std::hint::black_box(SocialMetrics::with_episode_metrics(
                        &plain.recording,
                        &plain.metrics,
                    ));
                    let motion = t.elapsed().as_secs_f64();
                    let t = Instant::now();
                    let o =
                        run_episode_recorded(scenario, exec, EpisodeOptions { seed }, RecordDetail::Stages)?;
                    // The metrics as `socnav eval` computes them, recording or not: part of the
                    // run, not of the write.
                    let metrics = SocialMetrics::with_episode_metrics(&o.recording, &o.metrics);
                    let ran = t.elapsed().as_secs_f64();
                    let t = Instant::now();
                    crate::mcap_recording::write_mcap_with_metrics(
                        &o.recording,
                        &metrics,
                        &[],
                        &dir.join(format!("share_{seed}.mcap")),
                    )
                    .map_err(|e| RunError::Arguments(e.to_string()))?;
                    Ok((ran, t.elapsed().as_secs_f64(), motion))
                },
            )
            .collect();
        for (r, w, m) in times? {
            run_s += r;
            write_s += w;
            motion_s += m;
        }
    }
    Ok((write_s / run_s * 100.0, (run_s / motion_s - 1.0) * 100.0))
}

/// The figures as text.
pub fn to_text(b: &RecordingBench) -> String {
    let mut s = format!("a {}-frame episode with {} people (stages recorded):\n", b.frames, b.pedestrians);
    s += "format      size (MB)   write (ms, median)\n";
    for r in &b.formats {
        s += &format!("{:<11} {:>9.1}   {:>10.0}\n", r.format, r.size_mb, r.write_ms);
    }
    s += &format!(
        "socnav eval, {} circle-crossing episodes: {:.1} episodes/s plain, {:.1} with --record-dir (an MCAP each): {:+.1} % time\n",
        b.eval_episodes, b.eval_plain_eps, b.eval_recorded_eps, b.eval_overhead_pct
    );
    let pairs: Vec<String> = b.eval_overhead_pct_pairs.iter().map(|p| format!("{p:+.1}")).collect();
    s += &format!("  (the median of {} pairs run in turn, %: {})\n", pairs.len(), pairs.join(" "));
    s += &format!(
        "  timed inside each episode's thread: writing its MCAP takes {:.1} % of the time running it\n",
        b.eval_write_share_pct
    );
    s += &format!(
        "  and keeping its stages' outputs at every tick makes running it {:+.1} % longer\n",
        b.eval_stages_kept_pct
    );
    s
}
