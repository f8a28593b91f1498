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

use std::path::Path;

use serde::{Deserialize, Serialize};
use socnav_core::config::{Document, Section};
use socnav_core::{ConfigError, Kinematics};

use crate::pedestrians::{OrcaParams, SfmParams};

/// `[scenario]`: name, duration and time step.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioMeta {
    /// Scenario name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Time limit; the episode is a timeout past it, s.
    pub duration_s: f64,
    /// Simulation step, s.
    #[serde(default = "d_dt")]
    pub dt_s: f64,
    /// Whether pedestrians see and avoid the robot (CrowdNav's "invisible robot" when false).
    #[serde(default)]
    pub robot_visible: bool,
}

/// `[robot]`: start, goal, footprint and base limits.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Start position, m.
    pub start: [f64; 2],
    /// Goal position, m.
    pub goal: [f64; 2],
    /// Half-width of the uniform jitter added to the start per seed, m.
    #[serde(default)]
    pub start_jitter_m: f64,
    /// Half-width of the uniform jitter added to the goal per seed, m.
    #[serde(default)]
    pub goal_jitter_m: f64,
    /// Initial heading; by default the robot faces its goal, rad.
    #[serde(default)]
    pub start_yaw_rad: Option<f64>,
    /// Footprint radius, m.
    #[serde(default = "d_radius")]
    pub radius_m: f64,
    /// Base kinematics.
    #[serde(default)]
    pub kinematics: Kinematics,
    /// Largest forward speed, m/s.
    #[serde(default = "d_speed")]
    pub max_speed_mps: f64,
    /// Largest reverse speed (≥ 0), m/s.
    #[serde(default)]
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    #[serde(default = "d_omega")]
    pub max_omega_rad_s: f64,
    /// Largest linear acceleration, m/s².
    #[serde(default = "d_accel")]
    pub max_accel_mps2: f64,
    /// Largest angular acceleration, rad/s².
    #[serde(default = "d_alpha")]
    pub max_alpha_rad_s2: f64,
    /// The goal counts as reached within this distance of the robot's centre, m.
    #[serde(default = "d_goal_tol")]
    pub goal_tolerance_m: f64,
}

/// `[lidar]`: a 360° planar lidar at the robot's centre.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LidarSpec {
    /// Beams per revolution (≤ 1440).
    #[serde(default = "d_beams")]
    pub beams: usize,
    /// Maximum range, m.
    #[serde(default = "d_range_max")]
    pub range_max_m: f64,
    /// Minimum range, m.
    #[serde(default = "d_range_min")]
    pub range_min_m: f64,
    /// Standard deviation of Gaussian range noise, m.
    #[serde(default)]
    pub noise_std_m: f64,
    /// Probability that a beam returns nothing (NaN), per beam and scan.
    #[serde(default)]
    pub dropout_probability: f64,
    /// Probability that a beam at a depth edge returns a mixed pixel, a range between the
    /// two surfaces it straddles (see `sim::lidar`).
    #[serde(default)]
    pub mixed_pixel_probability: f64,
    /// Beam height above the floor, m (informational: what a detector sees: legs or torso).
    #[serde(default = "d_height")]
    pub height_m: f64,
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            beams: d_beams(),
            range_max_m: d_range_max(),
            range_min_m: d_range_min(),
            noise_std_m: 0.0,
            dropout_probability: 0.0,
            mixed_pixel_probability: 0.0,
            height_m: d_height(),
        }
    }
}

/// Which model drives the pedestrians.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PedestrianModelKind {
    /// Optimal Reciprocal Collision Avoidance (van den Berg et al. 2011).
    #[default]
    Orca,
    /// Social Force Model (Helbing & Molnár 1995).
    Sfm,
}

/// What a pedestrian does when it reaches its last waypoint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OnGoal {
    /// Stand still (and still make way).
    #[default]
    Stop,
    /// Walk the route back, forever.
    Return,
    /// Never done: keep closing in on the goal, slowing down (CrowdNav's humans).
    KeepWalking,
}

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
    pub replay: Option<crate::pedestrians::replay::ReplaySpec>,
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

/// A static obstacle.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A wall segment from `a` to `b`.
    Segment {
        /// One end, m.
        a: [f64; 2],
        /// Other end, m.
        b: [f64; 2],
    },
    /// A convex polygon (vertices in order, m).
    Polygon {
        /// Vertices.
        points: Vec<[f64; 2]>,
    },
    /// A disc.
    Circle {
        /// Centre, m.
        center: [f64; 2],
        /// Radius, m.
        radius_m: f64,
    },
}

/// `[map]`: how the static map is rasterised for stages.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// Cell side of the ego-centred image, m.
    #[serde(default = "d_image_res")]
    pub image_resolution_m: f64,
    /// Side of the ego-centred image in cells (≤ 128).
    #[serde(default = "d_image_cells")]
    pub image_cells: usize,
}

impl Default for MapSpec {
    fn default() -> Self {
        Self { image_resolution_m: d_image_res(), image_cells: d_image_cells() }
    }
}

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
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(root.error(key, format!("must be > 0, got {}", socnav_core::config::show_value(v))))
            }
        };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(root.error(key, format!("must be ≥ 0, got {}", socnav_core::config::show_value(v))))
            }
        };
        // Distances also stay within [`MAX_COORDINATE_M`] (the map raster's indices).
        let bounded = |key: &str, v: f64| {
            if v <= MAX_COORDINATE_M {
                Ok(())
            } else {
                Err(root.error(key, format!("must be ≤ {MAX_COORDINATE_M} m, got {v:e}")))
            }
        };
        let positive_length = |key: &str, v: f64| positive(key, v).and_then(|()| bounded(key, v));
        let length = |key: &str, v: f64| non_negative(key, v).and_then(|()| bounded(key, v));
        positive("scenario.duration_s", self.scenario.duration_s)?;
        if self.scenario.duration_s > MAX_DURATION_S {
            return Err(root.error(
                "scenario.duration_s",
                format!(
                    "must be ≤ {MAX_DURATION_S} s (one hour), got {}",
                    socnav_core::config::show_value(self.scenario.duration_s)
                ),
            ));
        }
        positive("scenario.dt_s", self.scenario.dt_s)?;
        if !(MIN_DT_S..=1.0).contains(&self.scenario.dt_s) {
            return Err(root.error(
                "scenario.dt_s",
                format!(
                    "must be in [{MIN_DT_S}, 1] s, got {}",
                    socnav_core::config::show_value(self.scenario.dt_s)
                ),
            ));
        }
        let r = &self.robot;
        positive_length("robot.radius_m", r.radius_m)?;
        positive("robot.max_speed_mps", r.max_speed_mps)?;
        positive("robot.max_omega_rad_s", r.max_omega_rad_s)?;
        positive("robot.max_accel_mps2", r.max_accel_mps2)?;
        positive("robot.max_alpha_rad_s2", r.max_alpha_rad_s2)?;
        positive("robot.goal_tolerance_m", r.goal_tolerance_m)?;
        non_negative("robot.max_reverse_mps", r.max_reverse_mps)?;
        length("robot.start_jitter_m", r.start_jitter_m)?;
        length("robot.goal_jitter_m", r.goal_jitter_m)?;
        let l = &self.lidar;
        if l.beams == 0 || l.beams > socnav_core::MAX_BEAMS {
            return Err(root.error(
                "lidar.beams",
                format!("must be in 1..={}, got {}", socnav_core::MAX_BEAMS, l.beams),
            ));
        }
        positive_length("lidar.range_max_m", l.range_max_m)?;
        non_negative("lidar.range_min_m", l.range_min_m)?;
        non_negative("lidar.noise_std_m", l.noise_std_m)?;
        if !(0.0..=1.0).contains(&l.mixed_pixel_probability) {
            return Err(root.error("lidar.mixed_pixel_probability", "must be in [0, 1]"));
        }
        if !(0.0..=1.0).contains(&l.dropout_probability) {
            return Err(root.error("lidar.dropout_probability", "must be in [0, 1]"));
        }
        let p = &self.pedestrians;
        if let Some((key, message)) = p.sfm.first_invalid() {
            return Err(root.error(&format!("pedestrians.sfm.{key}"), message));
        }
        if let Some((key, message)) = p.orca.first_invalid() {
            return Err(root.error(&format!("pedestrians.orca.{key}"), message));
        }
        positive_length("pedestrians.radius_m", p.radius_m)?;
        positive("pedestrians.preferred_speed_mps", p.preferred_speed_mps)?;
        non_negative("pedestrians.speed_jitter_mps", p.speed_jitter_mps)?;
        length("pedestrians.goal_slowdown_m", p.goal_slowdown_m)?;
        if p.speed_jitter_mps >= p.preferred_speed_mps {
            return Err(
                root.error("pedestrians.speed_jitter_mps", "must be smaller than preferred_speed_mps")
            );
        }
        if let Some(c) = &p.circle {
            positive_length("pedestrians.circle.radius_m", c.radius_m)?;
            length("pedestrians.circle.jitter_m", c.jitter_m)?;
            non_negative("pedestrians.circle.discomfort_m", c.discomfort_m)?;
        }
        if let Some(c) = &p.square {
            non_negative("pedestrians.square.discomfort_m", c.discomfort_m)?;
        }
        if let Some(c) = &p.random {
            non_negative("pedestrians.random.discomfort_m", c.discomfort_m)?;
        }
        if let Some(g) = &p.group {
            length("pedestrians.group.jitter_m", g.jitter_m)?;
            if let Some(v) = g.speed_mps {
                positive("pedestrians.group.speed_mps", v)?;
            }
        }
        if let Some(c) = &p.square {
            positive_length("pedestrians.square.width_m", c.width_m)?;
        }
        if let Some(c) = &p.random {
            if c.count_min > c.count_max {
                return Err(root.error("pedestrians.random.count_min", "must be ≤ count_max"));
            }
            if !(c.min[0] < c.max[0] && c.min[1] < c.max[1]) {
                return Err(root.error("pedestrians.random.max", "must lie above and right of `min`"));
            }
        }
        if let Some(g) = &p.group {
            if g.count_min == 0 || g.count_min > g.count_max {
                return Err(root.error("pedestrians.group.count_min", "must be in 1..=count_max"));
            }
            positive_length("pedestrians.group.spacing_m", g.spacing_m)?;
        }
        if let Some(r) = &p.replay {
            length("pedestrians.replay.reactive_within_m", r.reactive_within_m)?;
        }
        for (i, a) in p.agent.iter().enumerate() {
            if let Some(v) = a.speed_mps {
                positive(&format!("pedestrians.agent.{i}.speed_mps"), v)?;
            }
            non_negative(&format!("pedestrians.agent.{i}.start_delay_s"), a.start_delay_s)?;
            length(&format!("pedestrians.agent.{i}.start_jitter_m"), a.start_jitter_m)?;
            length(&format!("pedestrians.agent.{i}.goal_jitter_m"), a.goal_jitter_m)?;
        }
        if self.pedestrian_count() > socnav_core::MAX_AGENTS {
            return Err(root.error(
                "pedestrians",
                format!(
                    "{} pedestrians exceed the {} a Tracks message holds",
                    self.pedestrian_count(),
                    socnav_core::MAX_AGENTS
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let key = format!("obstacles.{i}");
            match o {
                ObstacleSpec::Polygon { points } => {
                    if points.len() < 3 || crate::map::convex_polygon(points).is_none() {
                        return Err(root.error(&key, "polygon must have ≥ 3 vertices and be convex (split concave shapes into several polygons)"));
                    }
                }
                ObstacleSpec::Circle { radius_m, .. } => {
                    positive_length(&format!("{key}.radius_m"), *radius_m)?
                }
                ObstacleSpec::Segment { a, b } => {
                    if a == b {
                        return Err(root.error(&key, "segment ends must differ"));
                    }
                }
            }
        }
        positive("map.image_resolution_m", self.map.image_resolution_m)?;
        if self.map.image_cells == 0 || self.map.image_cells > socnav_core::MAX_IMAGE_SIDE {
            return Err(
                root.error("map.image_cells", format!("must be in 1..={}", socnav_core::MAX_IMAGE_SIDE))
            );
        }
        self.validate_points(root)?;
        self.validate_robot_clear_of_walls(root)
    }

    /// Every position in the file is finite and within [`MAX_COORDINATE_M`] of the origin.
    fn validate_points(&self, root: &Section) -> Result<(), ConfigError> {
        let finite = |key: String, p: &[f64; 2]| {
            if p.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_M) {
                Ok(())
            } else {
                Err(root.error(
                    &key,
                    format!("must be a finite position within {MAX_COORDINATE_M} m of the origin, got [{:e}, {:e}]", p[0], p[1]),
                ))
            }
        };
        let p = &self.pedestrians;
        finite("robot.start".into(), &self.robot.start)?;
        finite("robot.goal".into(), &self.robot.goal)?;
        if let Some(c) = &p.circle {
            finite("pedestrians.circle.center".into(), &c.center)?;
        }
        if let Some(c) = &p.square {
            finite("pedestrians.square.center".into(), &c.center)?;
        }
        if let Some(c) = &p.random {
            finite("pedestrians.random.min".into(), &c.min)?;
            finite("pedestrians.random.max".into(), &c.max)?;
        }
        if let Some(g) = &p.group {
            finite("pedestrians.group.start".into(), &g.start)?;
            finite("pedestrians.group.goal".into(), &g.goal)?;
        }
        for (i, a) in p.agent.iter().enumerate() {
            finite(format!("pedestrians.agent.{i}.start"), &a.start)?;
            finite(format!("pedestrians.agent.{i}.goal"), &a.goal)?;
            for v in &a.via {
                finite(format!("pedestrians.agent.{i}.via"), v)?;
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            match o {
                ObstacleSpec::Polygon { points } => {
                    for q in points {
                        finite(format!("obstacles.{i}.points"), q)?;
                    }
                }
                ObstacleSpec::Circle { center, .. } => finite(format!("obstacles.{i}.center"), center)?,
                ObstacleSpec::Segment { a, b } => {
                    finite(format!("obstacles.{i}.a"), a)?;
                    finite(format!("obstacles.{i}.b"), b)?;
                }
            }
        }
        Ok(())
    }

    /// The robot's start and goal leave room for its footprint (before jitter): a robot that
    /// starts in a wall faults every tick, one whose goal is in a wall can only time out.
    fn validate_robot_clear_of_walls(&self, root: &Section) -> Result<(), ConfigError> {
        if self.obstacles.is_empty() {
            return Ok(());
        }
        let map = crate::map::StaticMap::new(&self.obstacles);
        for (key, p) in [("robot.start", self.robot.start), ("robot.goal", self.robot.goal)] {
            let clearance_m = map.distance(socnav_core::Vec2::new(p[0], p[1]));
            if clearance_m < self.robot.radius_m {
                return Err(root.error(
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

fn d_goal_slowdown() -> f64 {
    0.5
}

/// Most people one replayed episode holds (all who pass in it, not only at once).
pub const MAX_REPLAYED: usize = 4096;

/// Longest episode a scenario may ask for, s.
pub const MAX_DURATION_S: f64 = 3600.0;
/// Shortest simulation step, s.
pub const MIN_DT_S: f64 = 1e-3;
/// Farthest a position may lie from the origin, and the longest distance, m (a city block is
/// 100 m; beyond this the map raster's cell indices would overflow).
pub const MAX_COORDINATE_M: f64 = 1e5;

fn d_dt() -> f64 {
    0.1
}
fn d_radius() -> f64 {
    0.3
}
fn d_speed() -> f64 {
    1.0
}
fn d_omega() -> f64 {
    2.0
}
fn d_accel() -> f64 {
    1.5
}
fn d_alpha() -> f64 {
    4.0
}
fn d_goal_tol() -> f64 {
    0.3
}
fn d_beams() -> usize {
    720
}
fn d_range_max() -> f64 {
    10.0
}
fn d_range_min() -> f64 {
    0.05
}
fn d_height() -> f64 {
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
fn d_image_res() -> f64 {
    0.1
}
fn d_image_cells() -> usize {
    128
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
