//! `socnav launch PIPELINE --scenario SCENARIO`: every stage as its own process plus the
//! simulator process, supervised. The launcher names any stage process that dies, restarts it
//! when `[transport] restart = "on-failure"`, cleans the shared memory it left, and stops
//! everything when the episode ends.
//!
//! Each launch has its own services namespace (`launch-<pid>`, unless `[transport] namespace`
//! names one), so two launches of one pipeline never drive each other's robot. Every child
//! exits on its own when the launcher is gone, even after `kill -9` (`--exit-with-parent`).

use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use anyhow::Context;
use socnav_core::config::RestartPolicy;
use socnav_core::{PipelineConfig, StageKind};
use socnav_transport::{cleanup_dead_nodes, init_logging};

use super::run::RunArgs;

struct StageProcess {
    kind: StageKind,
    child: Child,
    restarts: u32,
}

/// What every child is told: its namespace, and to exit with this launcher.
fn child_args(namespace: &str) -> [String; 4] {
    ["--namespace".into(), namespace.to_owned(), "--exit-with-parent".into(), std::process::id().to_string()]
}

fn spawn_stage(pipeline: &std::path::Path, kind: StageKind, namespace: &str) -> anyhow::Result<Child> {
    Command::new(std::env::current_exe()?)
        .arg("node")
        .arg(pipeline)
        .args(["--stage", kind.table_name()])
        .args(child_args(namespace))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .with_context(|| format!("starting the {kind} stage"))
}

fn terminate(child: &mut Child) {
    let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
    let deadline = Instant::now() + Duration::from_secs(2);
    while Instant::now() < deadline {
        if matches!(child.try_wait(), Ok(Some(_))) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// Runs `socnav launch` (same arguments as `socnav run`).
pub fn run(a: RunArgs) -> anyhow::Result<ExitCode> {
    init_logging();
    let cfg = PipelineConfig::load(&a.pipeline)?;
    let cleaned = cleanup_dead_nodes();
    if cleaned > 0 {
        socnav_cli::say!("launcher: removed the shared memory of {cleaned} dead node(s) from an earlier run");
    }
    let namespace = match cfg.transport.namespace.as_str() {
        "" => format!("launch-{}", std::process::id()),
        ns => ns.to_owned(),
    };
    let mut stages = Vec::new();
    for kind in StageKind::ALL {
        let child = spawn_stage(&a.pipeline, kind, &namespace)?;
        socnav_cli::say!("launcher: started {kind} (pid {})", child.id());
        stages.push(StageProcess { kind, child, restarts: 0 });
    }
    let mut sim = Command::new(std::env::current_exe()?);
    sim.arg("sim-node")
        .arg(&a.pipeline)
        .arg("--scenario")
        .arg(&a.scenario)
        .args(["--seed", &a.seed.to_string()])
        .args(child_args(&namespace));
    if let Some(r) = &a.record {
        sim.arg("--record").arg(r);
    }
    if let Some(p) = &a.picture {
        sim.arg("--picture").arg(p);
    }
    if a.json {
        sim.arg("--json");
    }
    let mut sim = sim.stdin(Stdio::null()).spawn().context("starting the simulator process")?;
    socnav_cli::say!("launcher: started simulator (pid {}), services namespace `{namespace}`", sim.id());
    let mut stages_lost = Vec::new();

    let status = loop {
        if let Some(status) = sim.try_wait()? {
            break status;
        }
        for s in &mut stages {
            let Some(status) = s.child.try_wait()? else { continue };
            socnav_cli::say!("launcher: stage `{}` (pid {}) died: {status}", s.kind, s.child.id());
            cleanup_dead_nodes();
            if cfg.transport.restart == RestartPolicy::OnFailure && s.restarts < cfg.transport.max_restarts {
                s.child = spawn_stage(&a.pipeline, s.kind, &namespace)?;
                s.restarts += 1;
                socnav_cli::say!(
                    "launcher: restarted `{}` (pid {}, restart {} of {})",
                    s.kind,
                    s.child.id(),
                    s.restarts,
                    cfg.transport.max_restarts
                );
            } else {
                // Leave it dead; keep polling the others (its slot now holds the dead child).
                s.restarts = u32::MAX;
                stages_lost.push(s.kind);
            }
        }
        stages.retain(|s| s.restarts != u32::MAX);
        std::thread::sleep(Duration::from_millis(50));
    };
    for s in &mut stages {
        terminate(&mut s.child);
    }
    cleanup_dead_nodes();
    if !status.success() {
        socnav_cli::say!("launcher: the simulator (pid {}) failed: {status}", sim.id());
        return Ok(ExitCode::from(status.code().map_or(1, |c| c.clamp(1, 255)) as u8));
    }
    if !stages_lost.is_empty() {
        let names: Vec<_> = stages_lost.iter().map(|k| k.table_name()).collect();
        socnav_cli::say!("launcher: the episode ran without the {} stage(s), which died", names.join(", "));
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}
