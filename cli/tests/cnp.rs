//! The CNN-CNP as a user meets it: `socnav demos` for both kinds of demonstrations, spec
//! errors with file and line, and `configs/pipelines/cnp_dwa.toml` reaching the goal.

mod common;

use common::{repo, run_seed_one, socnav, temp_dir};

fn temp(name: &str) -> common::TempFolder {
    temp_dir("cnp", name)
}

fn manifest(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

#[test]
fn demos_writes_the_bars_task() {
    let dir = temp("bars");
    let spec = dir.join("bars.toml");
    std::fs::write(
        &spec,
        "[demos]\nkind = \"synthetic-bars\"\nseed = 3\ntrain = 20\nvalidation = 6\npoints = 50\n",
    )
    .unwrap();
    let out = socnav().arg("demos").arg(&spec).arg("--out").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = manifest(&dir.join("out"));
    assert_eq!(m["kind"], "synthetic-bars");
    assert_eq!(m["splits"]["train"]["count"], 20);
    let paths = std::fs::metadata(dir.join("out/train/paths.f32")).unwrap().len();
    assert_eq!(paths, 20 * 50 * 2 * 4);
    let images = std::fs::metadata(dir.join("out/val/images.u8")).unwrap().len();
    assert_eq!(images, 6 * 30 * 30);
    assert!(dir.join("out/samples.svg").is_file() && dir.join("out/samples.png").is_file());
}

#[test]
fn demos_writes_eth_ucy_walkers() {
    let dir = temp("eth");
    let spec = dir.join("eth.toml");
    let data = repo().join("../shared/data/eth_ucy");
    std::fs::write(
        &spec,
        format!(
            "[demos]\nkind = \"eth-ucy\"\ndata = {:?}\nfold = \"hotel\"\nstride = 40\n",
            data.display().to_string()
        ),
    )
    .unwrap();
    let out = socnav().arg("demos").arg(&spec).arg("--out").arg(dir.join("out")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = manifest(&dir.join("out"));
    assert_eq!(m["points"], 13);
    assert_eq!(m["conditioning"], "previous+start");
    let n = m["splits"]["test"]["count"].as_u64().unwrap();
    assert!(n > 20, "only {n} hotel walker-instants at stride 40");
    let size = |f: &str| std::fs::metadata(dir.join("out/test").join(f)).unwrap().len();
    assert_eq!(size("cv_paths.f32"), n * 13 * 2 * 4);
    assert_eq!(size("images.u8"), n * 3 * 32 * 32);
    assert_eq!(size("goals.f32"), n * 2 * 4);
    assert_eq!(size("previous.f32"), n * 2 * 4);
}

#[test]
fn a_spec_error_names_file_line_and_key() {
    let dir = temp("bad");
    let spec = dir.join("bad.toml");
    std::fs::write(&spec, "[demos]\nkind = \"synthetic-bars\"\ntrian = 20\n").unwrap();
    let out = socnav().arg("demos").arg(&spec).arg("--out").arg(dir.join("out")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:3") && err.contains("trian"), "{err}");
}

#[test]
fn cnp_dwa_reaches_the_goal_on_the_frontal_approach() {
    let v = run_seed_one("configs/pipelines/cnp_dwa.toml", "configs/scenarios/frontal_approach.toml");
    assert_eq!(v["success"], true, "{v}");
    assert_eq!(v["collisions"], 0, "{v}");
}
