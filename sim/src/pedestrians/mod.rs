//! Pedestrians and the crowd that moves them with the models of `socnav-crowd` ([`orca`],
//! [`sfm`], re-exported here).
//!
//! A pedestrian walks its route (start → via points → goal) at its preferred speed; the model
//! turns the preferred velocity into an actual one that avoids the others, the obstacles and,
//! when the scenario makes the robot visible, the robot.

mod copy;
pub mod replay;

pub use socnav_crowd::{linear_program, orca, sfm, Neighbour, OrcaParams, SfmParams};
use socnav_crowd::{CrowdModel, Walker};

use serde::{Deserialize, Serialize};
use socnav_core::geometry::farther_than;
use socnav_core::Vec2;

use crate::map::StaticMap;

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

/// One simulated pedestrian. (Its `Clone` is written out in [`copy`], so that `clone_from`
/// reuses the route's memory.)
#[derive(Debug, PartialEq)]
pub struct Pedestrian {
    /// Stable identity.
    pub id: u32,
    /// Position, m.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Footprint radius, m.
    pub radius_m: f64,
    /// Preferred walking speed, m/s.
    pub preferred_speed_mps: f64,
    /// The whole route: start, via points, goal.
    pub route: Vec<Vec2>,
    /// Index into `route` of the waypoint being walked to (≥ 1).
    pub next_waypoint: usize,
    /// The pedestrian enters the scene at this time, s.
    pub appear_s: f64,
    /// In the scene (appeared).
    pub active: bool,
    /// At its final goal (and staying there).
    pub arrived: bool,
    /// Following a recorded track instead of the model (`None`: the model moves it).
    pub replay: Option<replay::Follow>,
}

impl Pedestrian {
    /// A pedestrian at the start of `route`, walking it at `speed` m/s; it appears at
    /// `appear_s` (active at once when ≤ 0).
    pub fn new(index: usize, route: Vec<Vec2>, radius_m: f64, speed: f64, appear_s: f64) -> Self {
        Self {
            id: index as u32,
            position: route[0],
            velocity: Vec2::ZERO,
            radius_m,
            preferred_speed_mps: speed,
            route,
            next_waypoint: 1,
            appear_s,
            active: appear_s <= 0.0,
            arrived: false,
            replay: None,
        }
    }

    /// Where it is heading now.
    pub fn current_target(&self) -> Vec2 {
        self.route[self.next_waypoint.min(self.route.len() - 1)]
    }

    /// Towards the current waypoint at the preferred speed, slowing down within
    /// `goal_slowdown_m` of the last one so the pedestrian settles on its goal.
    fn preferred_velocity(&self, goal_slowdown_m: f64) -> Vec2 {
        if self.arrived {
            return Vec2::ZERO;
        }
        let to = self.current_target() - self.position;
        let d = to.norm();
        let last = self.next_waypoint + 1 >= self.route.len();
        let speed = if last && goal_slowdown_m > 0.0 {
            self.preferred_speed_mps.min(d / goal_slowdown_m)
        } else {
            self.preferred_speed_mps
        };
        to.unit_given_norm(d) * speed
    }

    fn advance_route(&mut self, on_goal: OnGoal) {
        if self.arrived {
            return;
        }
        let last = self.next_waypoint + 1 >= self.route.len();
        let reach = if last { 0.1 } else { self.radius_m.max(0.3) };
        if farther_than(self.position - self.current_target(), reach) {
            return;
        }
        if !last {
            self.next_waypoint += 1;
            return;
        }
        match on_goal {
            OnGoal::Stop => self.arrived = true,
            // Never done: it keeps closing in on its goal (CrowdNav's humans).
            OnGoal::KeepWalking => {}
            OnGoal::Return => {
                // Walk the same route back.
                self.route.reverse();
                self.next_waypoint = 1;
            }
        }
    }
}

/// How pedestrians arrive at their last waypoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrival {
    /// What they do there.
    pub on_goal: OnGoal,
    /// They slow down within this distance of it (0: not at all), m.
    pub goal_slowdown_m: f64,
}

/// The crowd and the model that moves it. (Its `Clone` is written out in [`copy`]: a fork of
/// the world rewinds its crowd with `clone_from` for every candidate an expert rolls out, and
/// that must reuse memory, not allocate it.)
#[derive(Debug)]
pub struct Crowd {
    /// The pedestrians, in id order.
    pub pedestrians: Vec<Pedestrian>,
    model: PedestrianModelKind,
    orca: OrcaParams,
    sfm: SfmParams,
    arrival: Arrival,
    /// Replayed people within this distance of a visible robot hand over to the model (0: never), m.
    reactive_within_m: f64,
    next_velocity: Vec<Vec2>,
    /// Every active person (in id order) and the robot, as neighbours, at the step's start.
    everyone: Vec<Neighbour>,
    /// `everyone` less the person being moved.
    neighbours: Vec<Neighbour>,
    obstacle_points: Vec<Vec2>,
    orca_scratch: orca::OrcaScratch,
}

impl Crowd {
    /// A crowd driven by `model`.
    pub fn new(
        pedestrians: Vec<Pedestrian>,
        model: PedestrianModelKind,
        orca: OrcaParams,
        sfm: SfmParams,
        arrival: Arrival,
    ) -> Self {
        Self {
            pedestrians,
            model,
            orca,
            sfm,
            arrival,
            reactive_within_m: 0.0,
            next_velocity: Vec::new(),
            everyone: Vec::new(),
            neighbours: Vec::new(),
            obstacle_points: Vec::new(),
            orca_scratch: orca::OrcaScratch::default(),
        }
    }

    /// Replayed people within `m` of a visible robot hand over to the model (reactive replay).
    pub fn with_reactive_replay(mut self, m: f64) -> Self {
        self.reactive_within_m = m;
        self
    }

    /// Whether `p` reacts to a robot at `robot`: the robot is visible (the scenario's
    /// `robot_visible`), `p` walks by the model rather than replaying a recorded track, and,
    /// under the social force model, the robot is inside `p`'s field of view around their
    /// walking direction (towards their next waypoint when standing). ORCA sees all round.
    pub fn sees_robot(&self, p: &Pedestrian, robot: Vec2, robot_visible: bool) -> bool {
        if !robot_visible || p.replay.is_some() {
            return false;
        }
        match self.model {
            PedestrianModelKind::Orca => true,
            PedestrianModelKind::Sfm => {
                let walking =
                    if p.velocity.norm() > 1e-6 { p.velocity } else { p.current_target() - p.position };
                self.sfm.in_view(walking.normalized_or_zero(), robot - p.position)
            }
        }
    }

    /// Advances every pedestrian by `dt_s`; `robot` is `Some` when pedestrians can see it.
    pub fn step(&mut self, robot: Option<Neighbour>, map: &StaticMap, time_s: f64, dt_s: f64) {
        for p in &mut self.pedestrians {
            if !p.active && time_s + 1e-9 >= p.appear_s {
                p.active = true;
            }
            // Reactive replay: close to the robot, the model takes over towards the track's end.
            if let (Some(r), Some(follow)) = (robot, &p.replay) {
                if p.active && p.position.distance(r.position) < self.reactive_within_m {
                    let track = follow.track();
                    let end = track.points[track.points.len() - 1].1;
                    p.preferred_speed_mps = track.mean_speed_mps().clamp(0.3, 2.0);
                    p.route = vec![p.position, end];
                    p.next_waypoint = 1;
                    p.replay = None;
                }
            }
        }
        self.next_velocity.clear();
        let obstacle_range = match self.model {
            PedestrianModelKind::Orca => self.orca.time_horizon_obst_s * 1.5 + 1.0,
            PedestrianModelKind::Sfm => 2.0,
        };
        self.everyone.clear();
        self.everyone.extend(self.pedestrians.iter().filter(|p| p.active).map(|p| Neighbour {
            position: p.position,
            velocity: p.velocity,
            radius_m: p.radius_m,
        }));
        self.everyone.extend(robot);
        // Everyone less the first active person; from one active person to the next, only the
        // slot of the one before changes (it held the next person, and now holds its own).
        self.neighbours.clear();
        self.neighbours.extend_from_slice(self.everyone.get(1..).unwrap_or_default());
        let mut active_index = 0;
        for i in 0..self.pedestrians.len() {
            let me = &self.pedestrians[i];
            if !me.active {
                self.next_velocity.push(Vec2::ZERO);
                continue;
            }
            if active_index > 0 {
                self.neighbours[active_index - 1] = self.everyone[active_index - 1];
            }
            active_index += 1;
            if let Some(follow) = &me.replay {
                // Exactly where the recording has them at the end of the step.
                self.next_velocity.push((follow.position_at(time_s + dt_s) - me.position) / dt_s);
                continue;
            }
            map.nearby_points(me.position, obstacle_range, &mut self.obstacle_points);
            let preferred = me.preferred_velocity(self.arrival.goal_slowdown_m);
            let model = match self.model {
                PedestrianModelKind::Orca => CrowdModel::Orca(&self.orca),
                PedestrianModelKind::Sfm => CrowdModel::Sfm(&self.sfm),
            };
            let walker = Walker {
                position: me.position,
                velocity: me.velocity,
                radius_m: me.radius_m,
                preferred_velocity: preferred,
                preferred_speed_mps: me.preferred_speed_mps,
            };
            let v = model.velocity(
                &walker,
                &self.neighbours,
                &self.obstacle_points,
                dt_s,
                &mut self.orca_scratch,
            );
            self.next_velocity.push(if v.is_finite() { v } else { Vec2::ZERO });
        }
        for (p, v) in self.pedestrians.iter_mut().zip(&self.next_velocity) {
            if !p.active {
                continue;
            }
            p.velocity = *v;
            p.position += *v * dt_s;
            if let Some(follow) = &p.replay {
                if follow.ended(time_s + dt_s) {
                    // Their track ends: they leave the scene for good.
                    p.active = false;
                    p.appear_s = f64::INFINITY;
                }
                continue;
            }
            p.advance_route(self.arrival.on_goal);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crowd(model: PedestrianModelKind, velocity: Vec2) -> Crowd {
        let mut p = Pedestrian::new(0, vec![Vec2::ZERO, Vec2::new(10.0, 0.0)], 0.3, 1.2, 0.0);
        p.velocity = velocity;
        let arrival = Arrival { on_goal: OnGoal::Stop, goal_slowdown_m: 0.5 };
        Crowd::new(vec![p], model, OrcaParams::default(), SfmParams::default(), arrival)
    }

    #[test]
    fn a_person_sees_a_visible_robot_all_round_under_orca_and_only_ahead_under_the_social_force_model() {
        let (ahead, behind) = (Vec2::new(3.0, 0.5), Vec2::new(-3.0, 0.0));
        let walking = Vec2::new(1.2, 0.0);
        let orca = crowd(PedestrianModelKind::Orca, walking);
        let p = &orca.pedestrians[0];
        assert!(orca.sees_robot(p, ahead, true) && orca.sees_robot(p, behind, true));
        assert!(!orca.sees_robot(p, ahead, false), "an invisible robot is seen by no one");
        let sfm = crowd(PedestrianModelKind::Sfm, walking);
        let p = &sfm.pedestrians[0];
        assert!(sfm.sees_robot(p, ahead, true));
        assert!(!sfm.sees_robot(p, behind, true), "behind them, outside a 200° field of view");
        // Standing, they look towards their next waypoint.
        let standing = crowd(PedestrianModelKind::Sfm, Vec2::ZERO);
        let p = &standing.pedestrians[0];
        assert!(standing.sees_robot(p, ahead, true) && !standing.sees_robot(p, behind, true));
    }

    /// Each person is moved among everyone else who is in the scene, in id order, then the
    /// robot: the reference builds that list afresh for each, as the step once did.
    #[test]
    fn everyone_moves_among_all_the_others_in_the_scene_and_the_robot() {
        for model in [PedestrianModelKind::Sfm, PedestrianModelKind::Orca] {
            let people: Vec<Pedestrian> = (0..7)
                .map(|k| {
                    let k = k as f64;
                    let route =
                        vec![Vec2::new(k * 0.9 - 3.0, (k * 1.7).sin()), Vec2::new(3.0 - k, 2.0 - k * 0.5)];
                    // Two of them are not in the scene yet.
                    let appear_s = if k == 0.0 || k == 4.0 { 5.0 } else { 0.0 };
                    let mut p = Pedestrian::new(k as usize, route, 0.3, 1.0 + 0.1 * k, appear_s);
                    p.velocity = Vec2::new((k * 0.7).cos(), (k * 0.3).sin()) * 0.8;
                    p
                })
                .collect();
            let arrival = Arrival { on_goal: OnGoal::Stop, goal_slowdown_m: 0.5 };
            let mut crowd = Crowd::new(people, model, OrcaParams::default(), SfmParams::default(), arrival);
            let robot =
                Neighbour { position: Vec2::new(0.5, -0.2), velocity: Vec2::new(0.4, 0.1), radius_m: 0.3 };
            let map = StaticMap::new(&[]);
            let (dt_s, before) = (0.1, crowd.pedestrians.clone());
            let as_neighbour = |p: &Pedestrian| Neighbour {
                position: p.position,
                velocity: p.velocity,
                radius_m: p.radius_m,
            };
            let model_of = match model {
                PedestrianModelKind::Orca => CrowdModel::Orca(&crowd.orca),
                PedestrianModelKind::Sfm => CrowdModel::Sfm(&crowd.sfm),
            };
            let mut scratch = orca::OrcaScratch::default();
            let expected: Vec<Vec2> = before
                .iter()
                .enumerate()
                .map(|(i, me)| {
                    if !me.active {
                        return me.position;
                    }
                    let mut others: Vec<Neighbour> = before
                        .iter()
                        .enumerate()
                        .filter(|(j, o)| *j != i && o.active)
                        .map(|(_, o)| as_neighbour(o))
                        .collect();
                    others.push(robot);
                    let walker = Walker {
                        position: me.position,
                        velocity: me.velocity,
                        radius_m: me.radius_m,
                        preferred_velocity: me.preferred_velocity(arrival.goal_slowdown_m),
                        preferred_speed_mps: me.preferred_speed_mps,
                    };
                    me.position + model_of.velocity(&walker, &others, &[], dt_s, &mut scratch) * dt_s
                })
                .collect();
            crowd.step(Some(robot), &map, 0.0, dt_s);
            let moved: Vec<Vec2> = crowd.pedestrians.iter().map(|p| p.position).collect();
            assert_eq!(moved, expected, "{model:?}");
        }
    }
}
