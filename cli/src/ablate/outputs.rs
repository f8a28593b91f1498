//! What `socnav ablate` writes: the table, the per-episode CSV, the results JSON, the charts
//! and the manifest.

use std::path::{Path, PathBuf};

use serde::Serialize;
use socnav_sim::metrics::SocialMetrics;

use super::experiment::{fnv1a64, Experiment};
use crate::eval::{EpisodeRow, Summary};

/// One variant's results.
#[derive(Clone, Debug, Serialize)]
pub struct VariantResult {
    /// Variant name.
    pub name: String,
    /// Hash of its effective configuration.
    pub config_hash: String,
    /// Every episode.
    pub rows: Vec<EpisodeRow>,
    /// Per scenario and `"all"`.
    pub summary: Summary,
}

/// Metrics shown in the per-scenario breakdown.
const BREAKDOWN: [&str; 6] = [
    "success",
    "human_collision",
    "time_to_goal_s",
    "min_dist_to_human_m",
    "personal_space_pct",
    "social_work",
];

fn cell(s: &crate::eval::Stat) -> String {
    if s.n == 0 {
        "—".into()
    } else if s.ci95.is_finite() {
        format!("{:.3} ± {:.3}", s.mean, s.ci95)
    } else {
        format!("{:.3}", s.mean)
    }
}

fn table(exp: &Experiment, results: &[VariantResult]) -> String {
    let mut md = format!(
        "# {}\n\nSuite `{}`, seeds from {}, mean ± 95 % CI (Student's t) over episodes.\n\n## All scenarios\n\n| variant |",
        exp.name, exp.suite.name, exp.seed
    );
    for m in SocialMetrics::NAMES {
        md.push_str(&format!(" {m} |"));
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(SocialMetrics::NAMES.len()));
    md.push('\n');
    for r in results {
        md.push_str(&format!("| {} |", r.name));
        for m in SocialMetrics::NAMES {
            md.push_str(&format!(" {} |", cell(&r.summary["all"][m])));
        }
        md.push('\n');
    }
    let scenarios: Vec<&String> =
        results.first().map(|r| r.summary.keys().filter(|k| *k != "all").collect()).unwrap_or_default();
    for sc in scenarios {
        md.push_str(&format!("\n## {sc}\n\n| variant |"));
        for m in BREAKDOWN {
            md.push_str(&format!(" {m} |"));
        }
        md.push_str("\n|---|");
        md.push_str(&"---|".repeat(BREAKDOWN.len()));
        md.push('\n');
        for r in results {
            md.push_str(&format!("| {} |", r.name));
            for m in BREAKDOWN {
                md.push_str(&format!(" {} |", cell(&r.summary[sc][m])));
            }
            md.push('\n');
        }
    }
    md
}

/// Writes everything into `dir`; returns the files written.
pub fn write_all(dir: &Path, exp: &Experiment, results: &[VariantResult]) -> std::io::Result<Vec<PathBuf>> {
    let charts = dir.join("charts");
    std::fs::create_dir_all(&charts)?;
    let mut written = Vec::new();
    let mut put = |name: &str, text: String| -> std::io::Result<()> {
        let p = dir.join(name);
        std::fs::write(&p, text)?;
        written.push(p);
        Ok(())
    };
    put("table.md", table(exp, results))?;
    let groups: Vec<_> = results.iter().map(|r| (Some(r.name.as_str()), r.rows.as_slice())).collect();
    put("episodes.csv", crate::eval::episodes_csv(&groups))?;
    let results_json: Vec<_> = results
        .iter()
        .map(|r| serde_json::json!({ "variant": r.name, "config_hash": r.config_hash, "summary": r.summary }))
        .collect();
    put("results.json", serde_json::to_string_pretty(&results_json).map_err(std::io::Error::other)?)?;
    let manifest = serde_json::json!({
        "experiment": exp.name,
        "experiment_file": exp.path.display().to_string(),
        "experiment_hash": format!("{:016x}", fnv1a64(&exp.source)),
        "suite": exp.suite.name,
        "suite_file": exp.suite_path.display().to_string(),
        "scenarios": exp.suite.scenarios.iter().map(|(s, n)| serde_json::json!({
            "name": s.scenario.name,
            "episodes": exp.episodes.unwrap_or(*n),
        })).collect::<Vec<_>>(),
        "first_seed": exp.seed,
        "variants": exp.variants.iter().map(|v| serde_json::json!({
            "name": v.name,
            "config_hash": v.config_hash(),
            "config": v.config_text(),
        })).collect::<Vec<_>>(),
        "git_commit": crate::git::commit(),
        "git_dirty": crate::git::git(&["status", "--porcelain"]).map(|s| !s.is_empty()),
        "socnav_version": env!("CARGO_PKG_VERSION"),
        "rerun": format!("socnav ablate {} --out {}", exp.path.display(), dir.display()),
        "hash": "FNV-1a 64 of the text",
    });
    put("manifest.json", serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?)?;
    for m in SocialMetrics::NAMES.iter() {
        let bars: Vec<(String, crate::eval::Stat)> =
            results.iter().map(|r| (r.name.clone(), r.summary["all"][*m])).collect();
        let path = charts.join(format!("{m}.svg"));
        super::chart::bar_chart(&path, m, &bars).map_err(std::io::Error::other)?;
        written.push(path);
    }
    Ok(written)
}
