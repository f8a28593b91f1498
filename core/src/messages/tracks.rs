//! [`Tracks`]: the agents (pedestrians) perception believes are around the robot.

use super::{finite, CapacityError, CheckFinite, MAX_AGENTS};
use crate::geometry::Vec2;

/// One tracked agent in the world frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackedAgent {
    /// Track identity, stable while the track lives.
    pub id: u32,
    /// Explicit padding so the layout is the same on every platform.
    pub _reserved: u32,
    /// Position, m.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Radius of the agent's footprint, m.
    pub radius_m: f64,
    /// Position covariance, row-major 2×2, m².
    pub position_cov_m2: [f64; 4],
}

/// The set of agents tracked at `time_s`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Tracks {
    /// Time of the estimate, seconds since the episode start.
    pub time_s: f64,
    /// Number of valid entries in `agents`.
    pub count: u32,
    /// Explicit padding.
    pub _reserved: u32,
    /// The agents; only the first `count` are meaningful.
    pub agents: [TrackedAgent; MAX_AGENTS],
}

impl Default for Tracks {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Tracks {
    /// No agents.
    pub const EMPTY: Tracks = Tracks {
        time_s: 0.0,
        count: 0,
        _reserved: 0,
        agents: [TrackedAgent {
            id: 0,
            _reserved: 0,
            position: Vec2::ZERO,
            velocity: Vec2::ZERO,
            radius_m: 0.0,
            position_cov_m2: [0.0; 4],
        }; MAX_AGENTS],
    };

    /// Removes every agent.
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Appends an agent, or fails when [`MAX_AGENTS`] are already held.
    pub fn push(&mut self, agent: TrackedAgent) -> Result<(), CapacityError> {
        let n = self.count as usize;
        if n >= MAX_AGENTS {
            return Err(CapacityError { message: "Tracks", capacity: MAX_AGENTS });
        }
        self.agents[n] = agent;
        self.count += 1;
        Ok(())
    }

    /// The valid agents.
    pub fn as_slice(&self) -> &[TrackedAgent] {
        &self.agents[..self.count as usize]
    }

    /// Number of valid agents.
    pub fn len(&self) -> usize {
        self.count as usize
    }

    /// True when no agent is tracked.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl CheckFinite for Tracks {
    fn first_non_finite(&self) -> Option<&'static str> {
        for a in self.as_slice() {
            if !a.position.is_finite() {
                return Some("tracks.position");
            }
            if !a.velocity.is_finite() {
                return Some("tracks.velocity");
            }
            if !finite(a.radius_m) || !a.position_cov_m2.iter().all(|v| v.is_finite()) {
                return Some("tracks.radius_or_covariance");
            }
        }
        None
    }
}
