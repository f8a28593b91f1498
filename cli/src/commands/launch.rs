//! `socnav launch PIPELINE --scenario SCENARIO`: every stage as its own process plus the
//! simulator process, supervised. The launcher names any stage process that dies, restarts it
//! when `[transport] restart = "on-failure"`, cleans the shared memory it left, and stops
//! everything when the episode ends.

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

fn spawn_stage(pipeline: &std::path::Path, kind: StageKind) -> anyhow::Result<Child> {
    Command::new(std::env::current_exe()?)
        .arg("node")
        .arg(pipeline)
        .args(["--stage", kind.table_name()])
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
        eprintln!("launcher: removed the shared memory of {cleaned} dead node(s) from an earlier run");
    }
    let mut stages = Vec::new();
    for kind in StageKind::ALL {
        let child = spawn_stage(&a.pipeline, kind)?;
        eprintln!("launcher: started {kind} (pid {})", child.id());
        stages.push(StageProcess { kind, child, restarts: 0 });
    }
    let mut sim = Command::new(std::env::current_exe()?);
    sim.arg("sim-node")
        .arg(&a.pipeline)
        .arg("--scenario")
        .arg(&a.scenario)
        .args(["--seed", &a.seed.to_string()]);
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
    eprintln!("launcher: started simulator (pid {})", sim.id());

    let status = loop {
        if let Some(status) = sim.try_wait()? {
            break status;
        }
        for s in &mut stages {
            let Some(status) = s.child.try_wait()? else { continue };
            eprintln!("launcher: stage `{}` (pid {}) died: {status}", s.kind, s.child.id());
            cleanup_dead_nodes();
            if cfg.transport.restart == RestartPolicy::OnFailure && s.restarts < cfg.transport.max_restarts {
                s.child = spawn_stage(&a.pipeline, s.kind)?;
                s.restarts += 1;
                eprintln!(
                    "launcher: restarted `{}` (pid {}, restart {} of {})",
                    s.kind,
                    s.child.id(),
                    s.restarts,
                    cfg.transport.max_restarts
                );
            } else {
                // Leave it dead; keep polling the others (its slot now holds the dead child).
                s.restarts = u32::MAX;
            }
        }
        stages.retain(|s| s.restarts != u32::MAX);
        std::thread::sleep(Duration::from_millis(50));
    };
    for s in &mut stages {
        terminate(&mut s.child);
    }
    cleanup_dead_nodes();
    Ok(if status.success() { ExitCode::SUCCESS } else { ExitCode::from(status.code().unwrap_or(1) as u8) })
}
