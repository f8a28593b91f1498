//! The simulator's side of privileged access ([`socnav_core::privileged`]): a [`World`] is a
//! [`Simulation`], and its fork is a copy of the moving bodies (crowd and robot) that shares
//! the static map and steps exactly as the world does (the same [`step_bodies`]).
//!
//! No sensor is simulated in a fork and no randomness is drawn, so forking and rolling out
//! never change the real episode: an episode with an expert is as deterministic as any other.

use socnav_core::{RobotState, Simulation, SimulationFork, Tracks, Vec2, VelocityCmd};

use crate::map::StaticMap;
use crate::pedestrians::Crowd;
use crate::robot::RobotBody;
use crate::world::{step_bodies, true_people, World};

/// A private copy of a [`World`]'s moving bodies.
pub struct WorldFork<'w> {
    map: &'w StaticMap,
    goal: Vec2,
    robot_visible: bool,
    robot_hidden: bool,
    dt_s: f64,
    time0_s: f64,
    steps: u64,
    initial: (Crowd, RobotBody),
    crowd: Crowd,
    robot: RobotBody,
}

impl<'w> WorldFork<'w> {
    /// A copy of `world` now.
    pub fn new(world: &'w World) -> Self {
        Self {
            map: &world.map,
            goal: world.goal,
            robot_visible: world.scenario.scenario.robot_visible,
            robot_hidden: false,
            dt_s: world.scenario.scenario.dt_s,
            time0_s: world.time_s,
            steps: 0,
            initial: (world.crowd.clone(), world.robot),
            crowd: world.crowd.clone(),
            robot: world.robot,
        }
    }

    fn time_s(&self) -> f64 {
        self.time0_s + self.steps as f64 * self.dt_s
    }
}

impl SimulationFork for WorldFork<'_> {
    fn rewind(&mut self) {
        self.crowd.clone_from(&self.initial.0);
        self.robot = self.initial.1;
        self.steps = 0;
    }

    fn step(&mut self, cmd: &VelocityCmd) {
        let t = self.time_s();
        let visible = self.robot_visible && !self.robot_hidden;
        step_bodies(&mut self.crowd, &mut self.robot, self.map, visible, t, self.dt_s, cmd);
        self.steps += 1;
    }

    fn set_robot_hidden(&mut self, hidden: bool) {
        self.robot_hidden = hidden;
    }

    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn elapsed_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    fn robot(&self) -> RobotState {
        self.robot.state(self.time_s(), self.goal)
    }

    fn people(&self, out: &mut Tracks) {
        true_people(&self.crowd.pedestrians, self.time_s(), out);
    }

    fn static_clearance_m(&self, p: Vec2) -> f64 {
        self.map.distance(p)
    }
}

impl Simulation for World {
    fn fork(&self) -> Box<dyn SimulationFork + '_> {
        Box::new(WorldFork::new(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn world() -> World {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/scenarios/frontal_approach.toml");
        World::new(&Scenario::load(std::path::Path::new(path)).unwrap(), 3).unwrap()
    }

    #[test]
    fn a_fork_steps_as_the_world_does_and_leaves_it_alone() {
        let mut w = world();
        let before = (w.robot, w.crowd.pedestrians.clone());
        let cmd = VelocityCmd::unicycle(0.8, 0.2);
        let mut fork = WorldFork::new(&w);
        for _ in 0..20 {
            fork.step(&cmd);
        }
        let (forked_robot, mut forked_people) = (fork.robot(), Tracks::EMPTY);
        fork.people(&mut forked_people);
        drop(fork);
        assert_eq!((w.robot, w.crowd.pedestrians.clone()), before, "forking must not move the world");
        for _ in 0..20 {
            w.step(&cmd);
        }
        assert_eq!(forked_robot, w.robot.state(w.time_s, w.goal));
        let real: Vec<Vec2> = w.crowd.pedestrians.iter().filter(|p| p.active).map(|p| p.position).collect();
        let forked: Vec<Vec2> = forked_people.as_slice().iter().map(|a| a.position).collect();
        assert_eq!(real, forked);
    }

    #[test]
    fn rewind_returns_to_the_forked_state() {
        let w = world();
        let mut fork = WorldFork::new(&w);
        let start = fork.robot();
        for _ in 0..10 {
            fork.step(&VelocityCmd::unicycle(1.0, 0.0));
        }
        assert!(fork.elapsed_s() > 0.99 && fork.robot() != start);
        fork.rewind();
        assert_eq!((fork.robot(), fork.elapsed_s()), (start, 0.0));
    }
}
