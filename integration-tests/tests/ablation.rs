//! `socnav ablate`: variants and axes expand into a matrix; outputs are complete and a rerun
//! gives identical numbers.

mod common;

use common::{config, temp_dir};
use socnav_cli::ablate::{run, write_all, Experiment};

fn experiment(dir: &std::path::Path) -> std::path::PathBuf {
    let p = dir.join("exp.toml");
    let text = format!(
        "[experiment]\nname = \"tiny\"\nbase = {:?}\nsuite = {:?}\nseed = 3\nepisodes = 1\n\n\
         [[variant]]\nname = \"ORCA-robot\"\npipeline = {:?}\n\n\
         [[variant]]\nname = \"no forecast\"\nset = {{ \"forecaster.plugin\" = \"static\" }}\n\n\
         [[axis]]\nkey = \"kinematic.sim_time\"\nvalues = [1.2, 1.7]\n",
        config("pipelines/default.toml").display().to_string(),
        config("suites/default.toml").display().to_string(),
        config("pipelines/orca_robot.toml").display().to_string(),
    );
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn matrix_outputs_and_reruns_are_identical() {
    let dir = temp_dir("ablate");
    let exp = Experiment::load(&experiment(&dir)).unwrap();
    let names: Vec<&str> = exp.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["ORCA-robot", "no forecast", "kinematic.sim_time=1.2", "kinematic.sim_time=1.7"]);
    assert_eq!(exp.variants[1].config.forecaster.plugin(), "static");
    assert_ne!(exp.variants[2].config_hash(), exp.variants[3].config_hash());
    let a = run(&exp, false).unwrap();
    let files = write_all(&dir.join("a"), &exp, &a).unwrap();
    let b = run(&exp, false).unwrap();
    write_all(&dir.join("b"), &exp, &b).unwrap();
    for f in ["table.md", "episodes.csv", "results.json"] {
        assert!(
            std::fs::read(dir.join("a").join(f)).unwrap() == std::fs::read(dir.join("b").join(f)).unwrap(),
            "{f} differs"
        );
    }
    let table = std::fs::read_to_string(&files[0]).unwrap();
    assert!(table.contains("| ORCA-robot |") && table.contains("## circle_crossing"), "{table}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a/manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["variants"].as_array().unwrap().len(), 4);
    assert_eq!(manifest["first_seed"], 3);
    assert!(manifest["git_commit"].is_string() && manifest["experiment_hash"].is_string());
    let chart = std::fs::read_to_string(dir.join("a/charts/success.svg")).unwrap();
    assert!(chart.contains("<svg") && chart.contains("ORCA-robot"));
}

#[test]
fn shipped_baselines_experiment_loads() {
    let exp = Experiment::load(&config("experiments/baselines.toml")).unwrap();
    let names: Vec<&str> = exp.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["ORCA-robot", "SFM-robot", "goal+DWA", "CV+goal+DWA"]);
}

#[test]
fn bad_override_is_located() {
    let dir = temp_dir("ablate-bad");
    let p = dir.join("bad.toml");
    std::fs::write(
        &p,
        format!(
            "[experiment]\nname = \"x\"\nbase = {:?}\nsuite = {:?}\n\n[[variant]]\nname = \"v\"\nset = {{ \"planner.plugin\" = \"dwa\" }}\n",
            config("pipelines/default.toml").display().to_string(),
            config("suites/default.toml").display().to_string()
        ),
    )
    .unwrap();
    let err = Experiment::load(&p).unwrap_err().to_string();
    assert!(err.contains("bad.toml:8:") && err.contains("no stage `planner`"), "{err}");
}
