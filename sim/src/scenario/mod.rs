//! Scenario files: the map, the robot's start and goal, the pedestrians, the lidar and the
//! timing, with seed-driven randomisation. Parsed with socnav-core's spanned TOML documents,
//! so every error names file, line and key.
//!
//! ```toml
//! [scenario]
//! name = "circle_crossing"
//! duration_s = 25.0
//! dt_s = 0.1
//! robot_visible = false
//!
//! [robot]
//! start = [0.0, -4.0]
//! goal = [0.0, 4.0]
//!
//! [pedestrians]
//! model = "orca"
//! [pedestrians.circle]
//! count = 5
//! radius_m = 4.0
//! ```
//!
//! One file per table, each spec validating itself ([`checks`] holds the shared checks); this
//! module holds the whole file's type, loading, and the checks that need more than one table
//! (how many people, a robot clear of the walls).

mod checks;
mod crowd_spec;
mod lidar_spec;
mod map_spec;
mod meta;
mod robot_spec;

use std::path::Path;

use serde::{Deserialize, Serialize};
use socnav_core::config::{Document, Section};
use socnav_core::ConfigError;

pub use crate::map::ObstacleSpec;
pub use crate::pedestrians::{OnGoal, PedestrianModelKind};
pub use crowd_spec::{AgentSpec, CircleSpec, GroupSpec, PedestrianSpec, RandomCrowdSpec, SquareSpec};
pub use lidar_spec::LidarSpec;
pub use map_spec::MapSpec;
pub use meta::{ScenarioMeta, MAX_DURATION_S, MIN_DT_S};
pub use robot_spec::RobotSpec;

use checks::Checks;

/// Most people one replayed episode holds (all who pass in it, not only at once).
pub const MAX_REPLAYED: usize = 4096;

/// Farthest a position may lie from the origin, and the longest distance, m (a city block is
/// 100 m; beyond this the map raster's cell indices would overflow).
pub const MAX_COORDINATE_M: f64 = 1e5;

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[scenario]`.
    pub scenario: ScenarioMeta,
    /// `[robot]`.
    pub robot: RobotSpec,
    /// `[lidar]`.
    #[serde(default)]
    pub lidar: LidarSpec,
    /// `[pedestrians]`.
    pub pedestrians: PedestrianSpec,
    /// `[[obstacles]]`.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// `[map]`.
    #[serde(default)]
    pub map: MapSpec,
    /// `[scoring]`: how collisions are detected, and whether one ends the episode.
    #[serde(default)]
    pub scoring: crate::scoring::ScoringSpec,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_document(&Document::load(path)?)
    }

    /// Parses and validates scenario text; `path` names it in messages.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::from_document(&Document::parse(path, text.to_owned())?)
    }

    fn from_document(doc: &std::sync::Arc<Document>) -> Result<Self, ConfigError> {
        let root = doc.root();
        let mut s: Scenario = root.parse()?;
        s.validate(&root)?;
        if let Some(replay) = &mut s.pedestrians.replay {
            let file = doc.path().parent().unwrap_or(Path::new(".")).join(&replay.data);
            let tracks = crate::pedestrians::replay::ReplayTracks::read(&file)
                .map_err(|e| root.error("pedestrians.replay.data", e))?;
            if tracks.most_at_once > socnav_core::MAX_AGENTS {
                return Err(root.error(
                    "pedestrians.replay.data",
                    format!(
                        "{} people at once in {} exceed the {} a Tracks message holds",
                        tracks.most_at_once,
                        file.display(),
                        socnav_core::MAX_AGENTS
                    ),
                ));
            }
            replay.tracks = crate::pedestrians::replay::LoadedTracks(Some(std::sync::Arc::new(tracks)));
        }
        Ok(s)
    }

    fn validate(&self, root: &Section) -> Result<(), ConfigError> {
        let c = Checks::new(root);
        self.scenario.validate(&c)?;
        self.robot.validate(&c)?;
        self.lidar.validate(&c)?;
        self.pedestrians.validate(&c)?;
        if self.pedestrian_count() > socnav_core::MAX_AGENTS {
            return Err(c.error(
                "pedestrians",
                format!(
                    "{} pedestrians exceed the {} a Tracks message holds",
                    self.pedestrian_count(),
                    socnav_core::MAX_AGENTS
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            map_spec::validate_obstacle(o, i, &c)?;
        }
        self.map.validate(&c)?;
        self.validate_robot_clear_of_walls(&c)
    }

    /// The robot's start and goal leave room for its footprint (before jitter): a robot that
    /// starts in a wall faults every tick, one whose goal is in a wall can only time out.
    fn validate_robot_clear_of_walls(&self, c: &Checks) -> Result<(), ConfigError> {
        if self.obstacles.is_empty() {
            return Ok(());
        }
        let map = crate::map::StaticMap::new(&self.obstacles);
        for (key, p) in [("robot.start", self.robot.start), ("robot.goal", self.robot.goal)] {
            let clearance_m = map.distance(socnav_core::Vec2::new(p[0], p[1]));
            if clearance_m < self.robot.radius_m {
                return Err(c.error(
                    key,
                    format!(
                        "[{}, {}] is {clearance_m:.3} m from an obstacle, less than the robot's radius {} m: the robot would be inside a wall",
                        p[0], p[1], self.robot.radius_m
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Most pedestrians an episode of this scenario can have.
    pub fn pedestrian_count(&self) -> usize {
        let p = &self.pedestrians;
        p.agent
            .len()
            .saturating_add(p.circle.as_ref().map_or(0, |c| c.count))
            .saturating_add(p.square.as_ref().map_or(0, |c| c.count))
            .saturating_add(p.random.as_ref().map_or(0, |c| c.count_max))
            .saturating_add(p.group.as_ref().map_or(0, |g| g.count_max))
    }

    /// Number of simulation steps before the time limit.
    pub fn max_steps(&self) -> usize {
        (self.scenario.duration_s / self.scenario.dt_s).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = r#"
[scenario]
name = "t"
duration_s = 10.0

[robot]
start = [0.0, 0.0]
goal = [5.0, 0.0]

[pedestrians]
model = "sfm"
[[pedestrians.agent]]
start = [5.0, 0.0]
goal = [0.0, 0.0]
"#;

    #[test]
    fn minimal_scenario_gets_defaults() {
        let s = Scenario::parse(Path::new("s.toml"), MIN).unwrap();
        assert_eq!(s.scenario.dt_s, 0.1);
        assert_eq!(s.pedestrian_count(), 1);
        assert_eq!(s.lidar.beams, 720);
        assert_eq!(s.max_steps(), 100);
    }

    #[test]
    fn typo_in_agent_is_located() {
        let text = MIN.replace("goal = [0.0, 0.0]", "goall = [0.0, 0.0]");
        let err = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(err.starts_with("s.toml:14:1: `pedestrians.agent[0].goall`"), "{err}");
    }

    #[test]
    fn non_finite_positions_are_rejected_with_their_key() {
        for (from, to, key) in [
            ("goal = [5.0, 0.0]", "goal = [nan, 0.0]", "`robot.goal`"),
            ("start = [5.0, 0.0]", "start = [inf, 0.0]", "`pedestrians.agent[0].start`"),
        ] {
            let err =
                Scenario::parse(Path::new("s.toml"), &MIN.replacen(from, to, 1)).unwrap_err().to_string();
            assert!(err.contains(key) && err.contains("must be a finite position"), "{err}");
        }
        let text = MIN.replacen("start = [0.0, 0.0]", "start = [1e300, 1e300]", 1);
        let err = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(err.contains("`robot.start`") && err.contains("within 100000 m"), "{err}");
        for (line, key) in [("start_jitter_m = inf", "start_jitter_m"), ("dt_s = 1e-300", "scenario.dt_s")] {
            let text = if key == "scenario.dt_s" {
                MIN.replace("duration_s = 10.0", &format!("duration_s = 10.0\n{line}"))
            } else {
                MIN.replace("goal = [0.0, 0.0]", &format!("goal = [0.0, 0.0]\n{line}"))
            };
            let err = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
            assert!(err.contains(key), "{err}");
        }
    }

    #[test]
    fn a_start_or_goal_inside_a_wall_is_rejected() {
        let wall = "\n[[obstacles]]\nkind = \"circle\"\ncenter = [5.0, 0.0]\nradius_m = 0.5\n";
        let err = Scenario::parse(Path::new("s.toml"), &format!("{MIN}{wall}")).unwrap_err().to_string();
        assert!(err.contains("`robot.goal`") && err.contains("inside a wall"), "{err}");
        let wall = "\n[[obstacles]]\nkind = \"segment\"\na = [-1.0, 0.1]\nb = [1.0, 0.1]\n";
        let err = Scenario::parse(Path::new("s.toml"), &format!("{MIN}{wall}")).unwrap_err().to_string();
        assert!(err.contains("`robot.start`"), "{err}");
    }

    #[test]
    fn crowd_parameters_that_would_divide_by_zero_are_rejected() {
        let text = MIN.replace("model = \"sfm\"", "model = \"sfm\"\n[pedestrians.sfm]\ntau_s = 0.0");
        let err = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(err.contains("`pedestrians.sfm.tau_s`") && err.contains("must be > 0"), "{err}");
    }

    #[test]
    fn an_episode_longer_than_an_hour_is_rejected() {
        let err =
            Scenario::parse(Path::new("s.toml"), &MIN.replace("duration_s = 10.0", "duration_s = 1e300"))
                .unwrap_err()
                .to_string();
        assert!(err.contains("`scenario.duration_s`") && err.contains("one hour"), "{err}");
    }

    #[test]
    fn concave_polygon_is_rejected() {
        // A square with a notch cut into its right side.
        let text =
            format!("{MIN}\n[[obstacles]]\nkind = \"polygon\"\npoints = [[0,0],[2,0],[1,1],[2,2],[0,2]]\n");
        let err = Scenario::parse(Path::new("s.toml"), &text).unwrap_err().to_string();
        assert!(err.contains("convex"), "{err}");
    }
}
