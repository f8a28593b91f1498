//! The files `socnav eval` writes: `episodes.csv`, `results.json` and `summary.md`.
//!
//! `results.json` is serialized straight from the rows and the summary. It used to be built
//! as a `serde_json::Value` tree first (`json!`), a map allocated per episode and per metric,
//! which took about 5 % of a 500-episode CrowdNav evaluation. The file is the same byte for
//! byte: the keys in the alphabetical order that `Value`'s maps gave them, a NaN written as
//! `null` as `Value` did.

use std::path::{Path, PathBuf};

use serde::ser::{Serialize, SerializeMap, Serializer};
use socnav_sim::metrics::SocialMetrics;

use crate::eval::{episodes_csv, summarize, EpisodeRow, Stat, Summary};

/// Writes `episodes.csv`, `results.json` and `summary.md` into `dir`; returns their paths.
pub fn write_outputs(
    dir: &Path,
    pipeline: &str,
    suite: &str,
    rows: &[EpisodeRow],
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let csv = episodes_csv(&[(None, rows)]);
    let summary = summarize(rows);
    let mut md = format!("# {pipeline} on {suite}\n\nMean ± 95 % CI (Student's t) over the episodes where a metric is defined (the last column says which: safety and social metrics count every episode, collisions and timeouts included).\n\n| metric |");
    let groups: Vec<&String> = summary.keys().collect();
    for g in &groups {
        md.push_str(&format!(" {g} |"));
    }
    md.push_str(" averaged over |\n|---|");
    md.push_str(&"---|".repeat(groups.len() + 1));
    md.push('\n');
    for (m, over) in SocialMetrics::NAMES.iter().zip(SocialMetrics::AVERAGED_OVER) {
        md.push_str(&format!("| {m} |"));
        for g in &groups {
            md.push_str(&format!(" {} |", fmt_stat(&summary[*g][*m])));
        }
        md.push_str(&format!(" {over} |\n"));
    }
    let paths = vec![dir.join("episodes.csv"), dir.join("results.json"), dir.join("summary.md")];
    std::fs::write(&paths[0], csv)?;
    let json = ResultsJson { pipeline, suite, rows, summary: &summary };
    let mut file = std::io::BufWriter::new(std::fs::File::create(&paths[1])?);
    serde_json::to_writer_pretty(&mut file, &json).map_err(std::io::Error::other)?;
    std::io::Write::flush(&mut file)?;
    std::fs::write(&paths[2], md)?;
    Ok(paths)
}

fn fmt_stat(s: &Stat) -> String {
    if s.n == 0 {
        "—".into()
    } else if s.ci95.is_nan() {
        format!("{:.3}", s.mean)
    } else {
        format!("{:.3} ± {:.3}", s.mean, s.ci95)
    }
}

/// The whole file: `{"episodes": [...], "pipeline": ..., "suite": ..., "summary": {...}}`.
pub struct ResultsJson<'a> {
    /// The pipeline's name.
    pub pipeline: &'a str,
    /// The suite's name.
    pub suite: &'a str,
    /// One row per episode.
    pub rows: &'a [EpisodeRow],
    /// Per scenario and `"all"`, per metric.
    pub summary: &'a Summary,
}

impl Serialize for ResultsJson<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let order = alphabetical_metric_order();
        let mut map = serializer.serialize_map(Some(4))?;
        map.serialize_entry("episodes", &Rows { rows: self.rows, order: &order })?;
        map.serialize_entry("pipeline", self.pipeline)?;
        map.serialize_entry("suite", self.suite)?;
        map.serialize_entry("summary", &SummaryJson(self.summary))?;
        map.end()
    }
}

/// Indices into [`SocialMetrics::NAMES`], in the names' alphabetical order.
fn alphabetical_metric_order() -> [usize; SocialMetrics::NAMES.len()] {
    let mut order: [usize; SocialMetrics::NAMES.len()] = std::array::from_fn(|i| i);
    order.sort_by_key(|&i| SocialMetrics::NAMES[i]);
    order
}

struct Rows<'a> {
    rows: &'a [EpisodeRow],
    order: &'a [usize],
}

impl Serialize for Rows<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.rows.iter().map(|row| Row { row, order: self.order }))
    }
}

struct Row<'a> {
    row: &'a EpisodeRow,
    order: &'a [usize],
}

impl Serialize for Row<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = self.row;
        let mut map = serializer.serialize_map(Some(4))?;
        map.serialize_entry("faults", &r.faults)?;
        map.serialize_entry("metrics", &Metrics { values: r.metrics.values(), order: self.order })?;
        map.serialize_entry("scenario", &r.scenario)?;
        map.serialize_entry("seed", &r.seed)?;
        map.end()
    }
}

struct Metrics<'a> {
    values: [f64; SocialMetrics::NAMES.len()],
    order: &'a [usize],
}

impl Serialize for Metrics<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.order.len()))?;
        for &i in self.order {
            map.serialize_entry(SocialMetrics::NAMES[i], &self.values[i])?;
        }
        map.end()
    }
}

struct SummaryJson<'a>(&'a Summary);

impl Serialize for SummaryJson<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // The maps are B-trees already: their keys come out in order.
        serializer.collect_map(self.0.iter().map(|(group, per)| (group, PerMetric(per))))
    }
}

struct PerMetric<'a>(&'a std::collections::BTreeMap<String, Stat>);

impl Serialize for PerMetric<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(metric, stat)| (metric, StatJson(stat))))
    }
}

struct StatJson<'a>(&'a Stat);

impl Serialize for StatJson<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("ci95", &self.0.ci95)?;
        map.serialize_entry("mean", &self.0.mean)?;
        map.serialize_entry("n", &self.0.n)?;
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::summarize;

    fn rows() -> Vec<EpisodeRow> {
        let mut a = SocialMetrics { success: 1.0, time_to_goal_s: 9.25, ..SocialMetrics::default() };
        a.min_ttc_s = f64::NAN;
        let b = SocialMetrics { human_collision: 1.0, time_to_goal_s: f64::NAN, ..SocialMetrics::default() };
        vec![
            EpisodeRow { scenario: "doorway".into(), seed: 3, faults: 1, metrics: a },
            EpisodeRow { scenario: "crossing, \"wide\"".into(), seed: u64::MAX, faults: 0, metrics: b },
        ]
    }

    /// The file as it was written before: a `serde_json::Value` tree, printed pretty.
    fn through_value(pipeline: &str, suite: &str, rows: &[EpisodeRow], summary: &Summary) -> String {
        let json =
            serde_json::json!({ "pipeline": pipeline, "suite": suite, "episodes": rows, "summary": summary });
        serde_json::to_string_pretty(&json).unwrap()
    }

    #[test]
    fn the_same_bytes_as_the_value_tree() {
        let rows = rows();
        let summary = summarize(&rows);
        let direct = serde_json::to_string_pretty(&ResultsJson {
            pipeline: "p",
            suite: "s",
            rows: &rows,
            summary: &summary,
        })
        .unwrap();
        assert_eq!(direct, through_value("p", "s", &rows, &summary));
        assert!(direct.contains("\"min_ttc_s\": null"), "a NaN is null");
    }

    #[test]
    fn no_episodes_is_an_empty_list() {
        let summary = Summary::new();
        let direct = serde_json::to_string_pretty(&ResultsJson {
            pipeline: "p",
            suite: "s",
            rows: &[],
            summary: &summary,
        })
        .unwrap();
        assert_eq!(direct, through_value("p", "s", &[], &summary));
    }
}
