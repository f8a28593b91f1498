//! [`EnvSpec`]: what an environment is made of, and the names its options take.

use std::path::PathBuf;
use std::str::FromStr;

use crate::error::GymError;

/// What the agent sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObservationKind {
    /// The robot's state and the nearest people, relative, padded, with a mask.
    Tracks,
    /// CrowdNav's joint state: one row per person, in the robot-to-goal frame.
    CrowdNav,
    /// The robot's state and the ego image (static map and people, two channels).
    Image,
    /// The robot's state and the lidar's ranges.
    Scan,
}

impl FromStr for ObservationKind {
    type Err = GymError;
    fn from_str(s: &str) -> Result<Self, GymError> {
        match s {
            "tracks" => Ok(Self::Tracks),
            "crowdnav" => Ok(Self::CrowdNav),
            "image" => Ok(Self::Image),
            "scan" => Ok(Self::Scan),
            _ => Err(GymError::Option {
                option: "observation",
                value: s.into(),
                expected: "\"tracks\", \"crowdnav\", \"image\", \"scan\"",
            }),
        }
    }
}

/// How a step is rewarded (see [`crate::reward`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RewardKind {
    /// CrowdNav's: success 1, collision −0.25, discomfort within 0.2 m.
    CrowdNav,
    /// Progress, success, collision and socnav's personal-space metrics.
    Social,
}

impl FromStr for RewardKind {
    type Err = GymError;
    fn from_str(s: &str) -> Result<Self, GymError> {
        match s {
            "crowdnav" => Ok(Self::CrowdNav),
            "social" => Ok(Self::Social),
            _ => Err(GymError::Option {
                option: "reward",
                value: s.into(),
                expected: "\"crowdnav\", \"social\"",
            }),
        }
    }
}

/// Which part of the robot the agent is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AgentRole {
    /// The whole controller: its action is the base's velocity command. No pipeline.
    Base,
    /// The social planner: its action is a sub-goal; the pipeline's perception and forecaster
    /// run before it and its kinematic planner tracks the straight plan to the sub-goal.
    Social,
    /// The kinematic planner: its action is the velocity command; the pipeline's perception,
    /// forecaster and social planner run before it, and it sees their plan.
    Kinematic,
}

impl FromStr for AgentRole {
    type Err = GymError;
    fn from_str(s: &str) -> Result<Self, GymError> {
        match s {
            "base" => Ok(Self::Base),
            "social" => Ok(Self::Social),
            "kinematic" => Ok(Self::Kinematic),
            _ => Err(GymError::Option {
                option: "agent",
                value: s.into(),
                expected: "\"base\", \"social\", \"kinematic\"",
            }),
        }
    }
}

/// One environment's description.
#[derive(Clone, Debug)]
pub struct EnvSpec {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Pipeline file whose stages run around the agent; `None`: the agent drives the base.
    pub pipeline: Option<PathBuf>,
    /// The stage the agent replaces: [`AgentRole::Base`] without a pipeline,
    /// [`AgentRole::Social`] by default with one.
    pub agent: AgentRole,
    /// What the agent sees.
    pub observation: ObservationKind,
    /// How it is rewarded.
    pub reward: RewardKind,
    /// People in the `tracks` and `crowdnav` observations (the nearest; padded).
    pub max_people: usize,
    /// The episode ends at the first collision (CrowdNav's rule; the scenario's `[scoring]`
    /// decides what a collision is).
    pub terminate_on_collision: bool,
}

impl EnvSpec {
    /// A spec with the defaults: the agent drives the base, sees `tracks` of 10 people, is
    /// rewarded as in CrowdNav, and the episode ends at a collision.
    pub fn new(scenario: impl Into<PathBuf>) -> Self {
        Self {
            scenario: scenario.into(),
            pipeline: None,
            agent: AgentRole::Base,
            observation: ObservationKind::Tracks,
            reward: RewardKind::CrowdNav,
            max_people: 10,
            terminate_on_collision: true,
        }
    }

    /// Refuses options that do not go together.
    pub fn check(&self) -> Result<(), GymError> {
        match (self.agent, &self.pipeline) {
            (AgentRole::Base, Some(p)) => Err(GymError::Combination(format!(
                "agent = \"base\" drives the robot alone; with pipeline = {:?} choose agent = \"social\" or \"kinematic\"",
                p.display().to_string()
            ))),
            (AgentRole::Social | AgentRole::Kinematic, None) => Err(GymError::Combination(
                "agent = \"social\" or \"kinematic\" replaces one stage of a pipeline: give pipeline = \"….toml\"".into(),
            )),
            _ if self.max_people == 0 || self.max_people > socnav_core::MAX_AGENTS => Err(GymError::Combination(
                format!("max_people must be in 1..={}, got {}", socnav_core::MAX_AGENTS, self.max_people),
            )),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_say_what_is_expected() {
        let e = "lidar".parse::<ObservationKind>().unwrap_err().to_string();
        assert!(e.contains("observation = \"lidar\"") && e.contains("\"scan\""), "{e}");
        assert!("sparse".parse::<RewardKind>().unwrap_err().to_string().contains("\"social\""));
        assert!("perception".parse::<AgentRole>().unwrap_err().to_string().contains("\"kinematic\""));
    }

    #[test]
    fn roles_need_the_right_pipeline() {
        let mut s = EnvSpec::new("s.toml");
        assert!(s.check().is_ok());
        s.agent = AgentRole::Social;
        assert!(s.check().unwrap_err().to_string().contains("give pipeline"));
        s.pipeline = Some("p.toml".into());
        assert!(s.check().is_ok());
        s.agent = AgentRole::Base;
        assert!(s.check().unwrap_err().to_string().contains("drives the robot alone"));
        s.agent = AgentRole::Kinematic;
        s.max_people = 0;
        assert!(s.check().unwrap_err().to_string().contains("max_people"));
    }
}
