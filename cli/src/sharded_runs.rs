//! The sharded forms of `socnav eval` and `socnav ablate`, and `socnav merge` (see
//! [`crate::shard`]): each shard runs its slice of the episode list; the merge puts the
//! episodes back in the unsharded run's order and writes its files with the same writers.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use socnav_core::PipelineConfig;

use crate::ablate::{write_all, Experiment, VariantResult};
use crate::eval::{episode_jobs, episodes_csv, evaluate_jobs, summarize, EpisodeRow, Suite};
use crate::eval_outputs::write_outputs;
use crate::shard::{
    assign, episode_cost, files_hash, host_name, read_shards, write_shard, SavedEpisode, Shard, ShardManifest,
};
use crate::RunError;

fn absolute(p: &Path) -> Result<PathBuf, RunError> {
    std::fs::canonicalize(p).map_err(|e| RunError::Arguments(format!("{}: {e}", p.display())))
}

/// A write into `out` failed.
fn output_error(out: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Arguments(format!("writing into {}: {e}", out.display()))
}

fn now_s() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// The identity of an ablation: its file and every variant's effective configuration.
fn experiment_hash(exp: &Experiment) -> String {
    let mut text = exp.source.clone();
    for v in &exp.variants {
        text.push('\0');
        text.push_str(&v.config_text());
    }
    format!("{:016x}", crate::ablate::fnv1a64(&text))
}

/// `socnav eval PIPELINE --suite SUITE --shard I/N --out DIR`: returns the files written.
#[allow(clippy::too_many_arguments)]
pub fn eval_shard(
    pipeline_file: &Path,
    suite_file: &Path,
    episodes: Option<usize>,
    seed: u64,
    shard: Shard,
    out: &Path,
    progress: bool,
) -> Result<[PathBuf; 2], RunError> {
    let cfg = PipelineConfig::load(pipeline_file)?;
    let suite = Suite::load(suite_file)?;
    let jobs = episode_jobs(&suite, episodes, seed)?;
    let costs: Vec<f64> = jobs.iter().map(|(i, _)| episode_cost(&suite.scenarios[*i].0)).collect();
    let shard_of = assign(&costs, shard.count);
    let mine: Vec<(usize, u64)> =
        jobs.iter().zip(&shard_of).filter(|(_, s)| **s == shard.index).map(|(j, _)| *j).collect();
    let rows = evaluate_jobs(&cfg, &suite, &mine, progress)?;
    if rows.len() < mine.len() {
        return Err(RunError::Arguments("interrupted: this shard was not written".into()));
    }
    let (pipeline_file, suite_file) = (absolute(pipeline_file)?, absolute(suite_file)?);
    let manifest = ShardManifest {
        kind: "eval".into(),
        source_hash: files_hash(&[&pipeline_file, &suite_file])?,
        source_file: pipeline_file,
        suite_file: Some(suite_file),
        episodes,
        seed,
        shards: shard.count,
        index: shard.index,
        jobs: rows.len(),
        total_jobs: jobs.len(),
        out: out.to_owned(),
        git_commit: crate::git::commit(),
        host: host_name(),
        unix_time_s: now_s(),
    };
    write_shard(out, &manifest, &episodes_csv(&[(None, &rows)])).map_err(output_error(out))
}

/// The episodes of every variant of `exp`: (variant index, scenario index, seed).
fn ablation_jobs(exp: &Experiment) -> Result<Vec<(usize, usize, u64)>, RunError> {
    let jobs = episode_jobs(&exp.suite, exp.episodes, exp.seed)?;
    Ok((0..exp.variants.len()).flat_map(|v| jobs.iter().map(move |&(i, s)| (v, i, s))).collect())
}

/// `socnav ablate EXPERIMENT --shard I/N --out DIR`: returns the files written.
pub fn ablate_shard(
    experiment_file: &Path,
    shard: Shard,
    out: &Path,
    progress: bool,
) -> Result<[PathBuf; 2], RunError> {
    let exp = Experiment::load(experiment_file)?;
    let jobs = ablation_jobs(&exp)?;
    let costs: Vec<f64> = jobs.iter().map(|(_, i, _)| episode_cost(&exp.suite.scenarios[*i].0)).collect();
    let shard_of = assign(&costs, shard.count);
    let mut groups: Vec<(String, Vec<EpisodeRow>)> = Vec::new();
    let mut done = 0;
    for (v, variant) in exp.variants.iter().enumerate() {
        let mine: Vec<(usize, u64)> = jobs
            .iter()
            .zip(&shard_of)
            .filter(|((jv, _, _), s)| *jv == v && **s == shard.index)
            .map(|((_, i, s), _)| (*i, *s))
            .collect();
        if mine.is_empty() {
            continue;
        }
        let rows = evaluate_jobs(&variant.config, &exp.suite, &mine, progress)?;
        if rows.len() < mine.len() {
            return Err(RunError::Arguments("interrupted: this shard was not written".into()));
        }
        done += rows.len();
        groups.push((variant.name.clone(), rows));
    }
    let experiment_file = absolute(experiment_file)?;
    let manifest = ShardManifest {
        kind: "ablate".into(),
        source_hash: experiment_hash(&exp),
        source_file: experiment_file,
        suite_file: None,
        episodes: exp.episodes,
        seed: exp.seed,
        shards: shard.count,
        index: shard.index,
        jobs: done,
        total_jobs: jobs.len(),
        out: out.to_owned(),
        git_commit: crate::git::commit(),
        host: host_name(),
        unix_time_s: now_s(),
    };
    let refs: Vec<(Option<&str>, &[EpisodeRow])> =
        groups.iter().map(|(n, rows)| (Some(n.as_str()), rows.as_slice())).collect();
    write_shard(out, &manifest, &episodes_csv(&refs)).map_err(output_error(out))
}

/// `rows` sorted into the unsharded run's order, given each of its episodes' (variant,
/// scenario, seed) in that order; a row that is not one of them is an error.
fn in_run_order(
    out: &Path,
    rows: Vec<SavedEpisode>,
    run: impl Iterator<Item = (Option<String>, String, u64)>,
) -> Result<Vec<SavedEpisode>, RunError> {
    let position: HashMap<_, usize> = run.enumerate().map(|(k, key)| (key, k)).collect();
    let mut placed = rows
        .into_iter()
        .map(|row| {
            let key = (row.0.clone(), row.1.scenario.clone(), row.1.seed);
            let k = position.get(&key).copied().ok_or_else(|| {
                RunError::Arguments(format!(
                    "{}: episode {:?} {} seed {} is not one of this run's",
                    out.display(),
                    key.0,
                    key.1,
                    key.2
                ))
            })?;
            Ok((k, row))
        })
        .collect::<Result<Vec<_>, RunError>>()?;
    placed.sort_by_key(|(k, _)| *k);
    Ok(placed.into_iter().map(|(_, row)| row).collect())
}

/// `socnav merge DIR`: checks the shards and writes the unsharded run's files; returns them.
pub fn merge(out: &Path) -> Result<Vec<PathBuf>, RunError> {
    let (m, rows) = read_shards(out)?;
    let changed = |what: &Path| {
        RunError::Arguments(format!(
            "{} changed since the shards ran (its hash differs from their manifests); rerun them",
            what.display()
        ))
    };
    match m.kind.as_str() {
        "eval" => {
            let suite_file = m.suite_file.clone().unwrap_or_default();
            if files_hash(&[&m.source_file, &suite_file])? != m.source_hash {
                return Err(changed(&m.source_file));
            }
            let cfg = PipelineConfig::load(&m.source_file)?;
            let suite = Suite::load(&suite_file)?;
            let jobs = episode_jobs(&suite, m.episodes, m.seed)?;
            let keys = jobs.iter().map(|(i, s)| (None, suite.scenarios[*i].0.scenario.name.clone(), *s));
            let rows: Vec<EpisodeRow> = in_run_order(out, rows, keys)?.into_iter().map(|(_, r)| r).collect();
            write_outputs(out, &cfg.pipeline.name, &suite.name, &rows).map_err(output_error(out))
        }
        "ablate" => {
            let exp = Experiment::load(&m.source_file)?;
            if experiment_hash(&exp) != m.source_hash {
                return Err(changed(&m.source_file));
            }
            let jobs = ablation_jobs(&exp)?;
            let keys = jobs.iter().map(|(v, i, s)| {
                (Some(exp.variants[*v].name.clone()), exp.suite.scenarios[*i].0.scenario.name.clone(), *s)
            });
            let placed = in_run_order(out, rows, keys)?;
            let results: Vec<VariantResult> = exp
                .variants
                .iter()
                .map(|v| {
                    let rows: Vec<EpisodeRow> = placed
                        .iter()
                        .filter(|(variant, _)| variant.as_deref() == Some(v.name.as_str()))
                        .map(|(_, r)| r.clone())
                        .collect();
                    let summary = summarize(&rows);
                    VariantResult { name: v.name.clone(), config_hash: v.config_hash(), rows, summary }
                })
                .collect();
            write_all(out, &exp, &results).map_err(output_error(out))
        }
        other => Err(RunError::Arguments(format!("{}: unknown shard kind `{other}`", out.display()))),
    }
}
