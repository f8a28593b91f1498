//! A real sweep through a real SLURM scheduler: `socnav slurm … --submit` on the one-node
//! cluster `scripts/slurm-local.sh up` starts (`cargo xtask test` starts it and sets
//! `SOCNAV_REQUIRE_SLURM=1`), the merge job awaited, its results compared byte for byte with a
//! local `socnav ablate` of the same experiment.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::{repo, socnav, temp_dir};

fn slurm_available() -> bool {
    std::process::Command::new("sinfo").arg("-h").output().is_ok_and(|o| o.status.success())
}

fn ok(args: &[&str]) -> String {
    let out = socnav().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Waits until `job` has left the queue.
fn wait_for(job: &str, limit: Duration) {
    let start = Instant::now();
    loop {
        let out = std::process::Command::new("squeue").args(["-h", "-j", job]).output().unwrap();
        if String::from_utf8_lossy(&out.stdout).trim().is_empty() {
            return;
        }
        assert!(start.elapsed() < limit, "job {job} still queued after {limit:?}");
        std::thread::sleep(Duration::from_millis(500));
    }
}

#[test]
fn a_sweep_through_sbatch_merges_to_the_local_ablation_byte_for_byte() {
    if !slurm_available() {
        assert!(
            std::env::var_os("SOCNAV_REQUIRE_SLURM").is_none(),
            "SOCNAV_REQUIRE_SLURM is set but no SLURM cluster answers (scripts/slurm-local.sh up)"
        );
        eprintln!("no SLURM cluster here: skipped (cargo xtask test starts one and requires it)");
        return;
    }
    let dir = temp_dir("slurm", "sweep");
    let root = repo().canonicalize().unwrap();
    let experiment = dir.join("tiny.toml");
    std::fs::write(
        &experiment,
        format!(
            "[experiment]\nname = \"tiny\"\nbase = \"{}\"\nsuite = \"{}\"\nseed = 3\nepisodes = 2\n\n\
             [[variant]]\nname = \"cv\"\n\n[[variant]]\nname = \"static\"\nset = {{ \"forecaster.plugin\" = \"static\" }}\n",
            root.join("configs/pipelines/default.toml").display(),
            root.join("configs/suites/default.toml").display()
        ),
    )
    .unwrap();
    let (local, sweep) = (dir.join("local"), dir.join("sweep"));
    let exp = experiment.to_str().unwrap();
    ok(&["ablate", exp, "--out", local.to_str().unwrap()]);
    let printed = ok(&[
        "slurm",
        exp,
        "--out",
        sweep.to_str().unwrap(),
        "--shards",
        "3",
        "--cpus",
        "1",
        "--array-limit",
        "2",
        "--time",
        "00:10:00",
        "--submit",
    ]);
    let jobs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep.join("jobs.json")).unwrap()).unwrap();
    let merge = jobs["merge"].as_str().unwrap().to_owned();
    assert!(printed.contains(&merge), "{printed}");
    wait_for(&merge, Duration::from_secs(300));
    let canonical = sweep.canonicalize().unwrap();
    for name in ["episodes.csv", "results.json", "table.md", "charts/success.svg"] {
        let (a, b) = (std::fs::read(local.join(name)), std::fs::read(canonical.join(name)));
        assert!(b.is_ok(), "the merge job wrote no {name}: logs in {}", sweep.join("logs").display());
        assert!(a.unwrap() == b.unwrap(), "{name} differs from the local run");
    }
    // Nothing missing: a resubmission has nothing to do.
    let again = ok(&["slurm", "--resubmit-missing", sweep.to_str().unwrap()]);
    assert!(again.contains("nothing to resubmit"), "{again}");
    // A lost shard is resubmitted alone, and merged again.
    std::fs::remove_file(canonical.join("shards/1.csv")).unwrap();
    let again = ok(&["slurm", "--resubmit-missing", sweep.to_str().unwrap()]);
    assert!(again.contains("resubmitted shards [1]"), "{again}");
    let jobs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep.join("jobs.json")).unwrap()).unwrap();
    wait_for(jobs["merge"].as_str().unwrap(), Duration::from_secs(300));
    assert!(Path::new(&canonical.join("shards/1.csv")).is_file());
    assert_eq!(
        std::fs::read(local.join("episodes.csv")).unwrap(),
        std::fs::read(canonical.join("episodes.csv")).unwrap()
    );
}
