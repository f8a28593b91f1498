//! `socnav eval`: a pipeline over a scenario suite, in parallel, with every social metric.
//!
//! A suite file names scenarios and episodes per scenario; episode *i* of a scenario uses seed
//! `seed + i`. Episodes run on all cores (rayon), each worker with its own pipeline instance,
//! reset per episode; results are ordered by (scenario, seed), so the numbers do not depend on
//! the thread count. Per metric and scenario the summary gives the mean and a 95 % confidence
//! interval, `t_{0.975, n−1}·s/√n` (Student's t), over the episodes where the metric is defined
//! (`time_to_goal_s` only where the goal was reached, for example).

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;
use socnav_core::{Executor, PipelineConfig};
use socnav_sim::episode::{run_episode_recorded, EpisodeOptions, RecordDetail};
use socnav_sim::metrics::SocialMetrics;

use crate::{builtin_registry, RunError};

pub use socnav_sim::suite::Suite;

/// One episode's result.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EpisodeRow {
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Stage faults during the episode.
    pub faults: usize,
    /// Every metric.
    pub metrics: SocialMetrics,
}

/// Mean and 95 % CI half-width of one metric.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Half-width of the 95 % confidence interval.
    pub ci95: f64,
    /// Episodes where the metric is defined.
    pub n: usize,
}

/// Student's t_{0.975, df} for df = 1…30; 1.96 beyond.
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
        2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
        2.045, 2.042,
    ];
    if df == 0 {
        f64::NAN
    } else {
        T.get(df - 1).copied().unwrap_or(1.96)
    }
}

/// Mean and CI of the defined (non-NaN) values.
pub fn stat(values: impl Iterator<Item = f64>) -> Stat {
    let v: Vec<f64> = values.filter(|x| !x.is_nan()).collect();
    let n = v.len();
    if n == 0 {
        return Stat { mean: f64::NAN, ci95: f64::NAN, n };
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let ci95 = if n > 1 {
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        t975(n - 1) * (var / n as f64).sqrt()
    } else {
        f64::NAN
    };
    Stat { mean, ci95, n }
}

/// Per scenario (and `"all"`), per metric.
pub type Summary = BTreeMap<String, BTreeMap<String, Stat>>;

/// Summarises rows by scenario and overall.
pub fn summarize(rows: &[EpisodeRow]) -> Summary {
    let mut groups: BTreeMap<String, Vec<&EpisodeRow>> = BTreeMap::new();
    for r in rows {
        groups.entry(r.scenario.clone()).or_default().push(r);
        groups.entry("all".into()).or_default().push(r);
    }
    groups
        .into_iter()
        .map(|(name, rs)| {
            let per = SocialMetrics::NAMES
                .iter()
                .enumerate()
                .map(|(i, m)| ((*m).to_owned(), stat(rs.iter().map(|r| r.metrics.values()[i]))))
                .collect();
            (name, per)
        })
        .collect()
}

/// Runs `pipeline` over `suite`: `episodes` overrides the suite's counts, seeds start at
/// `seed`. `progress` reports on stderr how far it got (`crate::progress`).
pub fn evaluate(
    pipeline: &PipelineConfig,
    suite: &Suite,
    episodes: Option<usize>,
    seed: u64,
    progress: bool,
) -> Result<Vec<EpisodeRow>, RunError> {
    let jobs = episode_jobs(suite, episodes, seed)?;
    evaluate_jobs(pipeline, suite, &jobs, progress)
}

/// Runs `pipeline` on the episodes `jobs` (scenario index into `suite`, seed), in that order.
pub fn evaluate_jobs(
    pipeline: &PipelineConfig,
    suite: &Suite,
    jobs: &[(usize, u64)],
    progress: bool,
) -> Result<Vec<EpisodeRow>, RunError> {
    evaluate_recorded(pipeline, suite, jobs, progress, None)
}

/// [`evaluate_jobs`], writing each episode's recording as `record_dir/<scenario>_seed<seed>.mcap`
/// when `record_dir` is given.
pub fn evaluate_recorded(
    pipeline: &PipelineConfig,
    suite: &Suite,
    jobs: &[(usize, u64)],
    progress: bool,
    record_dir: Option<&Path>,
) -> Result<Vec<EpisodeRow>, RunError> {
    if let Some(dir) = record_dir {
        std::fs::create_dir_all(dir).map_err(|e| RunError::Arguments(format!("{}: {e}", dir.display())))?;
    }
    let registry = builtin_registry();
    Executor::from_config(pipeline, &registry)?; // report configuration errors before forking work
    let bar = crate::progress::EpisodeProgress::new(
        progress,
        jobs.len(),
        format!("{} on {}", pipeline.pipeline.name, suite.name),
    );
    let rows: Result<Vec<Option<EpisodeRow>>, RunError> = jobs
        .par_iter()
        .map_init(
            || {
                let mut exec = Executor::from_config(pipeline, &registry).expect("validated above");
                // Nothing here reads the stages' timings: no clock around each stage.
                exec.set_stage_timing(false);
                exec
            },
            |exec, &(i, s)| {
                // After Ctrl-C, episodes not yet started are left out (crate::interrupt).
                if crate::interrupt::requested() {
                    return Ok(None);
                }
                let scenario = &suite.scenarios[i].0;
                let detail = if record_dir.is_some() { RecordDetail::Stages } else { RecordDetail::Motion };
                let o = run_episode_recorded(scenario, exec, EpisodeOptions { seed: s }, detail)?;
                let metrics = SocialMetrics::with_episode_metrics(&o.recording, &o.metrics);
                if let Some(dir) = record_dir {
                    let file = dir.join(format!("{}_seed{s}.mcap", scenario.scenario.name));
                    crate::mcap_recording::write_mcap_with_metrics(&o.recording, &metrics, &[], &file)
                        .map_err(|e| RunError::Arguments(e.to_string()))?;
                }
                bar.inc();
                Ok(Some(EpisodeRow {
                    scenario: scenario.scenario.name.clone(),
                    seed: s,
                    faults: o.faults.len(),
                    metrics,
                }))
            },
        )
        .collect();
    bar.finish();
    Ok(rows?.into_iter().flatten().collect())
}

/// Most episodes one scenario may run in one evaluation.
pub const MAX_EPISODES_PER_SCENARIO: usize = 100_000;

/// `(scenario index, seed)` of every episode: `episodes` (or each scenario's count) seeds from
/// `seed` on; an empty run, more than [`MAX_EPISODES_PER_SCENARIO`] or a seed past `u64::MAX`
/// is an error rather than a run that does nothing or wraps around.
pub fn episode_jobs(
    suite: &Suite,
    episodes: Option<usize>,
    seed: u64,
) -> Result<Vec<(usize, u64)>, RunError> {
    let mut jobs = Vec::new();
    for (i, (scenario, n)) in suite.scenarios.iter().enumerate() {
        let n = episodes.unwrap_or(*n);
        let name = &scenario.scenario.name;
        if n == 0 || n > MAX_EPISODES_PER_SCENARIO {
            return Err(RunError::Arguments(format!(
                "{name}: {n} episodes; must be in 1..={MAX_EPISODES_PER_SCENARIO}"
            )));
        }
        let last = seed.checked_add(n as u64 - 1).ok_or_else(|| {
            RunError::Arguments(format!("{name}: seeds {seed} + {n} episodes run past u64::MAX"))
        })?;
        jobs.extend((seed..=last).map(|s| (i, s)));
    }
    if jobs.is_empty() {
        return Err(RunError::Arguments(format!("suite {} has no scenarios", suite.name)));
    }
    Ok(jobs)
}

/// `episodes.csv`'s column names: the variant's first when there is one.
fn csv_header(with_variant: bool) -> impl Iterator<Item = &'static str> {
    let variant = with_variant.then_some("variant");
    variant.into_iter().chain(["scenario", "seed", "faults"]).chain(SocialMetrics::NAMES)
}

/// `episodes.csv`: a header, then one row per episode of each group, the group's variant name
/// first when there is one. Quoted as RFC 4180 says (the csv crate): names may hold commas.
pub fn episodes_csv(groups: &[(Option<&str>, &[EpisodeRow])]) -> String {
    use std::fmt::Write as _;
    let with_variant = groups.iter().any(|(v, _)| v.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to memory cannot fail, nor can formatting into a String. Each number is printed
    // into one reused buffer (`Display`, as `to_string` did), not a String of its own.
    w.write_record(csv_header(with_variant)).expect("in memory");
    let mut field = String::new();
    let mut number = |w: &mut csv::Writer<Vec<u8>>, v: &dyn std::fmt::Display| {
        field.clear();
        write!(field, "{v}").expect("in memory");
        w.write_field(&field).expect("in memory");
    };
    for (variant, rows) in groups {
        for r in rows.iter() {
            if with_variant {
                w.write_field(variant.unwrap_or_default()).expect("in memory");
            }
            w.write_field(&r.scenario).expect("in memory");
            number(&mut w, &r.seed);
            number(&mut w, &r.faults);
            for v in r.metrics.values() {
                number(&mut w, &v);
            }
            w.write_record(None::<&[u8]>).expect("in memory");
        }
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8 in, UTF-8 out")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `episodes_csv` as it was: a `String` per field, a record at a time.
    fn episodes_csv_by_records(groups: &[(Option<&str>, &[EpisodeRow])]) -> String {
        let with_variant = groups.iter().any(|(v, _)| v.is_some());
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(csv_header(with_variant)).unwrap();
        for (variant, rows) in groups {
            for r in rows.iter() {
                let mut record = Vec::new();
                if with_variant {
                    record.push(variant.unwrap_or_default().to_owned());
                }
                record.extend([r.scenario.clone(), r.seed.to_string(), r.faults.to_string()]);
                record.extend(r.metrics.values().iter().map(|v| v.to_string()));
                w.write_record(&record).unwrap();
            }
        }
        String::from_utf8(w.into_inner().unwrap()).unwrap()
    }

    #[test]
    fn the_csv_is_the_same_as_written_a_record_at_a_time() {
        let odd = SocialMetrics {
            min_ttc_s: f64::NAN,
            path_length_m: 1e-7,
            spl: 0.1 + 0.2,
            ..SocialMetrics::default()
        };
        let rows = [
            EpisodeRow { scenario: "doorway".into(), seed: u64::MAX, faults: 3, metrics: odd },
            EpisodeRow {
                scenario: "a \"quoted\", name".into(),
                seed: 0,
                faults: 0,
                metrics: SocialMetrics::default(),
            },
        ];
        for groups in [
            vec![(None, &rows[..])],
            vec![(Some("cnn-cnp, no forecasts"), &rows[..1]), (None, &rows[1..])],
            vec![],
        ] {
            assert_eq!(episodes_csv(&groups), episodes_csv_by_records(&groups));
        }
    }

    #[test]
    fn variant_names_with_commas_stay_one_field() {
        let row =
            EpisodeRow { scenario: "doorway".into(), seed: 7, faults: 0, metrics: SocialMetrics::default() };
        let text = episodes_csv(&[(Some("cnn-cnp, no forecasts"), std::slice::from_ref(&row))]);
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let rec = reader.records().next().unwrap().unwrap();
        assert_eq!(&rec[0], "cnn-cnp, no forecasts");
        assert_eq!(&rec[1], "doorway");
        assert_eq!(rec.len(), 4 + SocialMetrics::NAMES.len());
    }

    #[test]
    fn empty_runs_and_seeds_past_the_end_are_errors() {
        let suite =
            Suite::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/suites/default.toml"))
                .unwrap();
        assert!(episode_jobs(&suite, Some(0), 1).unwrap_err().to_string().contains("0 episodes"));
        let err = episode_jobs(&suite, Some(4_000_000_000), 1).unwrap_err().to_string();
        assert!(err.contains("must be in 1..=100000"), "{err}");
        let err = episode_jobs(&suite, Some(2), u64::MAX).unwrap_err().to_string();
        assert!(err.contains("past u64::MAX"), "{err}");
        let jobs = episode_jobs(&suite, Some(1), u64::MAX).unwrap();
        assert!(jobs.iter().all(|&(_, s)| s == u64::MAX));
    }

    #[test]
    fn confidence_interval_hand_computed() {
        // 1, 2, 3: mean 2, s = 1, t(2) = 4.303 → 4.303 / √3.
        let s = stat([1.0, 2.0, f64::NAN, 3.0].into_iter());
        assert_eq!(s.n, 3);
        assert!((s.mean - 2.0).abs() < 1e-12);
        assert!((s.ci95 - 4.303 / 3f64.sqrt()).abs() < 1e-9);
        assert!(stat(std::iter::empty()).mean.is_nan());
        assert!(stat([5.0].into_iter()).ci95.is_nan());
    }
}
