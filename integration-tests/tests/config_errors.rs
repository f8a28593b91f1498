//! One test per configuration error class: each message names the file, the line and the key.

mod common;

use std::path::Path;

use common::{config, temp_dir};
use socnav_core::{ConfigError, PipelineConfig};

fn pipeline_with(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let text = std::fs::read_to_string(config("pipelines/default.toml")).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn line_of(path: &Path, needle: &str) -> usize {
    std::fs::read_to_string(path).unwrap().lines().position(|l| l.contains(needle)).unwrap() + 1
}

fn build_error(path: &Path) -> String {
    match socnav_cli::load_executor(path) {
        Ok(_) => panic!("{} should not load", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_key_names_file_line_and_key() {
    let dir = temp_dir("unknown-key");
    let p = pipeline_with(&dir, "typo.toml", |t| t.replace("sim_time = 1.7", "sim_tme = 1.7"));
    let err = build_error(&p);
    let line = line_of(&p, "sim_tme");
    assert!(err.starts_with(&format!("{}:{line}:1: `kinematic.sim_tme`", p.display())), "{err}");
    assert!(err.contains("unknown field `sim_tme`"), "{err}");
    assert!(err.contains("`sim_time`"), "lists the expected keys: {err}");
}

#[test]
fn wrong_type_names_file_line_and_key() {
    let dir = temp_dir("wrong-type");
    let p = pipeline_with(&dir, "type.toml", |t| t.replace("vx_samples = 6", "vx_samples = \"six\""));
    let err = build_error(&p);
    let line = line_of(&p, "vx_samples");
    assert!(err.starts_with(&format!("{}:{line}:1: `kinematic.vx_samples`", p.display())), "{err}");
    assert!(err.contains("invalid type"), "{err}");
}

#[test]
fn out_of_range_value_names_file_line_and_key() {
    let dir = temp_dir("range");
    let p = pipeline_with(&dir, "range.toml", |t| t.replace("horizon_s = 4.8", "horizon_s = -1.0"));
    let err = build_error(&p);
    let line = line_of(&p, "horizon_s = -1.0");
    assert!(err.starts_with(&format!("{}:{line}:1: `forecaster.horizon_s`", p.display())), "{err}");
}

#[test]
fn unknown_plugin_lists_the_known_ones() {
    let dir = temp_dir("unknown-plugin");
    let p = pipeline_with(&dir, "plugin.toml", |t| {
        t.replace("plugin = \"constant-velocity\"", "plugin = \"lstmm\"")
    });
    let err = build_error(&p);
    let line = line_of(&p, "lstmm");
    assert!(err.starts_with(&format!("{}:{line}:1: `forecaster.plugin`", p.display())), "{err}");
    assert!(err.contains("unknown plugin \"lstmm\"") && err.contains("constant-velocity"), "{err}");
}

#[test]
fn missing_files_are_named() {
    let missing = Path::new("configs/pipelines/does-not-exist.toml");
    let err = PipelineConfig::load(missing).unwrap_err();
    assert!(matches!(err, ConfigError::Io { .. }));
    assert!(err.to_string().contains("does-not-exist.toml"), "{err}");
    // What the command line prints (anyhow's `{:#}`: the message, then each source) says why
    // once.
    let mut printed = err.to_string();
    let mut source = std::error::Error::source(&err);
    while let Some(s) = source {
        printed.push_str(&format!(": {s}"));
        source = s.source();
    }
    assert_eq!(printed.matches("No such file or directory").count(), 1, "{printed}");
    let err = socnav_cli::run_files(&config("pipelines/default.toml"), Path::new("nope/scenario.toml"), 1)
        .unwrap_err();
    assert!(err.to_string().contains("nope/scenario.toml"), "{err}");
}

#[test]
fn syntax_error_names_the_line() {
    let dir = temp_dir("syntax");
    let p = pipeline_with(&dir, "syntax.toml", |t| t.replace("rate_hz = 10.0", "rate_hz = = 10.0"));
    let err = build_error(&p);
    let line = line_of(&p, "rate_hz");
    assert!(err.starts_with(&format!("{}:{line}:", p.display())), "{err}");
}

#[test]
fn scenario_errors_name_file_line_and_key() {
    let dir = temp_dir("scenario");
    let text = std::fs::read_to_string(config("scenarios/circle_crossing.toml")).unwrap();
    let p = dir.join("s.toml");
    std::fs::write(&p, text.replace("count = 5", "count = 5\nspread = 2")).unwrap();
    let err = socnav_sim::Scenario::load(&p).unwrap_err().to_string();
    let line = line_of(&p, "spread");
    assert!(err.starts_with(&format!("{}:{line}:1: `pedestrians.circle.spread`", p.display())), "{err}");
}

#[test]
fn parameters_that_would_fault_every_tick_are_refused_at_load() {
    let dir = temp_dir("every-tick");
    let p = pipeline_with(&dir, "std.toml", |t| {
        t.replace("max_range_m = 12.0", "max_range_m = 12.0\nposition_std_m = 1e300")
    });
    let err = build_error(&p);
    assert!(
        err.contains(&format!(":{}:1: `perception.position_std_m`", line_of(&p, "position_std_m"))),
        "{err}"
    );
    let text = std::fs::read_to_string(config("pipelines/sfm_robot.toml")).unwrap();
    let p = dir.join("tau.toml");
    std::fs::write(&p, format!("{text}\n[kinematic.sfm]\ntau_s = 0.0\n")).unwrap();
    let err = build_error(&p);
    assert!(err.contains("`kinematic.sfm.tau_s`") && err.contains("must be > 0"), "{err}");
}

#[test]
fn a_pipeline_name_too_long_for_the_transport_is_refused_at_load() {
    let dir = temp_dir("long-name");
    let long = "n".repeat(200);
    let p = pipeline_with(&dir, "long.toml", |t| {
        t.replacen("name = \"default\"", &format!("name = \"{long}\""), 1)
    });
    let err = build_error(&p);
    assert!(err.contains("`pipeline.name`") && err.contains("1 to 64"), "{err}");
}

#[test]
fn a_cnp_progress_threshold_beyond_its_lookahead_is_refused_before_the_model_loads() {
    let dir = temp_dir("min-progress");
    let text = std::fs::read_to_string(config("pipelines/cnp_dwa.toml")).unwrap();
    let p = dir.join("progress.toml");
    let text = text
        .replace("min_progress_m = 0.0", "min_progress_m = -100.0")
        .replace("\"../../", &format!("\"{}/", config("..").display()));
    std::fs::write(&p, text).unwrap();
    let err = build_error(&p);
    assert!(err.contains("`social.min_progress_m`") && err.contains("within ±lookahead_m"), "{err}");
}
