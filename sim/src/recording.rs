//! Episode recordings: a header and one [`Frame`] per simulation step, written as JSON Lines
//! (`socnav-recording/1`) so that tools can stream them. Floats are written with shortest
//! round-trip formatting, so a recording is bit-identical for identical episodes.

use std::io::{BufRead, BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::scenario::ObstacleSpec;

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
}

/// The robot in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotFrame {
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
    /// World velocity x, m/s.
    pub vx: f64,
    /// World velocity y, m/s.
    pub vy: f64,
    /// Turn rate, rad/s.
    pub omega: f64,
}

/// One pedestrian in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PedestrianFrame {
    /// Identity.
    pub id: u32,
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Radius, m.
    pub radius_m: f64,
}

/// The state after one simulation step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Robot state.
    pub robot: RobotFrame,
    /// The command being applied (vx, vy, ω).
    pub cmd: [f64; 3],
    /// Pedestrians in the scene.
    pub pedestrians: Vec<PedestrianFrame>,
    /// A stage fault reported at this step, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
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
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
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
        let io = |source| RecordingError::Io { path: path.display().to_string(), source };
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
        let file =
            std::fs::File::open(path).map_err(|source| RecordingError::Io { path: name.clone(), source })?;
        let mut lines = std::io::BufReader::new(file).lines();
        let err = |line, message: String| RecordingError::Format { path: name.clone(), line, message };
        let first = lines
            .next()
            .ok_or_else(|| err(1, "empty file".into()))?
            .map_err(|source| RecordingError::Io { path: name.clone(), source })?;
        let header: RecordingHeader =
            serde_json::from_str(&first).map_err(|e| err(1, format!("bad header: {e}")))?;
        if header.format != FORMAT {
            return Err(err(1, format!("format {:?}, expected {FORMAT:?}", header.format)));
        }
        let mut frames = Vec::new();
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|source| RecordingError::Io { path: name.clone(), source })?;
            if line.trim().is_empty() {
                continue;
            }
            frames.push(serde_json::from_str(&line).map_err(|e| err(i + 2, e.to_string()))?);
        }
        Ok(Self { header, frames })
    }
}
