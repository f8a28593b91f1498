//! `[pedestrians]`: the crowd model, its parameters, and who walks where (CrowdNav's circle
//! and square crossings, random crowds, groups, explicit agents, replayed recordings).

use serde::{Deserialize, Serialize};
use socnav_core::ConfigError;

use super::checks::Checks;
use crate::pedestrians::replay::ReplaySpec;
use crate::pedestrians::{OnGoal, OrcaParams, PedestrianModelKind, SfmParams};

/// `[pedestrians]`: the model, its parameters, and who walks where.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PedestrianSpec {
    /// Motion model.
    #[serde(default)]
    pub model: PedestrianModelKind,
    /// Footprint radius, m.
    #[serde(default = "d_radius")]
    pub radius_m: f64,
    /// Preferred walking speed, m/s.
    #[serde(default = "d_ped_speed")]
    pub preferred_speed_mps: f64,
    /// Half-width of the uniform per-pedestrian speed jitter, m/s.
    #[serde(default)]
    pub speed_jitter_mps: f64,
    /// Behaviour at the last waypoint.
    #[serde(default)]
    pub on_goal: OnGoal,
    /// People slow down within this distance of their last waypoint, m (CrowdNav: 1).
    #[serde(default = "d_goal_slowdown")]
    pub goal_slowdown_m: f64,
    /// CrowdNav circle crossing: people on a circle walking to the opposite point.
    #[serde(default)]
    pub circle: Option<CircleSpec>,
    /// CrowdNav square crossing: people crossing a square from side to side.
    #[serde(default)]
    pub square: Option<SquareSpec>,
    /// A random crowd in a rectangle.
    #[serde(default)]
    pub random: Option<RandomCrowdSpec>,
    /// A group walking abreast.
    #[serde(default)]
    pub group: Option<GroupSpec>,
    /// Explicit pedestrians.
    #[serde(default)]
    pub agent: Vec<AgentSpec>,
    /// People replayed from a recorded ETH/UCY file.
    #[serde(default)]
    pub replay: Option<ReplaySpec>,
    /// ORCA parameters.
    #[serde(default)]
    pub orca: OrcaParams,
    /// Social force parameters.
    #[serde(default)]
    pub sfm: SfmParams,
}

/// CrowdNav's circle-crossing generator.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Number of people.
    pub count: usize,
    /// Circle radius, m.
    pub radius_m: f64,
    /// Centre of the circle, m.
    #[serde(default)]
    pub center: [f64; 2],
    /// Half-width of the uniform noise on each start coordinate, m (CrowdNav: 0.5·v_pref).
    #[serde(default = "d_circle_jitter")]
    pub jitter_m: f64,
    /// Extra clearance kept between starts/goals of different agents, m (CrowdNav's
    /// discomfort distance).
    #[serde(default = "d_discomfort")]
    pub discomfort_m: f64,
}

/// CrowdNav's square-crossing generator.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SquareSpec {
    /// Number of people.
    pub count: usize,
    /// Side of the square, m.
    pub width_m: f64,
    /// Centre of the square, m.
    #[serde(default)]
    pub center: [f64; 2],
    /// Extra clearance between starts/goals, m.
    #[serde(default = "d_discomfort")]
    pub discomfort_m: f64,
}

/// A crowd with random starts and goals in a rectangle.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RandomCrowdSpec {
    /// Fewest people.
    pub count_min: usize,
    /// Most people.
    pub count_max: usize,
    /// Lower-left corner of the region, m.
    pub min: [f64; 2],
    /// Upper-right corner of the region, m.
    pub max: [f64; 2],
    /// Extra clearance between starts/goals, m.
    #[serde(default = "d_discomfort")]
    pub discomfort_m: f64,
}

/// A group walking abreast.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// Fewest members.
    pub count_min: usize,
    /// Most members.
    pub count_max: usize,
    /// Where the group's centre starts, m.
    pub start: [f64; 2],
    /// Where it goes, m.
    pub goal: [f64; 2],
    /// Distance between neighbours, m.
    #[serde(default = "d_spacing")]
    pub spacing_m: f64,
    /// Half-width of the uniform jitter of start and goal (shared by the members), m.
    #[serde(default)]
    pub jitter_m: f64,
    /// The group's speed (default: the crowd's preferred speed, with its jitter), m/s.
    #[serde(default)]
    pub speed_mps: Option<f64>,
}

/// One explicit pedestrian.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Start position, m.
    pub start: [f64; 2],
    /// Final goal, m.
    pub goal: [f64; 2],
    /// Intermediate waypoints, in order, m.
    #[serde(default)]
    pub via: Vec<[f64; 2]>,
    /// Half-width of the uniform jitter on the start, m.
    #[serde(default)]
    pub start_jitter_m: f64,
    /// Half-width of the uniform jitter on the goal, m.
    #[serde(default)]
    pub goal_jitter_m: f64,
    /// Preferred speed overriding the crowd's, m/s.
    #[serde(default)]
    pub speed_mps: Option<f64>,
    /// The pedestrian appears this long after the start, s.
    #[serde(default)]
    pub start_delay_s: f64,
}

impl PedestrianSpec {
    pub(crate) fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        if let Some((key, message)) = self.sfm.first_invalid() {
            return Err(c.error(&format!("pedestrians.sfm.{key}"), message));
        }
        if let Some((key, message)) = self.orca.first_invalid() {
            return Err(c.error(&format!("pedestrians.orca.{key}"), message));
        }
        c.positive_length("pedestrians.radius_m", self.radius_m)?;
        c.positive("pedestrians.preferred_speed_mps", self.preferred_speed_mps)?;
        c.non_negative("pedestrians.speed_jitter_mps", self.speed_jitter_mps)?;
        c.length("pedestrians.goal_slowdown_m", self.goal_slowdown_m)?;
        if self.speed_jitter_mps >= self.preferred_speed_mps {
            return Err(c.error("pedestrians.speed_jitter_mps", "must be smaller than preferred_speed_mps"));
        }
        if let Some(s) = &self.circle {
            s.validate(c)?;
        }
        if let Some(s) = &self.square {
            s.validate(c)?;
        }
        if let Some(s) = &self.random {
            s.validate(c)?;
        }
        if let Some(s) = &self.group {
            s.validate(c)?;
        }
        if let Some(r) = &self.replay {
            c.length("pedestrians.replay.reactive_within_m", r.reactive_within_m)?;
        }
        for (i, a) in self.agent.iter().enumerate() {
            a.validate(i, c)?;
        }
        Ok(())
    }
}

impl CircleSpec {
    fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.positive_length("pedestrians.circle.radius_m", self.radius_m)?;
        c.length("pedestrians.circle.jitter_m", self.jitter_m)?;
        c.non_negative("pedestrians.circle.discomfort_m", self.discomfort_m)?;
        c.point("pedestrians.circle.center", &self.center)
    }
}

impl SquareSpec {
    fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.non_negative("pedestrians.square.discomfort_m", self.discomfort_m)?;
        c.positive_length("pedestrians.square.width_m", self.width_m)?;
        c.point("pedestrians.square.center", &self.center)
    }
}

impl RandomCrowdSpec {
    fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.non_negative("pedestrians.random.discomfort_m", self.discomfort_m)?;
        if self.count_min > self.count_max {
            return Err(c.error("pedestrians.random.count_min", "must be ≤ count_max"));
        }
        if !(self.min[0] < self.max[0] && self.min[1] < self.max[1]) {
            return Err(c.error("pedestrians.random.max", "must lie above and right of `min`"));
        }
        c.point("pedestrians.random.min", &self.min)?;
        c.point("pedestrians.random.max", &self.max)
    }
}

impl GroupSpec {
    fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.length("pedestrians.group.jitter_m", self.jitter_m)?;
        if let Some(v) = self.speed_mps {
            c.positive("pedestrians.group.speed_mps", v)?;
        }
        if self.count_min == 0 || self.count_min > self.count_max {
            return Err(c.error("pedestrians.group.count_min", "must be in 1..=count_max"));
        }
        c.positive_length("pedestrians.group.spacing_m", self.spacing_m)?;
        c.point("pedestrians.group.start", &self.start)?;
        c.point("pedestrians.group.goal", &self.goal)
    }
}

impl AgentSpec {
    fn validate(&self, i: usize, c: &Checks) -> Result<(), ConfigError> {
        if let Some(v) = self.speed_mps {
            c.positive(&format!("pedestrians.agent.{i}.speed_mps"), v)?;
        }
        c.non_negative(&format!("pedestrians.agent.{i}.start_delay_s"), self.start_delay_s)?;
        c.length(&format!("pedestrians.agent.{i}.start_jitter_m"), self.start_jitter_m)?;
        c.length(&format!("pedestrians.agent.{i}.goal_jitter_m"), self.goal_jitter_m)?;
        c.point(&format!("pedestrians.agent.{i}.start"), &self.start)?;
        c.point(&format!("pedestrians.agent.{i}.goal"), &self.goal)?;
        for v in &self.via {
            c.point(&format!("pedestrians.agent.{i}.via"), v)?;
        }
        Ok(())
    }
}

fn d_radius() -> f64 {
    0.3
}
fn d_goal_slowdown() -> f64 {
    0.5
}
fn d_ped_speed() -> f64 {
    1.0
}
fn d_circle_jitter() -> f64 {
    0.5
}
fn d_discomfort() -> f64 {
    0.2
}
fn d_spacing() -> f64 {
    0.8
}
