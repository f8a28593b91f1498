//! The simulator's side of privileged access ([`socnav_core::privileged`]): a [`World`] is a
//! [`Simulation`], and its fork is a copy of the moving bodies (crowd and robot) that shares
//! the static map and steps exactly as the world does (the same [`step_bodies`]).
//!
//! No sensor is simulated in a fork and no randomness is drawn, so forking and rolling out
//! never change the real episode: an episode with an expert is as deterministic as any other.

use std::borrow::BorrowMut;

use socnav_core::{ForkSlot, RobotState, Simulation, SimulationFork, Tracks, Vec2, VelocityCmd};

use crate::map::StaticMap;
use crate::pedestrians::Crowd;
use crate::robot::RobotBody;
use crate::world::{step_bodies, true_people, World};

/// The moving bodies of a fork: as forked, and as stepped since.
pub struct ForkBodies {
    initial: (Crowd, RobotBody),
    crowd: Crowd,
    robot: RobotBody,
}

impl ForkBodies {
    /// `world`'s bodies now.
    fn of(world: &World) -> Self {
        Self { initial: (world.crowd.clone(), world.robot), crowd: world.crowd.clone(), robot: world.robot }
    }

    /// Becomes `world`'s bodies now, in the memory already held (`Crowd::clone_from`).
    fn refork(&mut self, world: &World) {
        self.initial.0.clone_from(&world.crowd);
        self.initial.1 = world.robot;
        self.crowd.clone_from(&world.crowd);
        self.robot = world.robot;
    }
}

/// A private copy of a [`World`]'s moving bodies, which it owns (`B = ForkBodies`, from
/// [`Simulation::fork`]) or borrows from a [`ForkSlot`] (`B = &mut ForkBodies`, from
/// [`Simulation::with_fork`]).
pub struct WorldFork<'w, B: BorrowMut<ForkBodies> = ForkBodies> {
    map: &'w StaticMap,
    goal: Vec2,
    robot_visible: bool,
    robot_hidden: bool,
    dt_s: f64,
    time0_s: f64,
    steps: u64,
    bodies: B,
}

impl<'w> WorldFork<'w> {
    /// A copy of `world` now.
    pub fn new(world: &'w World) -> Self {
        Self::over(world, ForkBodies::of(world))
    }
}

impl<'w, B: BorrowMut<ForkBodies>> WorldFork<'w, B> {
    /// A fork of `world` whose bodies, already `world`'s now, are `bodies`.
    fn over(world: &'w World, bodies: B) -> Self {
        Self {
            map: &world.map,
            goal: world.goal,
            robot_visible: world.scenario.scenario.robot_visible,
            robot_hidden: false,
            dt_s: world.scenario.scenario.dt_s,
            time0_s: world.time_s,
            steps: 0,
            bodies,
        }
    }

    fn time_s(&self) -> f64 {
        self.time0_s + self.steps as f64 * self.dt_s
    }
}

impl<B: BorrowMut<ForkBodies>> SimulationFork for WorldFork<'_, B> {
    fn rewind(&mut self) {
        let b = self.bodies.borrow_mut();
        b.crowd.clone_from(&b.initial.0);
        b.robot = b.initial.1;
        self.steps = 0;
    }

    fn step(&mut self, cmd: &VelocityCmd) {
        let t = self.time_s();
        let visible = self.robot_visible && !self.robot_hidden;
        let b = self.bodies.borrow_mut();
        step_bodies(&mut b.crowd, &mut b.robot, self.map, visible, t, self.dt_s, cmd);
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
        self.bodies.borrow().robot.state(self.time_s(), self.goal)
    }

    fn people(&self, out: &mut Tracks) {
        true_people(&self.bodies.borrow().crowd.pedestrians, self.time_s(), out);
    }

    fn static_clearance_m(&self, p: Vec2) -> f64 {
        self.map.distance(p)
    }
}

impl Simulation for World {
    fn fork(&self) -> Box<dyn SimulationFork + '_> {
        Box::new(WorldFork::new(self))
    }

    fn with_fork(&self, slot: &mut ForkSlot, f: &mut dyn FnMut(&mut dyn SimulationFork)) {
        // Filled the first time, then made this world's bodies now in the memory it holds.
        let bodies = slot.get_or_insert_with(|| ForkBodies::of(self));
        bodies.refork(self);
        f(&mut WorldFork::over(self, bodies));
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

    #[test]
    fn a_kept_fork_is_the_world_as_it_is_now_each_time() {
        let mut w = world();
        let mut slot = ForkSlot::default();
        let cmd = VelocityCmd::unicycle(0.7, -0.1);
        for round in 0..3 {
            // What a fresh fork does from here...
            let mut fresh = WorldFork::new(&w);
            let mut expected = Tracks::EMPTY;
            for _ in 0..15 {
                fresh.step(&cmd);
            }
            fresh.people(&mut expected);
            let expected = (fresh.robot(), expected.as_slice().to_vec());
            drop(fresh);
            // ...a fork from the kept slot does too, though it stepped elsewhere last round.
            let mut got = None;
            w.with_fork(&mut slot, &mut |fork| {
                assert_eq!(fork.elapsed_s(), 0.0, "round {round}");
                for _ in 0..15 {
                    fork.step(&cmd);
                }
                let mut people = Tracks::EMPTY;
                fork.people(&mut people);
                got = Some((fork.robot(), people.as_slice().to_vec()));
            });
            assert_eq!(got, Some(expected), "round {round}");
            for _ in 0..10 {
                w.step(&VelocityCmd::unicycle(0.5, 0.3));
            }
        }
    }
}
