//! Episode recordings: a header and one [`Frame`] per simulation step, written as JSON Lines
//! (`socnav-recording/1`) so that tools can stream them. Floats are written with shortest
//! round-trip formatting, so a recording is bit-identical for identical episodes.

use std::io::{BufRead, BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::frame::{Frame, PedestrianFrame, RobotFrame};
use crate::map::ObstacleSpec;

/// The recording format tag.
pub const FORMAT: &str = "socnav-recording/1";

/// What the episode was.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordingHeader {
    /// Always [`FORMAT`].
    pub format: String,
    /// Scenario name.
    pub scenario: String,
    /// Pipeline name.
    pub pipeline: String,
    /// Seed.
    pub seed: u64,
    /// Simulation step, s.
    pub dt_s: f64,
    /// Time limit, s.
    pub duration_s: f64,
    /// Robot footprint radius, m.
    pub robot_radius_m: f64,
    /// Robot start, m.
    pub robot_start: [f64; 2],
    /// Robot goal, m.
    pub goal: [f64; 2],
    /// Goal tolerance, m.
    pub goal_tolerance_m: f64,
    /// Static obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// How the episode's collisions are scored (recordings without it were written before
    /// swept collisions became the default: end of step).
    #[serde(default = "crate::scoring::ScoringSpec::before_swept_default")]
    pub scoring: crate::scoring::ScoringSpec,
}

/// A whole episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// What was run.
    pub header: RecordingHeader,
    /// Frame 0 is the initial state; then one per step.
    pub frames: Vec<Frame>,
}

/// Reading or writing a recording failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordingError {
    /// File I/O.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error (in the message, not also a `source`, which `{:#}` would print again).
        error: std::io::Error,
    },
    /// Malformed content.
    #[error("{path}:{line}: {message}")]
    Format {
        /// The file.
        path: String,
        /// Line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl Recording {
    /// Writes JSON Lines: the header, then one frame per line.
    pub fn write_jsonl(&self, path: &Path) -> Result<(), RecordingError> {
        let io = |source| RecordingError::Io { path: path.display().to_string(), error: source };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut w = BufWriter::new(std::fs::File::create(path).map_err(io)?);
        self.write_to(&mut w).map_err(io)?;
        w.flush().map_err(io)
    }

    /// Writes JSON Lines to any writer.
    pub fn write_to(&self, w: &mut impl Write) -> std::io::Result<()> {
        serde_json::to_writer(&mut *w, &self.header)?;
        w.write_all(b"\n")?;
        for f in &self.frames {
            serde_json::to_writer(&mut *w, f)?;
            w.write_all(b"\n")?;
        }
        Ok(())
    }

    /// Reads a file written by [`write_jsonl`](Self::write_jsonl).
    pub fn read_jsonl(path: &Path) -> Result<Self, RecordingError> {
        let name = path.display().to_string();
        let file = std::fs::File::open(path)
            .map_err(|source| RecordingError::Io { path: name.clone(), error: source })?;
        let mut lines = std::io::BufReader::new(file).lines();
        let err = |line, message: String| RecordingError::Format { path: name.clone(), line, message };
        let first = lines
            .next()
            .ok_or_else(|| err(1, "empty file".into()))?
            .map_err(|source| RecordingError::Io { path: name.clone(), error: source })?;
        let header: RecordingHeader =
            serde_json::from_str(&first).map_err(|e| err(1, format!("bad header: {e}")))?;
        if header.format != FORMAT {
            return Err(err(1, format!("format {:?}, expected {FORMAT:?}", header.format)));
        }
        if !(header.dt_s.is_finite() && header.dt_s > 0.0) {
            return Err(err(1, format!("`dt_s` must be > 0, got {}", header.dt_s)));
        }
        if !(header.duration_s.is_finite() && header.duration_s > 0.0) {
            return Err(err(1, format!("`duration_s` must be > 0, got {}", header.duration_s)));
        }
        let mut frames: Vec<Frame> = Vec::new();
        let mut last_line = 1;
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|source| RecordingError::Io { path: name.clone(), error: source })?;
            if line.trim().is_empty() {
                continue;
            }
            let frame: Frame = serde_json::from_str(&line).map_err(|e| err(i + 2, e.to_string()))?;
            let expected_s = frames.len() as f64 * header.dt_s;
            if (frame.t_s - expected_s).abs() > header.dt_s / 2.0 {
                return Err(err(
                    i + 2,
                    format!(
                        "frame at t = {} s where t = {expected_s:.3} s was expected: a frame is missing or out of order",
                        frame.t_s
                    ),
                ));
            }
            frames.push(frame);
            last_line = i + 2;
        }
        let last = frames.last().ok_or_else(|| err(2, "no frames after the header".into()))?;
        let to_goal_m =
            socnav_core::geometry::hypot(last.robot.x - header.goal[0], last.robot.y - header.goal[1]);
        let ran_to_the_end = last.t_s >= header.duration_s - header.dt_s / 2.0;
        // With `terminate_on_collision` an episode also ends at its first collision.
        let ended_by_collision = header.scoring.terminate_on_collision && {
            let map = crate::map::StaticMap::new(&header.obstacles);
            let previous = frames.len().checked_sub(2).map(|k| &frames[k]);
            let mut people = Vec::new();
            let wall = crate::scoring::contacts(
                header.scoring.collision,
                &map,
                header.robot_radius_m,
                previous,
                last,
                &mut people,
            );
            wall || !people.is_empty()
        };
        if !ran_to_the_end && !ended_by_collision && to_goal_m > header.goal_tolerance_m {
            return Err(err(
                last_line,
                format!(
                    "the recording ends at t = {} s, before the episode did (duration {} s, goal {to_goal_m:.2} m away): the file is truncated",
                    last.t_s, header.duration_s
                ),
            ));
        }
        Ok(Self { header, frames })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(frames: usize) -> Recording {
        let header = RecordingHeader {
            format: FORMAT.into(),
            scenario: "s".into(),
            pipeline: "p".into(),
            seed: 1,
            dt_s: 0.1,
            duration_s: 1.0,
            robot_radius_m: 0.3,
            robot_start: [0.0, 0.0],
            goal: [5.0, 0.0],
            goal_tolerance_m: 0.3,
            obstacles: Vec::new(),
            scoring: Default::default(),
        };
        let robot = RobotFrame { x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0 };
        let frames = (0..frames)
            .map(|i| Frame {
                t_s: i as f64 * 0.1,
                robot,
                cmd: [0.0; 3],
                pedestrians: Vec::new(),
                fault: None,
                stages: None,
            })
            .collect();
        Recording { header, frames }
    }

    fn read_lines(name: &str, lines: &[String]) -> Result<Recording, RecordingError> {
        let path = std::env::temp_dir().join(format!("socnav-recording-{}-{name}.jsonl", std::process::id()));
        std::fs::write(&path, lines.join("\n")).unwrap();
        let r = Recording::read_jsonl(&path);
        std::fs::remove_file(&path).ok();
        r
    }

    fn lines_of(r: &Recording) -> Vec<String> {
        let mut bytes = Vec::new();
        r.write_to(&mut bytes).unwrap();
        String::from_utf8(bytes).unwrap().lines().map(str::to_owned).collect()
    }

    #[test]
    fn a_recording_without_a_rule_is_scored_at_the_end_of_each_step_and_a_new_one_swept() {
        use crate::scoring::CollisionCheck;
        let r = recording(11);
        assert_eq!(r.header.scoring.collision, CollisionCheck::Swept);
        let mut lines = lines_of(&r);
        let mut header: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
        assert!(header.as_object_mut().unwrap().remove("scoring").is_some(), "{}", lines[0]);
        lines[0] = header.to_string();
        let old = read_lines("no-rule", &lines).unwrap();
        assert_eq!(old.header.scoring.collision, CollisionCheck::EndOfStep);
    }

    #[test]
    fn a_whole_recording_reads_back() {
        let r = recording(11);
        assert_eq!(read_lines("whole", &lines_of(&r)).unwrap(), r);
    }

    #[test]
    fn a_recording_cut_at_a_line_boundary_is_refused() {
        let lines = lines_of(&recording(11));
        let err = read_lines("cut", &lines[..8]).unwrap_err().to_string();
        assert!(err.contains("the file is truncated") && err.contains(":8:"), "{err}");
        let err = read_lines("header-only", &lines[..1]).unwrap_err().to_string();
        assert!(err.contains("no frames"), "{err}");
    }

    #[test]
    fn a_missing_frame_and_a_zero_time_step_are_refused() {
        let mut lines = lines_of(&recording(11));
        lines.remove(4);
        let err = read_lines("gap", &lines).unwrap_err().to_string();
        assert!(err.contains("a frame is missing or out of order"), "{err}");
        let mut r = recording(11);
        r.header.dt_s = 0.0;
        let err = read_lines("dt", &lines_of(&r)).unwrap_err().to_string();
        assert!(err.contains("`dt_s` must be > 0"), "{err}");
    }
}
