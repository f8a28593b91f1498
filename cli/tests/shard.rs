//! Sharded `eval` and `ablate` runs joined by `socnav merge` write exactly the files of the
//! unsharded run; a missing or foreign shard is refused with what to do.

mod common;

use std::path::Path;

use common::{repo, socnav, temp_dir};

fn ok(args: &[&str]) -> String {
    let out = socnav().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs between {} and {}", a.display(), b.display());
    }
}

#[test]
fn three_eval_shards_merged_equal_the_unsharded_run_and_a_missing_one_is_named() {
    let dir = temp_dir("shard", "eval");
    let (whole, sharded) = (dir.join("whole"), dir.join("sharded"));
    let common = [
        "configs/pipelines/default.toml",
        "--suite",
        "configs/suites/default.toml",
        "--episodes",
        "3",
        "--seed",
        "5",
    ];
    let mut args = vec!["eval"];
    args.extend(common);
    ok(&[&args[..], &["--out", whole.to_str().unwrap(), "--json"]].concat());
    for i in 0..3 {
        let shard = format!("{i}/3");
        ok(&[&args[..], &["--out", sharded.to_str().unwrap(), "--shard", &shard]].concat());
    }
    // Balanced: 12 episodes of four scenarios, no shard empty.
    for i in 0..3 {
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(sharded.join(format!("shards/{i}.json"))).unwrap())
                .unwrap();
        assert!(m["jobs"].as_u64().unwrap() >= 2, "{m}");
        assert_eq!(m["total_jobs"], 12);
    }
    ok(&["merge", sharded.to_str().unwrap()]);
    same_files(&whole, &sharded, &["episodes.csv", "results.json", "summary.md"]);

    std::fs::remove_file(sharded.join("shards/1.csv")).unwrap();
    let out = socnav().args(["merge", sharded.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("shard 1 of 3 missing") && err.contains("--shard I/3"),
        "{err}"
    );
}

#[test]
fn ablate_shards_merged_equal_the_unsharded_run_and_a_shard_of_another_run_is_refused() {
    let dir = temp_dir("shard", "ablate");
    let root = repo().canonicalize().unwrap();
    let experiment = dir.join("tiny.toml");
    let text = |seed: u64| {
        format!(
            "[experiment]\nname = \"tiny\"\nbase = \"{}\"\nsuite = \"{}\"\nseed = {seed}\nepisodes = 2\n\n\
             [[variant]]\nname = \"cv\"\n\n[[variant]]\nname = \"static, forecasts off\"\nset = {{ \"forecaster.plugin\" = \"static\" }}\n",
            root.join("configs/pipelines/default.toml").display(),
            root.join("configs/suites/default.toml").display()
        )
    };
    std::fs::write(&experiment, text(1)).unwrap();
    let (whole, sharded) = (dir.join("whole"), dir.join("sharded"));
    let exp = experiment.to_str().unwrap();
    ok(&["ablate", exp, "--out", whole.to_str().unwrap()]);
    for i in 0..2 {
        ok(&["ablate", exp, "--out", sharded.to_str().unwrap(), "--shard", &format!("{i}/2")]);
    }
    ok(&["merge", sharded.to_str().unwrap()]);
    let mut names = vec!["episodes.csv".to_owned(), "results.json".to_owned(), "table.md".to_owned()];
    names.extend(["success", "min_dist_to_human_m"].map(|m| format!("charts/{m}.svg")));
    same_files(&whole, &sharded, &names.iter().map(String::as_str).collect::<Vec<_>>());

    // Shard 1 rerun after the experiment changed: from another run, refused.
    std::fs::write(&experiment, text(2)).unwrap();
    ok(&["ablate", exp, "--out", sharded.to_str().unwrap(), "--shard", "1/2"]);
    let out = socnav().args(["merge", sharded.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("another run"), "{err}");
}
