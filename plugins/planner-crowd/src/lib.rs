//! `orca-robot` and `sfm-robot`: kinematic planners that drive the robot with a pedestrian
//! model, as CrowdNav (ORCA) and SocNavBench (social force) do for their baselines. They head
//! straight for the goal at `preferred_speed_mps`, ignore the local plan, and avoid the tracked
//! people (at their current positions and velocities) and the occupied cells of the local image
//! with the model's own rules. The model's velocity becomes a command: directly (rotated into
//! the body frame) for a holonomic base; for a unicycle, turn towards it
//! (`ω = heading_gain·error`, clamped) and drive at `|u|·max(0, cos error)`.
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};
use socnav_algorithms::distance_field::DistanceField;
use socnav_core::kind;
use socnav_core::{
    normalize_angle, ConfigError, KinematicInput, KinematicPlanner, Kinematics, OccupancyImage, PluginInfo,
    Registry, StageConfig, StageError, Vec2, VelocityCmd,
};
use socnav_crowd::{CrowdModel, Neighbour, OrcaParams, OrcaScratch, SfmParams, Walker};

/// Parameters shared by both baselines.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdRobotParams {
    /// Preferred (and largest) speed, m/s.
    pub preferred_speed_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_vel_theta: f64,
    /// Turn-rate gain on the heading error, 1/s.
    pub heading_gain: f64,
    /// Within this distance of the goal the robot stops, m.
    pub xy_goal_tolerance: f64,
    /// Within this distance of the goal the preferred speed falls in proportion to the distance
    /// (CrowdNav's ORCA policy: 1 m); 0 keeps full speed until one tick from the goal, m.
    pub goal_slowdown_m: f64,
    /// Occupied image cells within this distance are obstacles to the model, m.
    pub obstacle_range_m: f64,
    /// ORCA parameters (`orca-robot`).
    pub orca: OrcaParams,
    /// Social-force parameters (`sfm-robot`).
    pub sfm: SfmParams,
}

impl Default for CrowdRobotParams {
    fn default() -> Self {
        Self {
            preferred_speed_mps: 1.0,
            max_vel_theta: 2.0,
            heading_gain: 2.0,
            xy_goal_tolerance: 0.2,
            goal_slowdown_m: 0.0,
            obstacle_range_m: 2.0,
            orca: OrcaParams::default(),
            sfm: SfmParams::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Model {
    Orca,
    Sfm,
}

/// The robot driven by a pedestrian model.
pub struct CrowdModelRobot {
    model: Model,
    params: CrowdRobotParams,
    period_s: f64,
    field: Box<DistanceField>,
    neighbours: Vec<Neighbour>,
    obstacles: Vec<Vec2>,
    cells: Vec<(f64, Vec2)>,
    scratch: OrcaScratch,
}

impl std::fmt::Debug for CrowdModelRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CrowdModelRobot").field("model", &self.model).finish_non_exhaustive()
    }
}

impl CrowdModelRobot {
    fn from_config(cfg: &StageConfig, model: Model) -> Result<Self, ConfigError> {
        let p: CrowdRobotParams = cfg.parse()?;
        cfg.require_positive(&[
            ("preferred_speed_mps", p.preferred_speed_mps),
            ("max_vel_theta", p.max_vel_theta),
            ("heading_gain", p.heading_gain),
            ("obstacle_range_m", p.obstacle_range_m),
        ])?;
        if !(p.goal_slowdown_m.is_finite() && (0.0..=100.0).contains(&p.goal_slowdown_m)) {
            return Err(cfg.invalid(
                "goal_slowdown_m",
                format!("must be in 0..=100, got {}", socnav_core::config::show_value(p.goal_slowdown_m)),
            ));
        }
        if let Some((key, message)) = p.sfm.first_invalid() {
            return Err(cfg.invalid(&format!("sfm.{key}"), message));
        }
        if let Some((key, message)) = p.orca.first_invalid() {
            return Err(cfg.invalid(&format!("orca.{key}"), message));
        }
        Ok(Self {
            model,
            params: p,
            period_s: cfg.pipeline().period_s(),
            field: Box::default(),
            neighbours: Vec::with_capacity(socnav_core::MAX_AGENTS),
            obstacles: Vec::with_capacity(64),
            cells: Vec::new(),
            scratch: OrcaScratch::default(),
        })
    }

    /// Occupied cells near `p` (nearest first, at most 32), as obstacle points.
    fn collect_obstacles(&mut self, image: &OccupancyImage, p: Vec2) {
        self.obstacles.clear();
        if image.resolution_m <= 0.0 || self.field.distance_m(p) > self.params.obstacle_range_m {
            return;
        }
        let reach = (self.params.obstacle_range_m / image.resolution_m).ceil() as i64;
        let (cx, cy) = image.cell_of(p);
        let cells = &mut self.cells;
        cells.clear();
        for iy in cy - reach..=cy + reach {
            for ix in cx - reach..=cx + reach {
                if image.get(ix, iy).is_some_and(|v| v >= 128) {
                    let c = image.cell_center(ix, iy);
                    let d = c.distance(p);
                    if d <= self.params.obstacle_range_m {
                        cells.push((d, c));
                    }
                }
            }
        }
        cells.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.obstacles.extend(cells.iter().take(32).map(|(_, c)| *c));
    }
}

impl KinematicPlanner for CrowdModelRobot {
    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let robot = input.robot;
        // Within the base: its speed caps the preferred speed, its turn rate the heading loop.
        let mut narrowed = self.params.clone();
        narrowed.preferred_speed_mps = narrowed.preferred_speed_mps.min(robot.limits.max_speed_mps);
        narrowed.max_vel_theta = narrowed.max_vel_theta.min(robot.limits.max_omega_rad_s);
        let p = &narrowed;
        let to_goal = robot.goal - robot.pose.position;
        let d = to_goal.norm();
        if d <= p.xy_goal_tolerance {
            *out = VelocityCmd::ZERO;
            return Ok(());
        }
        let speed = if p.goal_slowdown_m > 0.0 {
            p.preferred_speed_mps * (d / p.goal_slowdown_m).min(1.0)
        } else {
            p.preferred_speed_mps.min(d / self.period_s.max(1e-3))
        };
        let preferred = to_goal.unit_given_norm(d) * speed;
        self.neighbours.clear();
        self.neighbours.extend(input.tracks.as_slice().iter().map(|a| Neighbour {
            position: a.position,
            velocity: a.velocity,
            radius_m: a.radius_m,
        }));
        self.field.update(input.image, 128);
        self.collect_obstacles(input.image, robot.pose.position);
        let model = match self.model {
            Model::Orca => CrowdModel::Orca(&p.orca),
            Model::Sfm => CrowdModel::Sfm(&p.sfm),
        };
        let walker = Walker {
            position: robot.pose.position,
            velocity: robot.velocity,
            radius_m: robot.radius_m,
            preferred_velocity: preferred,
            preferred_speed_mps: p.preferred_speed_mps,
        };
        let u = model.velocity(&walker, &self.neighbours, &self.obstacles, self.period_s, &mut self.scratch);
        let u_norm = u.norm();
        let speed = u_norm.min(p.preferred_speed_mps);
        let heading = if speed > 1e-6 { u.angle() } else { to_goal.angle() };
        let error = normalize_angle(heading - robot.pose.theta_rad);
        let omega = (p.heading_gain * error).clamp(-p.max_vel_theta, p.max_vel_theta);
        *out = match robot.kinematics {
            Kinematics::Holonomic => {
                let body = (u.unit_given_norm(u_norm) * speed).rotated(-robot.pose.theta_rad);
                VelocityCmd { vx_mps: body.x, vy_mps: body.y, omega_rad_s: omega }
            }
            Kinematics::Unicycle => VelocityCmd::unicycle(speed * error.cos().max(0.0), omega),
        };
        Ok(())
    }
}

/// Registers `orca-robot` and `sfm-robot`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Kinematic>(
        PluginInfo::new::<CrowdRobotParams>(
            "orca-robot",
            "the robot driven by ORCA towards its goal (CrowdNav's baseline)",
        )
        .without_scan(),
        |cfg| Ok(Box::new(CrowdModelRobot::from_config(cfg, Model::Orca)?)),
    );
    r.add::<kind::Kinematic>(
        PluginInfo::new::<CrowdRobotParams>(
            "sfm-robot",
            "the robot driven by the social force model (SocNavBench's baseline)",
        )
        .without_scan(),
        |cfg| Ok(Box::new(CrowdModelRobot::from_config(cfg, Model::Sfm)?)),
    );
}
