//! Stages from shared libraries: each way loading can fail has its own message, a panic inside
//! a library stops the robot, and a third-party plugin runs a whole episode.

mod common;

use std::path::Path;

use common::{config, example_library, temp_dir, third_party_library};
use socnav_sim::episode::{run_episode, EpisodeOptions};

/// The default pipeline with `[forecaster]` replaced by `table`.
fn pipeline_with_forecaster(dir: &Path, name: &str, table: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(config("pipelines/default.toml")).unwrap();
    let start = text.find("[forecaster]").unwrap();
    let end = text.find("[social]").unwrap();
    let path = dir.join(name);
    std::fs::write(&path, format!("{}[forecaster]\n{table}\n\n{}", &text[..start], &text[end..])).unwrap();
    path
}

/// The default pipeline with the `panicking_forecaster` fixture library, configured by `params`
/// (TOML lines), and the frontal approach to run it on.
fn with_fixture_forecaster(dir_name: &str, params: &str) -> (socnav_core::Executor, socnav_sim::Scenario) {
    let dir = temp_dir(dir_name);
    let table = format!("{}\n{params}", library_line(&example_library("panicking_forecaster")));
    let p = pipeline_with_forecaster(&dir, "p.toml", &table);
    let (_, exec) = socnav_cli::load_executor(&p).unwrap();
    let scenario = socnav_sim::Scenario::load(&config("scenarios/frontal_approach.toml")).unwrap();
    (exec, scenario)
}

fn load_error(path: &Path) -> String {
    match socnav_cli::load_executor(path) {
        Ok(_) => panic!("{} should not load", path.display()),
        Err(e) => e.to_string(),
    }
}

fn library_line(lib: &Path) -> String {
    format!("library = {:?}", lib.display().to_string())
}

#[test]
fn missing_library_file() {
    let dir = temp_dir("lib-missing");
    let p = pipeline_with_forecaster(&dir, "p.toml", "library = \"nowhere/libnothing.so\"");
    let err = load_error(&p);
    assert!(err.contains("`forecaster.library`") && err.contains("does not exist"), "{err}");
    assert!(
        err.contains(&dir.join("nowhere/libnothing.so").display().to_string()),
        "resolved against the file: {err}"
    );
}

#[test]
fn library_that_is_not_a_plugin() {
    let dir = temp_dir("lib-not-plugin");
    let p = pipeline_with_forecaster(&dir, "p.toml", &library_line(&example_library("not_a_plugin")));
    let err = load_error(&p);
    assert!(err.contains("is not a socnav plugin") && err.contains("socnav_plugin_declaration"), "{err}");
}

#[test]
fn a_truncated_library_is_refused_before_it_is_mapped() {
    let dir = temp_dir("lib-truncated");
    let whole = std::fs::read(example_library("forecast_cv_library")).unwrap();
    for keep in [whole.len() / 2, whole.len() - 4096, 100] {
        let lib = dir.join(format!("libtruncated_{keep}.so"));
        std::fs::write(&lib, &whole[..keep]).unwrap();
        let p = pipeline_with_forecaster(&dir, &format!("p{keep}.toml"), &library_line(&lib));
        let err = load_error(&p);
        assert!(err.contains("is not a loadable shared library") && err.contains("truncated"), "{err}");
    }
    let text = dir.join("libtext.so");
    std::fs::write(&text, "not an ELF file").unwrap();
    let p = pipeline_with_forecaster(&dir, "text.toml", &library_line(&text));
    assert!(load_error(&p).contains("its ELF headers do not parse"));
}

#[test]
fn abi_version_mismatch_names_both_versions() {
    let dir = temp_dir("lib-version");
    let p = pipeline_with_forecaster(&dir, "p.toml", &library_line(&example_library("wrong_abi_version")));
    let err = load_error(&p);
    let ours = socnav_core::abi::ABI_VERSION;
    assert!(err.contains(&format!("plugin ABI version {}", ours + 1)), "{err}");
    assert!(err.contains(&format!("this socnav speaks version {ours}")), "{err}");
}

#[test]
fn layout_hash_mismatch() {
    let dir = temp_dir("lib-layout");
    let p = pipeline_with_forecaster(&dir, "p.toml", &library_line(&example_library("wrong_layout")));
    let err = load_error(&p);
    assert!(err.contains("message layout hash") && err.contains("rebuild"), "{err}");
    assert!(err.contains(&format!("{:#018x}", socnav_core::abi::LAYOUT_HASH)), "{err}");
}

#[test]
fn a_library_built_with_panic_abort_is_refused() {
    let dir = temp_dir("lib-abort");
    let p = pipeline_with_forecaster(&dir, "p.toml", &library_line(&example_library("panic_abort")));
    let err = load_error(&p);
    assert!(err.contains("was built with `panic = \"abort\"`") && err.contains("rebuild it"), "{err}");
}

#[test]
fn every_library_built_here_declares_that_it_unwinds() {
    let loaded = socnav_plugin_host::load_declaration(&example_library("forecast_cv_library")).unwrap();
    assert_eq!(loaded.declaration.panic_strategy, socnav_core::abi::PANIC_UNWIND);
}

#[test]
fn wrong_stage_kind_for_the_table() {
    let dir = temp_dir("lib-kind");
    let text = std::fs::read_to_string(config("pipelines/default.toml")).unwrap();
    let start = text.find("[kinematic]").unwrap();
    let p = dir.join("p.toml");
    let lib = example_library("forecast_cv_library");
    std::fs::write(&p, format!("{}[kinematic]\n{}\n", &text[..start], library_line(&lib))).unwrap();
    let err = load_error(&p);
    assert!(err.contains("`kinematic.library`"), "{err}");
    assert!(
        err.contains(
            "provides a forecaster plugin (\"constant-velocity\"), but it is configured in [kinematic]"
        ),
        "{err}"
    );
}

#[test]
fn create_failure_shows_the_plugins_message_with_the_files_line() {
    let dir = temp_dir("lib-create");
    let lib = example_library("panicking_forecaster");
    let p = pipeline_with_forecaster(&dir, "p.toml", &format!("{}\npanic_on_call = 0", library_line(&lib)));
    let err = load_error(&p);
    let line =
        std::fs::read_to_string(&p).unwrap().lines().position(|l| l.starts_with("panic_on_call")).unwrap()
            + 1;
    assert!(err.contains("plugin \"panicking\" could not be created"), "{err}");
    assert!(err.contains(&format!("p.toml:{line}:1: `forecaster.panic_on_call`: must be ≥ 1")), "{err}");
    // Unknown keys are caught by the plugin's own serde struct, located in the user's file.
    let p = pipeline_with_forecaster(&dir, "q.toml", &format!("{}\npanic_on_cal = 3", library_line(&lib)));
    let err = load_error(&p);
    assert!(
        err.contains("unknown field `panic_on_cal`") && err.contains("`forecaster.panic_on_cal`"),
        "{err}"
    );
}

#[test]
fn panic_inside_a_library_stops_the_robot_and_is_reported() {
    let (mut exec, scenario) = with_fixture_forecaster("lib-panic", "panic_on_call = 3");
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert_eq!(o.faults.len(), 1, "{:?}", o.faults);
    assert_eq!(o.faults[0].message, "forecaster stage panicked: fixture plugin panicked on call 3");
    let faulty = o.recording.frames.iter().find(|f| f.fault.is_some()).unwrap();
    assert_eq!(faulty.cmd, [0.0, 0.0, 0.0]);
    // reset() crosses the boundary too: a second episode panics on its third tick again.
    let again = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert_eq!(again.faults.len(), 1);
}

#[test]
fn panic_in_a_library_reset_is_reported_on_every_tick() {
    let (mut exec, scenario) =
        with_fixture_forecaster("lib-reset-panic", "panic_on_call = 1000000\npanic_in_reset = true");
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert_eq!(o.faults.len() as u64, o.ticks, "the stage's state is unknown after a failed reset");
    assert_eq!(o.faults[0].message, "forecaster stage panicked: in reset: fixture plugin panicked in reset");
    assert!(o.recording.frames.iter().all(|f| f.cmd == [0.0, 0.0, 0.0]));
}

#[test]
fn a_library_writing_a_count_past_capacity_is_a_fault_not_a_crash() {
    let (mut exec, scenario) =
        with_fixture_forecaster("lib-overfill", "panic_on_call = 1000000\noverfill = true");
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert_eq!(o.faults.len() as u64, o.ticks);
    assert_eq!(
        o.faults[0].message,
        "forecaster stage produced `forecast.count` = 1000, past the message's capacity of 64"
    );
}

#[test]
fn third_party_plugin_runs_the_shipped_pipeline() {
    let lib = third_party_library();
    assert!(lib.exists(), "{}", lib.display());
    let o = socnav_cli::run_files(
        &config("pipelines/third_party_kalman.toml"),
        &config("scenarios/circle_crossing.toml"),
        1,
    )
    .unwrap();
    assert!(o.faults.is_empty(), "{:?}", o.faults);
    assert!(o.metrics.success, "{:?}", o.metrics);
}
