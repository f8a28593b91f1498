//! The `socnav` binary as a user runs it.

mod common;

use common::socnav;

#[test]
fn run_json_has_the_documented_keys() {
    let out = socnav()
        .args([
            "run",
            "configs/pipelines/default.toml",
            "--scenario",
            "configs/scenarios/circle_crossing.toml",
            "--seed",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["success", "collisions", "time_to_goal_s", "path_length_m", "min_ped_dist_m"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["success"], true, "{v}");
    assert_eq!(v["collisions"], 0, "{v}");
}

#[test]
fn run_writes_recording_and_picture() {
    let dir = common::temp_dir("cli", "run");
    let rec = dir.join("ep.jsonl");
    let svg = dir.join("ep.svg");
    let png = dir.join("ep.png");
    for picture in [&svg, &png] {
        let out = socnav()
            .args([
                "run",
                "configs/pipelines/default.toml",
                "--scenario",
                "configs/scenarios/doorway.toml",
                "--seed",
                "2",
            ])
            .arg("--record")
            .arg(&rec)
            .arg("--picture")
            .arg(picture)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("success") && text.contains("min ped distance"), "{text}");
    }
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg") && svg_text.contains("doorway"), "title in the picture");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::read_to_string(&rec).unwrap().starts_with("{\"format\":\"socnav-recording/1\""));
}

#[test]
fn bad_config_exits_non_zero_with_location() {
    let out = socnav()
        .args([
            "run",
            "configs/pipelines/missing.toml",
            "--scenario",
            "configs/scenarios/circle_crossing.toml",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("configs/pipelines/missing.toml"), "{err}");
}

#[test]
fn plugins_lists_every_stage_with_defaults() {
    let out = socnav().arg("plugins").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "[perception]",
        "plugin = \"groundtruth\"",
        "plugin = \"constant-velocity\"",
        "plugin = \"goal\"",
        "plugin = \"dwa\"",
        "sim_time = 1.7",
        "path_distance_bias = 32.0",
    ] {
        assert!(text.contains(needle), "missing {needle}:\n{text}");
    }
}

#[test]
fn plugins_lists_a_library_once_loaded_and_refuses_a_bad_one() {
    // Built by `cargo test --workspace` (every package's examples).
    let exe = std::path::PathBuf::from(env!("CARGO_BIN_EXE_socnav"));
    let lib = exe.parent().unwrap().join("examples/libforecast_cv_library.so");
    assert!(lib.exists(), "{} is missing: `cargo build --workspace --examples`", lib.display());
    let out = socnav().arg("plugins").arg("--library").arg(&lib).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let forecaster = &text[text.find("[forecaster]").unwrap()..text.find("[social]").unwrap()];
    assert!(
        forecaster.contains("libforecast_cv_library.so")
            && forecaster.contains("plugin \"constant-velocity\""),
        "{text}"
    );
    let out = socnav().args(["plugins", "--library", "Cargo.toml"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not a loadable shared library"));
}

#[test]
fn demo_prints_metrics_and_writes_pictures() {
    let dir = common::temp_dir("cli", "demo");
    let out = socnav().arg("demo").arg("--out").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("success          yes"), "{text}");
    assert!(dir.join("circle_crossing.svg").exists() && dir.join("circle_crossing.png").exists());
}

#[test]
fn bench_prints_figures() {
    let out = socnav().args(["bench", "--pedestrians", "5", "--ticks", "20", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v[0]["pedestrians"], 5);
    assert!(v[0]["tick_p50_us"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_times_the_abi_against_compiled_in() {
    let exe = std::env::current_exe().unwrap();
    let lib = exe.parent().unwrap().parent().unwrap().join("examples").join(format!(
        "{}forecast_cv_library{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    assert!(lib.exists(), "{} missing: cargo test --workspace builds it", lib.display());
    let out = socnav().args(["bench", "--json", "--abi-library"]).arg(&lib).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 4);
    assert!(v[2]["library_ns"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_measures_transport_hops() {
    let out = socnav().args(["bench", "--transport", "--rounds", "50", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6, "3 transports × 2 payloads");
    assert!(rows.iter().all(|r| r["p50_us"].as_f64().unwrap() > 0.0));
}

#[test]
fn perception_eval_prints_the_report() {
    let out = socnav()
        .args(["perception-eval", "configs/scenarios/crossing.toml", "--seeds", "1", "--noise", "0"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("MOTA") && text.contains("precision") && text.contains("crossing"), "{text}");
}

#[test]
fn render_draws_a_picture_and_an_animated_replay() {
    let dir = common::temp_dir("cli", "render");
    let rec = dir.join("ep.jsonl");
    let out = socnav()
        .args([
            "run",
            "configs/pipelines/default.toml",
            "--scenario",
            "configs/scenarios/crossing.toml",
            "--seed",
            "1",
            "--record",
        ])
        .arg(&rec)
        .output()
        .unwrap();
    assert!(out.status.success());
    let gif = dir.join("ep.gif");
    let out = socnav().arg("render").arg(&rec).arg("--out").arg(&gif).args(["--fps", "5"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.starts_with(b"GIF89a"));
    // One graphic-control extension per frame: an ~11 s episode at 5 fps has many frames.
    let frames = bytes.windows(3).filter(|w| w == &[0x21, 0xF9, 0x04]).count();
    assert!(frames > 20, "{frames} frames");
    let svg = dir.join("ep.svg");
    let out = socnav().arg("render").arg(&rec).arg("--out").arg(&svg).output().unwrap();
    assert!(out.status.success());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("crossing"));
}

#[test]
fn eval_writes_csv_json_and_summary() {
    let dir = common::temp_dir("cli", "eval");
    let out = socnav()
        .args([
            "eval",
            "configs/pipelines/default.toml",
            "--suite",
            "configs/suites/default.toml",
            "--episodes",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("| success |") && text.contains("circle_crossing"), "{text}");
    for f in ["episodes.csv", "results.json", "summary.md"] {
        assert!(dir.join(f).exists(), "{f}");
    }
}

#[test]
fn ctrl_c_during_eval_writes_the_episodes_done() {
    let dir = common::temp_dir("cli", "interrupt");
    let child = socnav()
        .args(["eval", "configs/pipelines/default.toml", "--suite", "configs/suites/default.toml"])
        .args(["--episodes", "5000", "--out"])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2500));
    let sent = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("episodes done and written"), "{stderr}");
    let rows = std::fs::read_to_string(dir.join("episodes.csv")).unwrap().lines().count() - 1;
    assert!(rows > 0 && rows < 4 * 5000, "{rows} rows");
}

#[test]
fn render_refuses_a_frame_rate_it_cannot_honour() {
    for fps in ["0", "nan", "-5", "1000"] {
        let out = socnav()
            .args(["render", "no-such-recording.jsonl", "--out", "x.gif"])
            .arg(format!("--fps={fps}"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--fps {fps}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--fps must be in (0, 50]"), "--fps {fps}");
    }
}
