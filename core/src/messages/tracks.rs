//! [`Tracks`]: the agents (pedestrians) perception believes are around the robot.

use super::check::{all_finite, within_capacity};
use super::{CapacityError, CheckMessage, MessageFault, MAX_AGENTS};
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

impl TrackedAgent {
    /// √(largest eigenvalue) of the position covariance: the track's position σ along its
    /// least certain direction, m (0 for ground truth; never NaN for a finite covariance).
    pub fn position_sigma_m(&self) -> f64 {
        let [a, b, _, c] = self.position_cov_m2;
        let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        (0.5 * (a + c) + spread).max(0.0).sqrt()
    }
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
        &self.agents[..self.len()]
    }

    /// Number of valid agents (`count`, never more than the capacity).
    pub fn len(&self) -> usize {
        (self.count as usize).min(MAX_AGENTS)
    }

    /// True when no agent is tracked.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl CheckMessage for Tracks {
    fn check(&self) -> Result<(), MessageFault> {
        within_capacity("tracks.count", self.count, MAX_AGENTS)?;
        all_finite("tracks.time_s", &[self.time_s])?;
        for a in self.as_slice() {
            all_finite("tracks.position", &[a.position.x, a.position.y])?;
            all_finite("tracks.velocity", &[a.velocity.x, a.velocity.y])?;
            all_finite("tracks.radius_or_covariance", &[a.radius_m])?;
            all_finite("tracks.radius_or_covariance", &a.position_cov_m2)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_past_capacity_is_a_fault_not_a_panic() {
        let mut t = Tracks::EMPTY;
        t.count = u32::MAX;
        assert!(matches!(t.first_fault(), Some(MessageFault::OverCapacity { field: "tracks.count", .. })));
        assert_eq!(t.as_slice().len(), MAX_AGENTS);
        t.count = 1;
        t.agents[0].velocity.x = f64::NAN;
        assert_eq!(t.first_fault(), Some(MessageFault::NonFinite("tracks.velocity")));
    }

    #[test]
    fn position_sigma_is_the_largest_axis_of_the_covariance() {
        let mut a = TrackedAgent::default();
        assert_eq!(a.position_sigma_m(), 0.0);
        a.position_cov_m2 = [0.04, 0.0, 0.0, 0.25];
        assert!((a.position_sigma_m() - 0.5).abs() < 1e-12);
        // Rotated by 45°: eigenvalues 0.3 ± 0.2.
        a.position_cov_m2 = [0.3, 0.2, 0.2, 0.3];
        assert!((a.position_sigma_m() - 0.5f64.sqrt()).abs() < 1e-12);
    }
}
