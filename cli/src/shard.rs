//! Sharded runs, for sweeps beyond one machine: `socnav eval … --shard I/N` and `socnav ablate …
//! --shard I/N` run the I-th of N deterministic slices of the episode list, balanced by each
//! episode's estimated cost, and write `DIR/shards/I.csv` (the episodes, as `episodes.csv`
//! writes them) and `DIR/shards/I.json` (the shard's manifest: the run's file hashes, git
//! commit, seeds, host, time). `socnav merge DIR` checks that every shard is there and from the
//! same run, and writes exactly the files the unsharded run writes.
//!
//! Cost of an episode: its simulated steps × (1 + its most people) — what a step costs grows
//! with the crowd; a slow variant (TEB, a learned stage) is slow on all its episodes alike. The
//! slices are filled longest first, each episode to the least loaded shard (ties: the lower
//! index), so the same list and N always give the same slices.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use socnav_sim::metrics::SocialMetrics;
use socnav_sim::Scenario;

use crate::eval::EpisodeRow;
use crate::RunError;

/// `I/N`: the I-th (from 0) of N shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which, from 0.
    pub index: usize,
    /// How many.
    pub count: usize,
}

/// Most shards a run may be cut into.
pub const MAX_SHARDS: usize = 100_000;

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: expected I/N with 0 ≤ I < N ≤ {MAX_SHARDS}, e.g. 0/8");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) =
            (i.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// Estimated cost of an episode of `scenario` (see the module docs).
pub fn episode_cost(scenario: &Scenario) -> f64 {
    let people = scenario.pedestrian_count().max(
        scenario.pedestrians.replay.as_ref().map_or(0, |r| r.tracks.0.as_ref().map_or(0, |t| t.most_at_once)),
    );
    scenario.max_steps() as f64 * (1 + people) as f64
}

/// The shard of each job: longest first, each to the least loaded shard.
pub fn assign(costs: &[f64], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; count.max(1)];
    let mut shard_of = vec![0; costs.len()];
    for job in order {
        let (least, _) =
            load.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(&b.0))).expect("≥ 1 shard");
        shard_of[job] = least;
        load[least] += costs[job];
    }
    shard_of
}

/// What one shard was: written beside its episodes, checked by `socnav merge`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ShardManifest {
    /// `eval` or `ablate`.
    pub kind: String,
    /// The pipeline (eval) or experiment (ablate) file, absolute.
    pub source_file: PathBuf,
    /// The suite file (eval), absolute.
    pub suite_file: Option<PathBuf>,
    /// FNV-1a 64 of the source file's text (and the suite's).
    pub source_hash: String,
    /// `--episodes` (eval).
    pub episodes: Option<usize>,
    /// First seed (eval's `--seed`).
    pub seed: u64,
    /// N.
    pub shards: usize,
    /// I.
    pub index: usize,
    /// Episodes in this shard.
    pub jobs: usize,
    /// Episodes in the whole run.
    pub total_jobs: usize,
    /// The output folder the run was given (ablate's manifest names it).
    pub out: PathBuf,
    /// `git rev-parse HEAD` where it ran.
    pub git_commit: String,
    /// Where it ran.
    pub host: String,
    /// When it finished, s since the Unix epoch.
    pub unix_time_s: u64,
}

impl ShardManifest {
    /// The fields every shard of one run shares.
    fn run_identity(&self) -> impl PartialEq + std::fmt::Debug + '_ {
        (
            &self.kind,
            &self.source_file,
            &self.suite_file,
            &self.source_hash,
            self.episodes,
            self.seed,
            self.shards,
            self.total_jobs,
            &self.git_commit,
        )
    }
}

/// FNV-1a 64 of the texts of `files`, in order, as 16 hex digits.
pub fn files_hash(files: &[&Path]) -> Result<String, RunError> {
    let mut text = String::new();
    for f in files {
        text.push_str(
            &std::fs::read_to_string(f).map_err(|e| RunError::Arguments(format!("{}: {e}", f.display())))?,
        );
        text.push('\0');
    }
    Ok(format!("{:016x}", crate::ablate::fnv1a64(&text)))
}

/// The folder shards are written to.
pub fn shard_dir(out: &Path) -> PathBuf {
    out.join("shards")
}

/// Writes shard `m.index`'s episodes (`csv`, as episodes.csv) and manifest; returns both paths.
pub fn write_shard(out: &Path, m: &ShardManifest, csv: &str) -> std::io::Result<[PathBuf; 2]> {
    let dir = shard_dir(out);
    std::fs::create_dir_all(&dir)?;
    let (rows, manifest) = (dir.join(format!("{}.csv", m.index)), dir.join(format!("{}.json", m.index)));
    std::fs::write(&rows, csv)?;
    std::fs::write(&manifest, serde_json::to_string_pretty(m).map_err(std::io::Error::other)?)?;
    Ok([rows, manifest])
}

/// This machine's name, for the manifest.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_owned())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown".into())
}

/// One saved episode and the variant it belongs to (`None` in an `eval` run).
pub type SavedEpisode = (Option<String>, EpisodeRow);

/// Every shard's manifest and episodes (`variant` is the first column where there is one), in
/// shard order, after checking that all N are present and from the same run.
pub fn read_shards(out: &Path) -> Result<(ShardManifest, Vec<SavedEpisode>), RunError> {
    let dir = shard_dir(out);
    let err = |m: String| RunError::Arguments(m);
    let first: ShardManifest = read_manifest(&dir.join("0.json"))?;
    let mut rows = Vec::new();
    let mut jobs = 0;
    let mut missing = Vec::new();
    for i in 0..first.shards {
        let path = dir.join(format!("{i}.json"));
        if !path.is_file() || !dir.join(format!("{i}.csv")).is_file() {
            missing.push(i.to_string());
            continue;
        }
        let m = read_manifest(&path)?;
        if m.run_identity() != first.run_identity() || m.index != i {
            return Err(err(format!(
                "{}: shard {i} is from another run than shard 0 ({:?} vs {:?})",
                path.display(),
                m.run_identity(),
                first.run_identity()
            )));
        }
        let shard_rows = read_rows(&dir.join(format!("{i}.csv")))?;
        if shard_rows.len() != m.jobs {
            return Err(err(format!(
                "{}: {} episodes where its manifest says {} (an unfinished shard?)",
                dir.join(format!("{i}.csv")).display(),
                shard_rows.len(),
                m.jobs
            )));
        }
        jobs += m.jobs;
        rows.extend(shard_rows);
    }
    if !missing.is_empty() {
        return Err(err(format!(
            "{}: shard{} {} of {} missing; run them (`--shard I/{}`) before merging",
            dir.display(),
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            first.shards,
            first.shards
        )));
    }
    if jobs != first.total_jobs {
        return Err(err(format!(
            "{}: the shards hold {jobs} episodes of {}",
            dir.display(),
            first.total_jobs
        )));
    }
    Ok((first, rows))
}

fn read_manifest(path: &Path) -> Result<ShardManifest, RunError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        RunError::Arguments(format!("{}: {e} (not a sharded run's output folder?)", path.display()))
    })?;
    serde_json::from_str(&text).map_err(|e| RunError::Arguments(format!("{}: {e}", path.display())))
}

/// The episodes of one shard file.
fn read_rows(path: &Path) -> Result<Vec<SavedEpisode>, RunError> {
    let bad = |m: String| RunError::Arguments(format!("{}: {m}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let with_variant = header.get(0) == Some("variant");
    let first_metric = if with_variant { 4 } else { 3 };
    let expected: Vec<&str> = SocialMetrics::NAMES.to_vec();
    let metrics: Vec<&str> = header.iter().skip(first_metric).collect();
    if metrics != expected {
        return Err(bad("its columns are not socnav's episodes.csv columns".into()));
    }
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let field = |i: usize| record.get(i).unwrap_or_default();
        let line = |m: String| bad(format!("row {}: {m}", k + 1));
        let off = first_metric - 3;
        let seed = field(off + 1).parse::<u64>().map_err(|e| line(format!("seed: {e}")))?;
        let faults = field(off + 2).parse::<usize>().map_err(|e| line(format!("faults: {e}")))?;
        let mut values = [0.0; SocialMetrics::NAMES.len()];
        for (j, v) in values.iter_mut().enumerate() {
            *v = field(first_metric + j).parse::<f64>().map_err(|e| line(format!("{}: {e}", expected[j])))?;
        }
        let row = EpisodeRow {
            scenario: field(off).to_owned(),
            seed,
            faults,
            metrics: SocialMetrics::from_values(values),
        };
        rows.push((with_variant.then(|| field(0).to_owned()), row));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["8/8", "1/0", "x/2", "3", "-1/4"] {
            assert!(bad.parse::<Shard>().unwrap_err().contains("I/N"), "{bad}");
        }
    }

    #[test]
    fn longest_first_balances_the_load_deterministically() {
        // One long job and many short ones: the long one alone, the rest spread.
        let costs = [10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let shard_of = assign(&costs, 2);
        assert_eq!(shard_of[0], 0);
        let load =
            |s: usize| costs.iter().zip(&shard_of).filter(|(_, &k)| k == s).map(|(c, _)| c).sum::<f64>();
        assert_eq!((load(0), load(1)), (10.0, 10.0));
        assert_eq!(assign(&costs, 2), shard_of, "the same list gives the same slices");
        // By count alone the first shard would have held 6 jobs, 15 units.
        assert_eq!(assign(&[1.0; 5], 5), vec![0, 1, 2, 3, 4]);
    }
}
