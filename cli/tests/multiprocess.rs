//! Pipelines as separate processes over iceoryx2: lockstep runs are bit-identical to
//! in-process runs, a killed stage stops the robot within the watchdog time and is named,
//! the restart policy brings it back, a launch after `kill -9` works, and two pipelines run
//! side by side without crosstalk.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::{repo, socnav};

/// These tests start many processes each; one at a time keeps a 2-core machine responsive
/// enough for the real-time ones.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

fn temp_dir(name: &str) -> common::TempFolder {
    common::temp_dir("mp", name)
}

/// The default pipeline renamed (its services are named after it) with a `[transport]` table.
fn pipeline(dir: &Path, name: &str, transport: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/pipelines/default.toml")).unwrap();
    let text = text.replacen("name = \"default\"", &format!("name = \"{name}\""), 1);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("{text}\n[transport]\n{transport}\n")).unwrap();
    path
}

/// The frontal approach, shortened to `seconds`.
fn short_scenario(dir: &Path, seconds: f64) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/scenarios/frontal_approach.toml")).unwrap();
    let path = dir.join("short.toml");
    std::fs::write(&path, text.replace("duration_s = 25.0", &format!("duration_s = {seconds:.1}"))).unwrap();
    path
}

/// Starts `socnav launch …` and streams its stderr lines.
fn launch(args: &[&str], extra: &[&Path]) -> (Child, mpsc::Receiver<String>) {
    let mut cmd = socnav();
    cmd.arg("launch").args(args);
    for p in extra {
        cmd.arg(p);
    }
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    (child, rx)
}

fn wait_for_line(rx: &mpsc::Receiver<String>, needle: &str, seen: &mut Vec<String>) -> String {
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        if let Ok(line) = rx.recv_timeout(Duration::from_millis(100)) {
            seen.push(line.clone());
            if line.contains(needle) {
                return line;
            }
        }
    }
    panic!("no line containing {needle:?}; saw:\n{}", seen.join("\n"));
}

fn pid_in(line: &str) -> u32 {
    line.split("pid ").nth(1).unwrap().split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
}

fn finish(child: Child, rx: mpsc::Receiver<String>, seen: Vec<String>) -> Vec<String> {
    let (status, seen) = finish_with_status(child, rx, seen);
    assert!(status.success(), "launcher failed: {status}\n{}", seen.join("\n"));
    seen
}

fn finish_with_status(
    mut child: Child,
    rx: mpsc::Receiver<String>,
    mut seen: Vec<String>,
) -> (std::process::ExitStatus, Vec<String>) {
    let status = child.wait().unwrap();
    seen.extend(rx.try_iter());
    // The stderr reader may still be draining.
    std::thread::sleep(Duration::from_millis(100));
    seen.extend(rx.try_iter());
    (status, seen)
}

fn alive(pid: u32) -> bool {
    // A zombie (exited, not yet reaped by its new parent) counts as gone.
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|stat| stat.rsplit(") ").next().is_some_and(|rest| !rest.starts_with('Z')))
}

/// Launches `p` on `s` (seed 1) and waits until its last stage is ready; returns the pids of
/// the four stages and the simulator as well.
fn launch_all_ready(
    p: &Path,
    s: &Path,
    name: &str,
) -> (Child, mpsc::Receiver<String>, Vec<String>, Vec<u32>) {
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[s, p]);
    let mut seen = Vec::new();
    let mut pids = Vec::new();
    for stage in ["perception", "forecaster", "social", "kinematic", "simulator"] {
        pids.push(pid_in(&wait_for_line(&rx, &format!("started {stage}"), &mut seen)));
    }
    wait_for_line(&rx, &format!("node {name}/kinematic: ready"), &mut seen);
    (child, rx, seen, pids)
}

/// `socnav run` of the same pipeline, scenario and seed records exactly `recording`.
fn assert_same_as_run(p: &Path, scenario: &Path, seed: &str, recording: &Path, dir: &Path) {
    let solo = dir.join("solo.jsonl");
    let out = socnav()
        .arg("run")
        .arg(p)
        .arg("--scenario")
        .arg(scenario)
        .args(["--seed", seed, "--record"])
        .arg(&solo)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(
        std::fs::read(recording).unwrap() == std::fs::read(&solo).unwrap(),
        "{} (seed {seed}) recorded something else than `socnav run`",
        p.display()
    );
}

fn frames(recording: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(recording)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn lockstep_launch_records_exactly_what_run_records() {
    let _one = serial();
    let dir = temp_dir("lockstep");
    let p = pipeline(&dir, "mp_lockstep", "mode = \"lockstep\"");
    let a = dir.join("A.jsonl");
    let scenario = repo().join("configs/scenarios/circle_crossing.toml");
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[&scenario, Path::new("--record"), &a, &p]);
    let _ = finish(child, rx, Vec::new());
    assert_same_as_run(&p, &scenario, "1", &a, &dir);
}

#[test]
fn killed_forecaster_stops_the_robot_within_the_watchdog_and_is_named() {
    let _one = serial();
    let dir = temp_dir("kill");
    let p = pipeline(&dir, "mp_kill", "mode = \"realtime\"\nwatchdog_ms = 300");
    let s = short_scenario(&dir, 6.0);
    let rec = dir.join("k.jsonl");
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[&s, Path::new("--record"), &rec, &p]);
    let mut seen = Vec::new();
    let forecaster = pid_in(&wait_for_line(&rx, "started forecaster", &mut seen));
    wait_for_line(&rx, "node mp_kill/kinematic: ready", &mut seen);
    std::thread::sleep(Duration::from_millis(2000));
    assert!(Command::new("kill").args(["-9", &forecaster.to_string()]).status().unwrap().success());
    let (status, seen) = finish_with_status(child, rx, seen);
    let died = format!("launcher: stage `forecaster` (pid {forecaster}) died: signal: 9");
    assert!(seen.iter().any(|l| l.contains(&died)), "{}", seen.join("\n"));
    // The episode ran without one of its stages: not a success for scripts either.
    assert_eq!(status.code(), Some(2), "{}", seen.join("\n"));
    assert!(seen.iter().any(|l| l.contains("ran without the forecaster stage")), "{}", seen.join("\n"));
    // From the first watchdog fault on, every command is zero and the robot comes to rest.
    let fr = frames(&rec);
    // The last tick with a live command, then only the watchdog's zero velocity.
    let last_good = fr.iter().rposition(|f| f["fault"].is_null()).unwrap();
    assert!(last_good >= 10, "the robot ran before the kill");
    assert!(last_good + 10 < fr.len(), "commands went on after the kill");
    for f in &fr[last_good + 1..] {
        // The watchdog names the stage that stopped answering, not the last one.
        let fault = f["fault"].as_str().unwrap_or_default();
        assert!(fault.contains("watchdog") && fault.contains("the forecaster stage"), "{f}");
        assert_eq!(f["cmd"], serde_json::json!([0.0, 0.0, 0.0]), "{f}");
    }
    let last = fr.last().unwrap();
    assert!(
        last["robot"]["vx"].as_f64().unwrap().abs() < 1e-9
            && last["robot"]["vy"].as_f64().unwrap().abs() < 1e-9
    );
    // Real time: the kill came ~2 s into the episode; zero velocity followed within the
    // 300 ms watchdog (plus a tick and scheduling slack).
    let stopped_at = fr[last_good + 1]["t_s"].as_f64().unwrap();
    assert!(stopped_at <= 2.0 + 0.3 + 0.4, "zero velocity only at t = {stopped_at} s");
}

#[test]
fn restart_policy_brings_a_dead_stage_back() {
    let _one = serial();
    let dir = temp_dir("restart");
    let p = pipeline(
        &dir,
        "mp_restart",
        "mode = \"realtime\"\nwatchdog_ms = 300\nrestart = \"on-failure\"\nmax_restarts = 2",
    );
    let s = short_scenario(&dir, 7.0);
    let rec = dir.join("r.jsonl");
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[&s, Path::new("--record"), &rec, &p]);
    let mut seen = Vec::new();
    let forecaster = pid_in(&wait_for_line(&rx, "started forecaster", &mut seen));
    wait_for_line(&rx, "node mp_restart/kinematic: ready", &mut seen);
    std::thread::sleep(Duration::from_millis(1500));
    assert!(Command::new("kill").args(["-9", &forecaster.to_string()]).status().unwrap().success());
    wait_for_line(&rx, "restarted `forecaster`", &mut seen);
    let _ = finish(child, rx, seen);
    // The restarted forecaster serves again: the episode ends under live commands (whether
    // the watchdog fired in between depends on how fast the restart was).
    let fr = frames(&rec);
    let tail = &fr[fr.len() - 10..];
    assert!(tail.iter().all(|f| f["fault"].is_null()), "faults at the end: {:?}", tail.last());
    assert!(
        tail.iter().any(|f| f["cmd"] != serde_json::json!([0.0, 0.0, 0.0])),
        "the robot is not driven any more"
    );
}

#[test]
fn a_launch_after_kill_minus_nine_works() {
    let _one = serial();
    let dir = temp_dir("stale");
    let p = pipeline(&dir, "mp_stale", "mode = \"realtime\"\nwatchdog_ms = 300");
    let s = short_scenario(&dir, 20.0);
    let (mut child, rx, seen, pids) = launch_all_ready(&p, &s, "mp_stale");
    drop((rx, seen));
    std::thread::sleep(Duration::from_millis(500));
    // Everything dies at once, without any chance to clean up.
    let _ = child.kill();
    for pid in pids {
        let _ = Command::new("kill").args(["-9", &pid.to_string()]).status();
    }
    let _ = child.wait();
    std::thread::sleep(Duration::from_millis(200));
    // Same pipeline name, same services: the next launch must clean up and run.
    let lock = pipeline(&dir, "mp_stale", "mode = \"lockstep\"");
    let (child, rx) = launch(&["--seed", "2", "--scenario"], &[&s, &lock]);
    let seen = finish(child, rx, Vec::new());
    assert!(seen.iter().any(|l| l.contains("removed the shared memory")), "{}", seen.join("\n"));
}

#[test]
fn two_pipelines_run_side_by_side_without_crosstalk() {
    let _one = serial();
    let dir = temp_dir("side");
    let scenario = repo().join("configs/scenarios/crossing.toml");
    let mut runs = Vec::new();
    for (name, seed) in [("mp_left", "3"), ("mp_right", "4")] {
        let p = pipeline(&dir, name, "mode = \"lockstep\"");
        let rec = dir.join(format!("{name}.jsonl"));
        let (child, rx) =
            launch(&["--seed", seed, "--scenario"], &[&scenario, Path::new("--record"), &rec, &p]);
        runs.push((p, rec, seed, child, rx));
    }
    for (p, rec, seed, child, rx) in runs {
        let _ = finish(child, rx, Vec::new());
        assert_same_as_run(&p, &scenario, seed, &rec, &dir);
    }
}

#[test]
fn a_stalled_stage_stops_the_robot_and_it_resumes_when_the_stage_does() {
    let _one = serial();
    let dir = temp_dir("stall");
    let p = pipeline(&dir, "mp_stall", "mode = \"realtime\"\nwatchdog_ms = 300");
    let s = short_scenario(&dir, 7.0);
    let rec = dir.join("s.jsonl");
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[&s, Path::new("--record"), &rec, &p]);
    let mut seen = Vec::new();
    let social = pid_in(&wait_for_line(&rx, "started social", &mut seen));
    wait_for_line(&rx, "node mp_stall/kinematic: ready", &mut seen);
    std::thread::sleep(Duration::from_millis(1500));
    assert!(Command::new("kill").args(["-STOP", &social.to_string()]).status().unwrap().success());
    std::thread::sleep(Duration::from_millis(1500));
    assert!(Command::new("kill").args(["-CONT", &social.to_string()]).status().unwrap().success());
    let _ = finish(child, rx, seen);
    let fr = frames(&rec);
    // The stall's watchdog, naming the social stage. (A stage's first answer can also miss the
    // watchdog on a loaded machine — CI saw perception's at t = 0.1 s — and is a fault of its
    // own, not the stall's.)
    let first = fr
        .iter()
        .position(|f| {
            f["fault"].as_str().is_some_and(|m| m.contains("watchdog") && m.contains("the social stage"))
        })
        .expect("the social stage's stall fired the watchdog");
    let stalled_end =
        fr[first..].iter().position(|f| f["fault"].is_null()).map(|i| i + first).expect("commands resumed");
    for f in &fr[first..stalled_end] {
        assert_eq!(f["cmd"], serde_json::json!([0.0, 0.0, 0.0]), "{f}");
    }
    assert!(fr[stalled_end..].iter().any(|f| f["cmd"] != serde_json::json!([0.0, 0.0, 0.0])));
}

#[test]
fn two_launches_of_the_same_pipeline_do_not_drive_each_others_robot() {
    let _one = serial();
    let dir = temp_dir("twins");
    let scenario = repo().join("configs/scenarios/crossing.toml");
    let p = pipeline(&dir, "mp_twins", "mode = \"lockstep\"");
    let mut runs = Vec::new();
    for seed in ["5", "6"] {
        let rec = dir.join(format!("twin{seed}.jsonl"));
        let (child, rx) =
            launch(&["--seed", seed, "--json", "--scenario"], &[&scenario, Path::new("--record"), &rec, &p]);
        runs.push((rec, seed, child, rx));
    }
    for (rec, seed, mut child, rx) in runs {
        let mut stdout = String::new();
        std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut stdout).unwrap();
        let _ = finish(child, rx, Vec::new());
        // Stage times are measured in the node processes, not reported here as zeros.
        let json: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
        assert_eq!(json["stage_time_ms"], serde_json::json!({}), "{json}");
        assert_same_as_run(&p, &scenario, seed, &rec, &dir);
    }
}

#[test]
fn the_stage_processes_exit_when_the_launcher_is_killed() {
    let _one = serial();
    let dir = temp_dir("orphans");
    let p = pipeline(&dir, "mp_orphans", "mode = \"realtime\"\nwatchdog_ms = 300");
    let s = short_scenario(&dir, 20.0);
    let (mut child, _rx, _seen, pids) = launch_all_ready(&p, &s, "mp_orphans");
    child.kill().unwrap(); // SIGKILL: the launcher cannot stop anything itself.
    let _ = child.wait();
    let deadline = Instant::now() + Duration::from_secs(5);
    while pids.iter().any(|&pid| alive(pid)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let left: Vec<_> = pids.iter().filter(|&&pid| alive(pid)).collect();
    for pid in &left {
        let _ = Command::new("kill").args(["-9", &pid.to_string()]).status();
    }
    assert!(left.is_empty(), "still running after the launcher's death: {left:?}");
}

#[test]
fn the_simulators_death_is_named_and_fails_the_launch() {
    let _one = serial();
    let dir = temp_dir("simdeath");
    let p = pipeline(&dir, "mp_simdeath", "mode = \"realtime\"\nwatchdog_ms = 300");
    let s = short_scenario(&dir, 20.0);
    let (child, rx) = launch(&["--seed", "1", "--scenario"], &[&s, &p]);
    let mut seen = Vec::new();
    let sim = pid_in(&wait_for_line(&rx, "started simulator", &mut seen));
    wait_for_line(&rx, "node mp_simdeath/kinematic: ready", &mut seen);
    std::thread::sleep(Duration::from_millis(500));
    assert!(Command::new("kill").args(["-9", &sim.to_string()]).status().unwrap().success());
    let (status, seen) = finish_with_status(child, rx, seen);
    assert!(!status.success(), "{}", seen.join("\n"));
    let named = format!("launcher: the simulator (pid {sim}) failed: signal: 9");
    assert!(seen.iter().any(|l| l.contains(&named)), "{}", seen.join("\n"));
}
