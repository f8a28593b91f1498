//! How a simulation step is rewarded. An environment step that spans several simulation
//! steps (a pipeline ticking slower than the simulator) sums them.
//!
//! **`crowdnav`** — CrowdNav's `CrowdSim.step` with its `env.config` values: reaching the goal
//! +1 ([`CROWDNAV_SUCCESS`]), a collision −0.25 ([`CROWDNAV_COLLISION`]), otherwise, when the
//! closest person came within 0.2 m (edge to edge, over the step when the scenario's collisions
//! are swept), `(d_min − 0.2) · 0.5 · dt`; nothing on a timeout. Walls count as collisions.
//! A collision outranks the goal, which outranks the time limit (CrowdNav checks its timeout
//! first; the difference is a collision in the very last step).
//!
//! **`social`** — built from socnav's metrics: 0.1 per metre of progress towards the goal
//! ([`SOCIAL_PROGRESS_PER_M`], so going straight there earns about 0.1 per metre of start
//! distance), +1 at the goal, −1 at a collision, and per second −0.5 while someone is inside
//! the intimate space ([`INTIMATE_M`], edge to edge) and −0.1 while inside the personal
//! space ([`PERSONAL_M`]) — the intrusion metrics `socnav eval` reports, as a cost.

use socnav_sim::metrics::{INTIMATE_M, PERSONAL_M};

use crate::spec::RewardKind;

/// CrowdNav's success reward.
pub const CROWDNAV_SUCCESS: f64 = 1.0;
/// CrowdNav's collision penalty.
pub const CROWDNAV_COLLISION: f64 = -0.25;
/// CrowdNav's discomfort distance, m.
pub const CROWDNAV_DISCOMFORT_M: f64 = 0.2;
/// CrowdNav's discomfort penalty factor.
pub const CROWDNAV_DISCOMFORT_FACTOR: f64 = 0.5;
/// The social reward per metre of progress towards the goal.
pub const SOCIAL_PROGRESS_PER_M: f64 = 0.1;
/// The social reward's cost per second inside the intimate space.
pub const SOCIAL_INTIMATE_PER_S: f64 = 0.5;
/// The social reward's cost per second inside the personal space.
pub const SOCIAL_PERSONAL_PER_S: f64 = 0.1;

/// What one simulation step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepEvents {
    /// The robot touched a person or a wall.
    pub collided: bool,
    /// The robot is at its goal.
    pub at_goal: bool,
    /// The scenario's time ran out.
    pub time_up: bool,
    /// The smallest edge-to-edge gap to a person over the step, m; `None` with nobody.
    pub min_gap_m: Option<f64>,
    /// How much closer to the goal the robot got, m.
    pub progress_m: f64,
    /// The step's length, s.
    pub dt_s: f64,
}

/// The reward of one simulation step.
pub fn reward(kind: RewardKind, e: &StepEvents) -> f64 {
    match kind {
        RewardKind::CrowdNav => {
            if e.collided {
                CROWDNAV_COLLISION
            } else if e.at_goal {
                CROWDNAV_SUCCESS
            } else if e.time_up {
                0.0
            } else {
                match e.min_gap_m {
                    Some(d) if d < CROWDNAV_DISCOMFORT_M => {
                        (d - CROWDNAV_DISCOMFORT_M) * CROWDNAV_DISCOMFORT_FACTOR * e.dt_s
                    }
                    _ => 0.0,
                }
            }
        }
        RewardKind::Social => {
            let mut r = SOCIAL_PROGRESS_PER_M * e.progress_m;
            if e.collided {
                r -= 1.0;
            } else if e.at_goal {
                r += 1.0;
            }
            if let Some(d) = e.min_gap_m {
                if d < INTIMATE_M {
                    r -= SOCIAL_INTIMATE_PER_S * e.dt_s;
                }
                if d < PERSONAL_M {
                    r -= SOCIAL_PERSONAL_PER_S * e.dt_s;
                }
            }
            r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(min_gap_m: Option<f64>) -> StepEvents {
        StepEvents { min_gap_m, dt_s: 0.25, ..StepEvents::default() }
    }

    #[test]
    fn crowdnav_reward_hand_computed() {
        let kind = RewardKind::CrowdNav;
        assert_eq!(reward(kind, &step(Some(1.0))), 0.0);
        // (0.1 − 0.2) · 0.5 · 0.25
        assert!((reward(kind, &step(Some(0.1))) + 0.0125).abs() < 1e-12);
        assert_eq!(reward(kind, &StepEvents { at_goal: true, ..step(Some(0.1)) }), 1.0);
        assert_eq!(reward(kind, &StepEvents { collided: true, at_goal: true, ..step(None) }), -0.25);
        assert_eq!(reward(kind, &StepEvents { time_up: true, ..step(Some(0.1)) }), 0.0);
    }

    #[test]
    fn social_reward_pays_progress_and_charges_intrusion() {
        let kind = RewardKind::Social;
        let far = StepEvents { progress_m: 0.5, ..step(Some(2.0)) };
        assert!((reward(kind, &far) - 0.05).abs() < 1e-12);
        let personal = StepEvents { progress_m: 0.5, ..step(Some(1.0)) };
        assert!((reward(kind, &personal) - (0.05 - 0.025)).abs() < 1e-12);
        let intimate = StepEvents { progress_m: 0.5, ..step(Some(0.2)) };
        assert!((reward(kind, &intimate) - (0.05 - 0.025 - 0.125)).abs() < 1e-12);
        assert!(reward(kind, &StepEvents { collided: true, ..step(Some(-0.1)) }) < -1.0);
        assert!((reward(kind, &StepEvents { at_goal: true, ..step(None) }) - 1.0).abs() < 1e-12);
    }
}
