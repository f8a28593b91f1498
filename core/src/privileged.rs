//! Privileged simulator access: what only a simulation can give a stage.
//!
//! A real robot sees the world through its sensors. In simulation a stage may be handed more:
//! the true state of every person and a private copy of the world it can roll forward under
//! candidate commands, with people reacting to the robot as they would. That is what an
//! *expert* (a demonstrator, an upper bound) needs, and nothing else should use it.
//!
//! The access is explicit and typed, never a global: the episode loop passes a
//! [`Simulation`] into [`SocialInput::simulation`](crate::SocialInput::simulation) for the
//! duration of one `plan` call. Outside an in-process simulation — a stage process over
//! iceoryx2, a plugin library behind the C ABI, a real robot — the field is `None`, and a
//! stage that needs it must fail with a clear [`StageError`](crate::StageError).

use std::any::Any;

use crate::geometry::Vec2;
use crate::messages::{RobotState, Tracks, VelocityCmd};

/// The running simulation, as a stage may see it during one call.
pub trait Simulation {
    /// A private copy of the world as it is now; stepping it never touches the real one.
    fn fork(&self) -> Box<dyn SimulationFork + '_>;

    /// [`Self::fork`] handed to `f` for the length of the call, in memory the simulator keeps
    /// in `slot` from one call to the next: a stage that forks every tick keeps a [`ForkSlot`]
    /// and, after its first tick, allocates nothing to fork. A simulator that does not reuse
    /// memory forks as [`Self::fork`] does.
    fn with_fork(&self, slot: &mut ForkSlot, f: &mut dyn FnMut(&mut dyn SimulationFork)) {
        let _ = slot;
        f(&mut *self.fork())
    }
}

/// Memory a [`Simulation`] keeps a fork in between calls of [`Simulation::with_fork`]; the
/// stage only holds it. Empty by default.
#[derive(Default)]
pub struct ForkSlot(Option<Box<dyn Any + Send>>);

impl ForkSlot {
    /// The simulator's storage of type `T` in this slot, made by `make` when the slot is empty
    /// or holds another type (another simulator's).
    pub fn get_or_insert_with<T: Any + Send>(&mut self, make: impl FnOnce() -> T) -> &mut T {
        if !self.0.as_ref().is_some_and(|b| b.is::<T>()) {
            self.0 = Some(Box::new(make()));
        }
        match self.0.as_mut().and_then(|b| b.downcast_mut::<T>()) {
            Some(t) => t,
            None => unreachable!("the slot was just filled with a T"),
        }
    }
}

impl std::fmt::Debug for ForkSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("ForkSlot").field(&self.0.as_ref().map(|_| "…")).finish()
    }
}

/// A private copy of the world that can be stepped and rewound.
pub trait SimulationFork {
    /// Back to the state the fork was taken in.
    fn rewind(&mut self);
    /// Advances the copy by one simulation step with the robot commanded by `cmd` (the base's
    /// limits apply, and people react to the robot when the scenario lets them see it).
    fn step(&mut self, cmd: &VelocityCmd);
    /// Hides the robot from the people of this copy (or shows it again, if the scenario lets
    /// them see it): the counterfactual "what would they do without the robot".
    fn set_robot_hidden(&mut self, hidden: bool);
    /// The simulation step, s.
    fn dt_s(&self) -> f64;
    /// Seconds simulated since the fork was taken.
    fn elapsed_s(&self) -> f64;
    /// The robot's true state.
    fn robot(&self) -> RobotState;
    /// Every person in the scene now, true positions and velocities (no noise, no occlusion).
    fn people(&self, out: &mut Tracks);
    /// Distance from `p` to the nearest static obstacle, m (`f64::INFINITY` when there is none).
    fn static_clearance_m(&self, p: Vec2) -> f64;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A world of one robot driving at its command, forked the plain way.
    struct Line;

    struct LineFork(f64);

    impl SimulationFork for LineFork {
        fn rewind(&mut self) {
            self.0 = 0.0;
        }
        fn step(&mut self, cmd: &VelocityCmd) {
            self.0 += cmd.vx_mps * 0.1;
        }
        fn set_robot_hidden(&mut self, _hidden: bool) {}
        fn dt_s(&self) -> f64 {
            0.1
        }
        fn elapsed_s(&self) -> f64 {
            0.0
        }
        fn robot(&self) -> RobotState {
            let mut r = RobotState::default();
            r.pose.position = Vec2::new(self.0, 0.0);
            r
        }
        fn people(&self, out: &mut Tracks) {
            out.clear();
        }
        fn static_clearance_m(&self, _p: Vec2) -> f64 {
            f64::INFINITY
        }
    }

    impl Simulation for Line {
        fn fork(&self) -> Box<dyn SimulationFork + '_> {
            Box::new(LineFork(0.0))
        }
    }

    #[test]
    fn with_fork_by_default_hands_over_a_plain_fork_once() {
        let mut slot = ForkSlot::default();
        let mut calls = 0;
        Line.with_fork(&mut slot, &mut |fork| {
            fork.step(&VelocityCmd::unicycle(1.0, 0.0));
            calls += 1;
            assert!((fork.robot().pose.position.x - 0.1).abs() < 1e-12);
        });
        assert_eq!(calls, 1);
    }

    #[test]
    fn a_slot_keeps_one_type_and_replaces_another() {
        let mut slot = ForkSlot::default();
        *slot.get_or_insert_with(|| 1u32) += 1;
        assert_eq!(*slot.get_or_insert_with(|| 7u32), 2, "kept, not made again");
        assert_eq!(*slot.get_or_insert_with(|| String::from("other")), "other");
        assert_eq!(*slot.get_or_insert_with(|| 7u32), 7, "another simulator's storage is replaced");
    }
}
