//! Episode metrics, computed from a [`Recording`] alone so any tool can recompute them: the
//! headline [`EpisodeMetrics`] that `socnav run` prints, and the full [`SocialMetrics`] set
//! used by evaluations.
//!
//! - `success`: the robot reached the goal (centre within the goal tolerance) before the time
//!   limit and never collided.
//! - `collisions`: number of collision onsets (a contact that was not present the frame
//!   before), with pedestrians (edge-to-edge distance < 0) plus with obstacles (distance
//!   from the robot's centre to an obstacle < its radius).
//! - `human_collisions_robot_moving`: the human collision onsets at which the robot was moving
//!   towards the person (its velocity along the line to them above
//!   [`MOVING_TOWARDS_MPS`]); the others are people walking into a robot that stands or
//!   draws away.
//! - `time_to_goal_s`: time of the first frame at the goal; `None` if never reached.
//! - `path_length_m`: Σ‖p_{k+1} − p_k‖ over the robot's frames.
//! - `min_ped_dist_m`: min over frames and pedestrians of ‖p_robot − p_ped‖ − r_robot − r_ped
//!   (edge to edge; negative while overlapping); `None` when there was nobody.

pub mod maneuver;
mod social;

pub use social::{time_to_collision, SocialMetrics, INTIMATE_M, PERSONAL_M};

use serde::{Deserialize, Serialize};
use socnav_core::geometry::farther_than;
use socnav_core::Vec2;

use crate::map::StaticMap;
use crate::recording::Recording;
use crate::scoring::contacts;

/// A robot moving towards a person faster than this when contact begins is counted in
/// `human_collisions_robot_moving`, m/s: slower is standing (a unicycle's creep, a turn on the
/// spot), and the person walked into it.
pub const MOVING_TOWARDS_MPS: f64 = 0.1;

/// The headline metrics of one episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Reached the goal in time without any collision.
    pub success: bool,
    /// Collision onsets with people and obstacles.
    pub collisions: u32,
    /// Collision onsets with people.
    pub human_collisions: u32,
    /// Of those, the ones at which the robot was moving towards the person.
    #[serde(default)]
    pub human_collisions_robot_moving: u32,
    /// Collision onsets with obstacles.
    pub obstacle_collisions: u32,
    /// The goal was not reached within the time limit.
    pub timeout: bool,
    /// Time at which the goal was reached, s.
    pub time_to_goal_s: Option<f64>,
    /// Length of the robot's path, m.
    pub path_length_m: f64,
    /// Smallest edge-to-edge distance to a pedestrian, m.
    pub min_ped_dist_m: Option<f64>,
}

impl EpisodeMetrics {
    /// Computes the metrics of a recording.
    pub fn compute(rec: &Recording) -> Self {
        let h = &rec.header;
        let map = StaticMap::new(&h.obstacles);
        let goal = Vec2::from(h.goal);
        let r = h.robot_radius_m;
        let mut human_collisions = 0;
        let mut human_collisions_robot_moving = 0;
        let mut obstacle_collisions = 0;
        let mut touching_humans: Vec<u32> = Vec::new();
        let mut touching_obstacle = false;
        let mut path_length_m = 0.0;
        let mut min_ped: Option<f64> = None;
        let mut time_to_goal_s = None;
        let mut prev: Option<Vec2> = None;
        let mut previous_frame = None;
        let mut now_touching = Vec::new();
        for f in &rec.frames {
            let p = Vec2::new(f.robot.x, f.robot.y);
            if let Some(q) = prev {
                path_length_m += p.distance(q);
            }
            prev = Some(p);
            for ped in &f.pedestrians {
                let gap = p.distance(Vec2::new(ped.x, ped.y)) - r - ped.radius_m;
                min_ped = Some(min_ped.map_or(gap, |m: f64| m.min(gap)));
            }
            // A contact counts once, when it begins (see `crate::scoring` for the rule).
            let hit_obstacle = contacts(h.scoring.collision, &map, r, previous_frame, f, &mut now_touching);
            let robot_velocity = Vec2::new(f.robot.vx, f.robot.vy);
            for id in now_touching.iter().filter(|id| !touching_humans.contains(id)) {
                human_collisions += 1;
                let towards = f.pedestrians.iter().find(|q| q.id == *id).map_or(0.0, |q| {
                    let to_person = Vec2::new(q.x, q.y) - p;
                    robot_velocity.dot(to_person.normalized_or_zero())
                });
                if towards > MOVING_TOWARDS_MPS {
                    human_collisions_robot_moving += 1;
                }
            }
            std::mem::swap(&mut touching_humans, &mut now_touching);
            previous_frame = Some(f);
            if hit_obstacle && !touching_obstacle {
                obstacle_collisions += 1;
            }
            touching_obstacle = hit_obstacle;
            if time_to_goal_s.is_none() && !farther_than(p - goal, h.goal_tolerance_m) {
                time_to_goal_s = Some(f.t_s);
            }
        }
        let collisions = human_collisions + obstacle_collisions;
        Self {
            success: time_to_goal_s.is_some() && collisions == 0,
            collisions,
            human_collisions,
            human_collisions_robot_moving,
            obstacle_collisions,
            // An episode ended by its first collision did not run out of time.
            timeout: time_to_goal_s.is_none() && !(h.scoring.terminate_on_collision && collisions > 0),
            time_to_goal_s,
            path_length_m,
            min_ped_dist_m: min_ped,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::ObstacleSpec;
    use crate::recording::{Frame, PedestrianFrame, RecordingHeader, RobotFrame, FORMAT};

    fn frame(t: f64, x: f64, peds: &[(u32, f64, f64)]) -> Frame {
        Frame {
            t_s: t,
            robot: RobotFrame { x, y: 0.0, theta: 0.0, vx: 1.0, vy: 0.0, omega: 0.0 },
            cmd: [1.0, 0.0, 0.0],
            pedestrians: peds.iter().map(|&(id, x, y)| PedestrianFrame::standing(id, x, y)).collect(),
            fault: None,
            stages: None,
        }
    }

    fn header(obstacles: Vec<ObstacleSpec>) -> RecordingHeader {
        RecordingHeader {
            format: FORMAT.into(),
            scenario: "t".into(),
            pipeline: "p".into(),
            seed: 0,
            dt_s: 1.0,
            duration_s: 10.0,
            robot_radius_m: 0.2,
            robot_start: [0.0, 0.0],
            goal: [3.0, 0.0],
            goal_tolerance_m: 0.25,
            obstacles,
            scoring: Default::default(),
        }
    }

    #[test]
    fn hand_computed_episode() {
        // Robot moves 0 → 3 m along x in 1 m steps; a pedestrian at (1, 1) then (2, 0.4).
        let rec = Recording {
            header: header(vec![]),
            frames: vec![
                frame(0.0, 0.0, &[(7, 1.0, 1.0)]),
                frame(1.0, 1.0, &[(7, 1.0, 1.0)]),
                frame(2.0, 2.0, &[(7, 2.0, 0.4)]),
                frame(3.0, 3.0, &[(7, 2.0, 0.4)]),
            ],
        };
        let m = EpisodeMetrics::compute(&rec);
        assert!((m.path_length_m - 3.0).abs() < 1e-12);
        assert_eq!(m.time_to_goal_s, Some(3.0));
        // Closest: frame 2, centre distance 0.4, edge 0.4 − 0.2 − 0.3 = −0.1: a collision.
        assert!((m.min_ped_dist_m.unwrap() + 0.1).abs() < 1e-12);
        assert_eq!(m.human_collisions, 1);
        assert!(!m.success && !m.timeout);
    }

    #[test]
    fn a_person_walking_into_a_standing_robot_is_not_the_robot_moving_into_them() {
        let standing = |t: f64, px: f64| Frame {
            robot: RobotFrame { x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0 },
            ..frame(t, 0.0, &[(3, px, 0.0)])
        };
        // The person comes from 2 m ahead to 0.4 m (edge −0.1): the robot stood still.
        let walked_into = Recording {
            header: header(vec![]),
            frames: vec![standing(0.0, 2.0), standing(1.0, 1.2), standing(2.0, 0.4)],
        };
        let m = EpisodeMetrics::compute(&walked_into);
        assert_eq!((m.human_collisions, m.human_collisions_robot_moving), (1, 0));
        // The robot drives at 1 m/s into a person standing 0.4 m ahead of where it ends.
        let drove_into = Recording {
            header: header(vec![]),
            frames: vec![
                frame(0.0, 0.0, &[(3, 2.4, 0.0)]),
                frame(1.0, 1.0, &[(3, 2.4, 0.0)]),
                frame(2.0, 2.0, &[(3, 2.4, 0.0)]),
            ],
        };
        let m = EpisodeMetrics::compute(&drove_into);
        assert_eq!((m.human_collisions, m.human_collisions_robot_moving), (1, 1));
        // Driving away from someone who catches up is not moving into them either.
        let reversing = |t: f64, x: f64, px: f64| Frame {
            robot: RobotFrame { x, y: 0.0, theta: 0.0, vx: -0.5, vy: 0.0, omega: 0.0 },
            ..frame(t, x, &[(3, px, 0.0)])
        };
        let caught = Recording {
            header: header(vec![]),
            frames: vec![reversing(0.0, 0.0, 2.0), reversing(1.0, -0.5, 0.5), reversing(2.0, -1.0, -0.6)],
        };
        let m = EpisodeMetrics::compute(&caught);
        assert_eq!((m.human_collisions, m.human_collisions_robot_moving), (1, 0));
    }

    #[test]
    fn a_long_contact_counts_once_and_obstacles_count() {
        let rec = Recording {
            header: header(vec![ObstacleSpec::Circle { center: [1.0, 0.0], radius_m: 0.1 }]),
            frames: vec![
                frame(0.0, 0.0, &[(1, 0.0, 0.4)]),
                frame(1.0, 0.0, &[(1, 0.0, 0.4)]),
                frame(2.0, 1.0, &[]),
            ],
        };
        let m = EpisodeMetrics::compute(&rec);
        assert_eq!(m.human_collisions, 1);
        assert_eq!(m.obstacle_collisions, 1);
        assert_eq!(m.collisions, 2);
        assert!(m.timeout && !m.success);
    }
}
