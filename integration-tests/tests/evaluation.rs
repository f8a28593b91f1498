//! `socnav eval`: the suite runs in parallel and its numbers do not depend on the thread
//! count; the outputs are written.

mod common;

use common::{config, temp_dir};
use socnav_cli::eval::{evaluate, summarize, Suite};
use socnav_cli::eval_outputs::write_outputs;
use socnav_core::PipelineConfig;

#[test]
fn results_are_identical_on_one_and_two_threads() {
    let cfg = PipelineConfig::load(&config("pipelines/default.toml")).unwrap();
    let suite = Suite::load(&config("suites/default.toml")).unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evaluate(&cfg, &suite, Some(2), 5, false).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.len(), 8, "4 scenarios × 2 episodes");
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
    assert_eq!(one.iter().map(|r| r.seed).collect::<Vec<_>>(), vec![5, 6, 5, 6, 5, 6, 5, 6]);
    let summary = summarize(&one);
    assert!(summary.contains_key("all") && summary.contains_key("circle_crossing"));
    assert_eq!(summary["all"]["success"].n, 8);
    let dir = temp_dir("eval");
    let paths = write_outputs(&dir, "default", "default", &one).unwrap();
    let csv = std::fs::read_to_string(&paths[0]).unwrap();
    assert_eq!(csv.lines().count(), 9);
    assert!(csv.starts_with("scenario,seed,faults,success,human_collision"));
    let md = std::fs::read_to_string(&paths[2]).unwrap();
    assert!(md.contains("| spl |") && md.contains(" ± "));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&paths[1]).unwrap()).unwrap();
    assert_eq!(json["episodes"].as_array().unwrap().len(), 8);
}

#[test]
fn suite_errors_name_the_file_and_key() {
    let dir = temp_dir("suite");
    let p = dir.join("s.toml");
    std::fs::write(&p, "[suite]\nname = \"x\"\n\n[[scenario]]\nfile = \"nope.toml\"\n").unwrap();
    let err = Suite::load(&p).unwrap_err().to_string();
    assert!(err.contains("s.toml:5:1: `scenario[0].file`") && err.contains("does not exist"), "{err}");
}
