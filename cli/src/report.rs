//! What `socnav run` prints: a short table for people, or one JSON object for scripts
//! (keys `success`, `collisions`, `time_to_goal_s`, `path_length_m`, `min_ped_dist_m`, …).

use serde::Serialize;
use socnav_core::StageKind;
use socnav_sim::episode::EpisodeOutcome;

/// Mean and worst time of one stage, ms.
#[derive(Clone, Debug, Serialize)]
pub struct StageTime {
    /// Mean per call, ms.
    pub mean_ms: f64,
    /// Worst call, ms.
    pub max_ms: f64,
}

/// The machine-readable summary of one episode.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// Reached the goal in time without collision.
    pub success: bool,
    /// Collision onsets (people + obstacles).
    pub collisions: u32,
    /// Time the goal was reached, s (null if never).
    pub time_to_goal_s: Option<f64>,
    /// Robot path length, m.
    pub path_length_m: f64,
    /// Smallest edge-to-edge distance to a pedestrian, m (null if nobody).
    pub min_ped_dist_m: Option<f64>,
    /// Collision onsets with people.
    pub human_collisions: u32,
    /// Collision onsets with obstacles.
    pub obstacle_collisions: u32,
    /// The time limit ran out.
    pub timeout: bool,
    /// Scenario name.
    pub scenario: String,
    /// Pipeline name.
    pub pipeline: String,
    /// Seed.
    pub seed: u64,
    /// Pipeline ticks run.
    pub ticks: u64,
    /// Number of ticks a stage fault stopped the robot.
    pub stage_faults: usize,
    /// The first few fault messages.
    pub fault_messages: Vec<String>,
    /// Per-stage time, keyed by stage; only stages timed in this process (empty under
    /// `socnav launch`, where each `socnav node` prints its own).
    pub stage_time_ms: std::collections::BTreeMap<String, StageTime>,
}

impl RunReport {
    /// Summarises an episode.
    pub fn new(o: &EpisodeOutcome) -> Self {
        let m = &o.metrics;
        let stage_time_ms = StageKind::ALL
            .iter()
            .zip(o.timings.iter())
            .filter(|(_, t)| t.calls > 0)
            .map(|(k, t)| {
                (
                    k.table_name().to_owned(),
                    StageTime { mean_ms: t.mean_ns() / 1e6, max_ms: t.max_ns as f64 / 1e6 },
                )
            })
            .collect();
        Self {
            success: m.success,
            collisions: m.collisions,
            time_to_goal_s: m.time_to_goal_s,
            path_length_m: m.path_length_m,
            min_ped_dist_m: m.min_ped_dist_m,
            human_collisions: m.human_collisions,
            obstacle_collisions: m.obstacle_collisions,
            timeout: m.timeout,
            scenario: o.recording.header.scenario.clone(),
            pipeline: o.recording.header.pipeline.clone(),
            seed: o.recording.header.seed,
            ticks: o.ticks,
            stage_faults: o.faults.len(),
            fault_messages: o
                .faults
                .iter()
                .take(5)
                .map(|f| format!("t={:.2}s: {}", f.t_s, f.message))
                .collect(),
            stage_time_ms,
        }
    }

    /// The human-readable table.
    pub fn to_text(&self) -> String {
        let opt = |v: Option<f64>, unit: &str| v.map_or("—".to_owned(), |x| format!("{x:.2} {unit}"));
        let mut s = format!(
            "pipeline {} · scenario {} · seed {}\n\
             success          {}\n\
             collisions       {} (people {}, obstacles {})\n\
             time to goal     {}\n\
             path length      {:.2} m\n\
             min ped distance {}\n\
             stage faults     {}\n",
            self.pipeline,
            self.scenario,
            self.seed,
            if self.success {
                "yes"
            } else if self.timeout {
                "no (timeout)"
            } else {
                "no"
            },
            self.collisions,
            self.human_collisions,
            self.obstacle_collisions,
            opt(self.time_to_goal_s, "s"),
            self.path_length_m,
            opt(self.min_ped_dist_m, "m"),
            self.stage_faults,
        );
        for m in &self.fault_messages {
            s.push_str(&format!("  fault: {m}\n"));
        }
        // Stages in other processes are timed there (each `socnav node` prints its own).
        if !self.stage_time_ms.is_empty() {
            s.push_str("stage time (mean / max per tick):");
            for k in StageKind::ALL {
                if let Some(t) = self.stage_time_ms.get(k.table_name()) {
                    s.push_str(&format!(" {} {:.3}/{:.3} ms;", k.table_name(), t.mean_ms, t.max_ms));
                }
            }
            s.push('\n');
        }
        s
    }
}
