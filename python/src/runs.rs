//! `run` and `eval`: the CLI's `socnav run` and `socnav eval` results as Python values, with
//! the GIL released while the episodes run; `read_recording`: a recording file read back.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_core::PipelineConfig;
use socnav_sim::episode::RecordDetail;
use socnav_sim::metrics::SocialMetrics;

use crate::env::metrics_dict;
use crate::errors;

/// One episode of `scenario` under `pipeline` with `seed`: `{"scenario", "pipeline", "seed",
/// "ticks", "faults", "metrics"}`; the recording is written to `record` (`.jsonl` or `.mcap`)
/// when given.
#[pyfunction]
#[pyo3(signature = (pipeline, scenario, seed=1, record=None))]
pub fn run<'py>(
    py: Python<'py>,
    pipeline: PathBuf,
    scenario: PathBuf,
    seed: u64,
    record: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let detail = if record.is_some() { RecordDetail::Stages } else { RecordDetail::Motion };
    let outcome = py
        .detach(|| socnav_cli::run_files_recorded(&pipeline, &scenario, seed, detail))
        .map_err(errors::run)?;
    if let Some(path) = &record {
        let attachments = [&pipeline, &scenario]
            .iter()
            .filter_map(|p| std::fs::read_to_string(p).ok().map(|text| (p.display().to_string(), text)))
            .collect::<Vec<_>>();
        socnav_cli::mcap_recording::write_any(&outcome.recording, &attachments, path).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
        })?;
    }
    let d = PyDict::new(py);
    d.set_item("scenario", &outcome.recording.header.scenario)?;
    d.set_item("pipeline", &outcome.recording.header.pipeline)?;
    d.set_item("seed", seed)?;
    d.set_item("ticks", outcome.ticks)?;
    d.set_item("faults", outcome.faults.iter().map(|f| (f.t_s, f.message.clone())).collect::<Vec<_>>())?;
    d.set_item("metrics", metrics_dict(py, &SocialMetrics::compute(&outcome.recording))?)?;
    Ok(d)
}

/// `pipeline` over the suite file `suite` as `socnav eval` runs it (episode i of a scenario
/// has seed `seed + i`; `episodes` overrides the suite's counts), on all cores: a dictionary
/// of arrays, one entry per episode — `"scenario"` (a list of names), `"seed"`, `"faults"`
/// and every metric.
#[pyfunction]
#[pyo3(signature = (pipeline, suite, episodes=None, seed=1))]
pub fn eval<'py>(
    py: Python<'py>,
    pipeline: PathBuf,
    suite: PathBuf,
    episodes: Option<usize>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = py
        .detach(|| {
            let cfg = PipelineConfig::load(&pipeline)?;
            let suite = socnav_cli::eval::Suite::load(&suite)?;
            socnav_cli::eval::evaluate(&cfg, &suite, episodes, seed, false)
        })
        .map_err(errors::run)?;
    let d = PyDict::new(py);
    d.set_item("scenario", rows.iter().map(|r| r.scenario.clone()).collect::<Vec<_>>())?;
    d.set_item("seed", PyArray1::from_vec(py, rows.iter().map(|r| r.seed).collect()))?;
    d.set_item("faults", PyArray1::from_vec(py, rows.iter().map(|r| r.faults as u64).collect()))?;
    for (k, name) in SocialMetrics::NAMES.iter().enumerate() {
        d.set_item(*name, PyArray1::from_vec(py, rows.iter().map(|r| r.metrics.values()[k]).collect()))?;
    }
    Ok(d)
}

/// The recording in `path` (`.mcap`, else JSON Lines) as `socnav render` reads it, as JSON
/// text of `{"header", "frames"}`: frames exactly as JSON Lines writes them, whatever compact
/// form an MCAP's `/socnav/frame` holds them in. A missing file is a `FileNotFoundError`, a
/// damaged or foreign one a `ValueError` naming it.
#[pyfunction]
pub fn read_recording(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "{}: no such file",
            path.display()
        )));
    }
    let rec = py
        .detach(|| socnav_cli::mcap_recording::read_any(&path))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&rec)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("{}: {e}", path.display())))
}
