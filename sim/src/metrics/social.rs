//! The full social-navigation metric set of an episode, computed from its [`Recording`].
//!
//! Notation: robot positions `p_k` at frame times `t_k` (step `dt`), robot velocity `v_k`
//! (recorded), pedestrians `q_{j,k}` with radii `r_j`, robot radius `r`, goal `g`, start `s`.
//! "Edge distance" is `‖p − q‖ − r − r_j`. Frames count up to the goal (or the time limit).
//!
//! | metric | definition |
//! |---|---|
//! | `success` | 1 if the goal was reached before the limit with no collision |
//! | `human_collision`, `obstacle_collision` | 1 if any edge distance to a person < 0 / the robot's centre came within `r` of an obstacle |
//! | `timeout` | 1 if the goal was not reached (and, with `[scoring] terminate_on_collision`, no collision ended the episode first) |
//! | `time_to_goal_s` | first `t_k` at the goal in a successful episode (NaN otherwise: averaged over successes, as CrowdNav's navigation time) |
//! | `path_length_m` | Σ ‖p_{k+1} − p_k‖ |
//! | `path_length_ratio` | path length / ℓ*, with ℓ* = ‖g − s‖ − goal tolerance (the straight-line optimum: an episode ends at the tolerance) |
//! | `spl` | success · ℓ* / max(path length, ℓ*) (Anderson et al. 2018) |
//! | `mean_speed_mps`, `max_speed_mps` | mean / max of ‖v_k‖ |
//! | `mean_accel_mps2`, `max_accel_mps2` | of ‖v_{k+1} − v_k‖ / dt |
//! | `mean_jerk_mps3`, `max_jerk_mps3` | of ‖a_{k+1} − a_k‖ / dt |
//! | `min_dist_to_human_m` | min edge distance (NaN without people) |
//! | `intimate_space_pct`, `personal_space_pct` | % of frames with some edge distance < 0.45 m / < 1.2 m (Hall 1966) |
//! | `min_ttc_s` | min over frames and people of the time until the edge distance reaches 0 at constant velocities (NaN if never on course) |
//! | `path_irregularity_rad` | mean over frames of |heading − bearing to the goal| (Guzzi et al. 2013) |
//! | `stalled_time_s` | time with ‖v‖ < 0.05 m/s before the goal |
//! | `social_work` | Σ_k Σ_j ‖f_SFM(robot → j)‖·dt, the Helbing–Molnár repulsion the robot exerts on people (SocNavBench's social work, m/s) |
//! | `ped_deceleration_mps2` | mean over frames and people within 2 m of the robot of max(0, −d‖u_j‖/dt) |
//! | `angular_jerk_rad_s3` | mean of |ω_{k+1} − 2ω_k + ω_{k−1}| / dt² |
//! | `early_deviation_m`, `maneuver_lead_s` | early maneuvers, see [`super::maneuver`] |
//! | `human_collision_robot_moving` | 1 if a contact with a person began while the robot moved towards them faster than [`super::MOVING_TOWARDS_MPS`] (the rest of `human_collision` is people walking into a robot that stood or drew away) |
//!
//! Every metric is computed on every episode, collisions and timeouts included; where one is
//! undefined it is NaN and left out of a summary's mean ([`SocialMetrics::AVERAGED_OVER`]
//! says over which episodes each is averaged).

use serde::Serialize;
use socnav_core::geometry::farther_than;
use socnav_core::Vec2;

use crate::pedestrians::{Neighbour, SfmParams};
use crate::recording::Recording;

/// Every metric of one episode, in the order of [`SocialMetrics::NAMES`].
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SocialMetrics {
    /// See the module table.
    pub success: f64,
    /// See the module table.
    pub human_collision: f64,
    /// See the module table.
    pub obstacle_collision: f64,
    /// See the module table.
    pub timeout: f64,
    /// See the module table.
    pub time_to_goal_s: f64,
    /// See the module table.
    pub path_length_m: f64,
    /// See the module table.
    pub path_length_ratio: f64,
    /// See the module table.
    pub spl: f64,
    /// See the module table.
    pub mean_speed_mps: f64,
    /// See the module table.
    pub max_speed_mps: f64,
    /// See the module table.
    pub mean_accel_mps2: f64,
    /// See the module table.
    pub max_accel_mps2: f64,
    /// See the module table.
    pub mean_jerk_mps3: f64,
    /// See the module table.
    pub max_jerk_mps3: f64,
    /// See the module table.
    pub min_dist_to_human_m: f64,
    /// See the module table.
    pub intimate_space_pct: f64,
    /// See the module table.
    pub personal_space_pct: f64,
    /// See the module table.
    pub min_ttc_s: f64,
    /// See the module table.
    pub path_irregularity_rad: f64,
    /// See the module table.
    pub stalled_time_s: f64,
    /// See the module table.
    pub social_work: f64,
    /// See the module table.
    pub ped_deceleration_mps2: f64,
    /// See the module table.
    pub angular_jerk_rad_s3: f64,
    /// See [`super::maneuver`].
    pub early_deviation_m: f64,
    /// See [`super::maneuver`].
    pub maneuver_lead_s: f64,
    /// See the module table.
    pub human_collision_robot_moving: f64,
}

/// Hall's intimate-space radius, m.
pub const INTIMATE_M: f64 = 0.45;
/// Hall's personal-space radius, m.
pub const PERSONAL_M: f64 = 1.2;

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

pub use socnav_core::geometry::time_to_collision;

impl SocialMetrics {
    /// Column names, in field order.
    pub const NAMES: [&'static str; 26] = [
        "success",
        "human_collision",
        "obstacle_collision",
        "timeout",
        "time_to_goal_s",
        "path_length_m",
        "path_length_ratio",
        "spl",
        "mean_speed_mps",
        "max_speed_mps",
        "mean_accel_mps2",
        "max_accel_mps2",
        "mean_jerk_mps3",
        "max_jerk_mps3",
        "min_dist_to_human_m",
        "intimate_space_pct",
        "personal_space_pct",
        "min_ttc_s",
        "path_irregularity_rad",
        "stalled_time_s",
        "social_work",
        "ped_deceleration_mps2",
        "angular_jerk_rad_s3",
        "early_deviation_m",
        "maneuver_lead_s",
        "human_collision_robot_moving",
    ];

    /// Over which episodes a summary averages each metric (in [`Self::NAMES`] order): those
    /// where it is defined.
    pub const AVERAGED_OVER: [&'static str; 26] = {
        const ALL: &str = "all episodes";
        const PEOPLE: &str = "episodes with people";
        [
            ALL,
            ALL,
            ALL,
            ALL,
            "successful episodes",
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            PEOPLE,
            ALL,
            ALL,
            "episodes where someone was on a collision course",
            ALL,
            ALL,
            ALL,
            ALL,
            ALL,
            "episodes where someone came within 4 s time to collision of the straight path",
            PEOPLE,
            ALL,
        ]
    };

    /// The values, in [`Self::NAMES`] order.
    pub fn values(&self) -> [f64; 26] {
        [
            self.success,
            self.human_collision,
            self.obstacle_collision,
            self.timeout,
            self.time_to_goal_s,
            self.path_length_m,
            self.path_length_ratio,
            self.spl,
            self.mean_speed_mps,
            self.max_speed_mps,
            self.mean_accel_mps2,
            self.max_accel_mps2,
            self.mean_jerk_mps3,
            self.max_jerk_mps3,
            self.min_dist_to_human_m,
            self.intimate_space_pct,
            self.personal_space_pct,
            self.min_ttc_s,
            self.path_irregularity_rad,
            self.stalled_time_s,
            self.social_work,
            self.ped_deceleration_mps2,
            self.angular_jerk_rad_s3,
            self.early_deviation_m,
            self.maneuver_lead_s,
            self.human_collision_robot_moving,
        ]
    }

    /// The metrics from their values in [`Self::NAMES`] order (the inverse of [`Self::values`]:
    /// a saved row read back).
    pub fn from_values(v: [f64; 26]) -> Self {
        Self {
            success: v[0],
            human_collision: v[1],
            obstacle_collision: v[2],
            timeout: v[3],
            time_to_goal_s: v[4],
            path_length_m: v[5],
            path_length_ratio: v[6],
            spl: v[7],
            mean_speed_mps: v[8],
            max_speed_mps: v[9],
            mean_accel_mps2: v[10],
            max_accel_mps2: v[11],
            mean_jerk_mps3: v[12],
            max_jerk_mps3: v[13],
            min_dist_to_human_m: v[14],
            intimate_space_pct: v[15],
            personal_space_pct: v[16],
            min_ttc_s: v[17],
            path_irregularity_rad: v[18],
            stalled_time_s: v[19],
            social_work: v[20],
            ped_deceleration_mps2: v[21],
            angular_jerk_rad_s3: v[22],
            early_deviation_m: v[23],
            maneuver_lead_s: v[24],
            human_collision_robot_moving: v[25],
        }
    }

    /// Computes every metric of `rec`.
    pub fn compute(rec: &Recording) -> Self {
        Self::with_episode_metrics(rec, &super::EpisodeMetrics::compute(rec))
    }

    /// [`Self::compute`] from the [`super::EpisodeMetrics`] of `rec` already computed (as every
    /// episode's outcome carries them), so they are not computed twice.
    pub fn with_episode_metrics(rec: &Recording, head: &super::EpisodeMetrics) -> Self {
        let h = &rec.header;
        let frames = &rec.frames;
        let dt = h.dt_s;
        let r = h.robot_radius_m;
        let start = Vec2::from(h.robot_start);
        let goal = Vec2::from(h.goal);
        let straight = (start.distance(goal) - h.goal_tolerance_m).max(1e-9);

        let pos: Vec<Vec2> = frames.iter().map(|f| Vec2::new(f.robot.x, f.robot.y)).collect();
        let vel: Vec<Vec2> = frames.iter().map(|f| Vec2::new(f.robot.vx, f.robot.vy)).collect();
        let speeds: Vec<f64> = vel.iter().map(|v| v.norm()).collect();
        let accel: Vec<Vec2> = vel.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
        let accel_mag: Vec<f64> = accel.iter().map(|a| a.norm()).collect();
        let jerk: Vec<f64> = accel.windows(2).map(|w| ((w[1] - w[0]) / dt).norm()).collect();
        let omega: Vec<f64> = frames.iter().map(|f| f.robot.omega).collect();
        let ang_jerk: Vec<f64> =
            omega.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs() / (dt * dt)).collect();

        let (mut intimate, mut personal) = (0usize, 0usize);
        let mut min_ttc = f64::INFINITY;
        let mut irregularity = Vec::with_capacity(frames.len());
        let mut stalled = 0.0;
        let sfm = SfmParams::default();
        let mut social_work = 0.0;
        let mut decel = Vec::new();
        // Each frame's distance from the robot to each person, kept for the maneuver metrics.
        let mut distances = Vec::with_capacity(frames.iter().map(|f| f.pedestrians.len()).sum());
        for (k, f) in frames.iter().enumerate() {
            let p = pos[k];
            let mut nearest = f64::INFINITY;
            for ped in &f.pedestrians {
                let q = Vec2::new(ped.x, ped.y);
                let u = Vec2::new(ped.vx, ped.vy);
                let distance = p.distance(q);
                distances.push(distance);
                nearest = nearest.min(distance - r - ped.radius_m);
                if let Some(t) = time_to_collision(q - p, u - vel[k], r + ped.radius_m) {
                    min_ttc = min_ttc.min(t);
                }
                let robot = Neighbour { position: p, velocity: vel[k], radius_m: r };
                social_work += sfm.pedestrian_force(q, &robot).norm() * dt;
                if k > 0 && distance <= 2.0 {
                    if let Some(prev) = frames[k - 1].pedestrians.iter().find(|o| o.id == ped.id) {
                        let du = (u.norm() - Vec2::new(prev.vx, prev.vy).norm()) / dt;
                        decel.push((-du).max(0.0));
                    }
                }
            }
            if nearest < INTIMATE_M {
                intimate += 1;
            }
            if nearest < PERSONAL_M {
                personal += 1;
            }
            if farther_than(p - goal, h.goal_tolerance_m) {
                let bearing = (goal - p).angle();
                irregularity.push(socnav_core::normalize_angle(f.robot.theta - bearing).abs());
                if k > 0 && speeds[k] < 0.05 {
                    stalled += dt;
                }
            }
        }
        let n = frames.len().max(1) as f64;
        let nan_if_none = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let (early_deviation_m, maneuver_lead_s) = super::maneuver::early_maneuver(rec, &distances, &speeds);
        Self {
            success: head.success as u8 as f64,
            human_collision: (head.human_collisions > 0) as u8 as f64,
            obstacle_collision: (head.obstacle_collisions > 0) as u8 as f64,
            timeout: head.timeout as u8 as f64,
            // CrowdNav's navigation time: successes only (a collided run that went on to the
            // goal would otherwise pull the mean down).
            time_to_goal_s: if head.success { nan_if_none(head.time_to_goal_s) } else { f64::NAN },
            path_length_m: head.path_length_m,
            path_length_ratio: if straight > 0.0 { head.path_length_m / straight } else { f64::NAN },
            spl: if head.success { straight / head.path_length_m.max(straight).max(1e-12) } else { 0.0 },
            mean_speed_mps: mean(&speeds),
            max_speed_mps: max(&speeds),
            mean_accel_mps2: mean(&accel_mag),
            max_accel_mps2: max(&accel_mag),
            mean_jerk_mps3: mean(&jerk),
            max_jerk_mps3: max(&jerk),
            min_dist_to_human_m: nan_if_none(head.min_ped_dist_m),
            intimate_space_pct: 100.0 * intimate as f64 / n,
            personal_space_pct: 100.0 * personal as f64 / n,
            min_ttc_s: if min_ttc.is_finite() { min_ttc } else { f64::NAN },
            path_irregularity_rad: mean(&irregularity),
            stalled_time_s: stalled,
            social_work,
            ped_deceleration_mps2: mean(&decel),
            angular_jerk_rad_s3: mean(&ang_jerk),
            early_deviation_m,
            maneuver_lead_s,
            human_collision_robot_moving: (head.human_collisions_robot_moving > 0) as u8 as f64,
        }
    }
}

#[cfg(test)]
#[path = "social_tests.rs"]
mod tests;
