//! `Clone` for [`Pedestrian`] and [`Crowd`], written out so that `clone_from` copies field by
//! field into memory already held. A derived `clone_from` clones the whole source and drops
//! the old value: every rewind of a world fork (once per candidate an expert rolls out) then
//! allocated each pedestrian's route and the crowd's buffers again, about a thousand
//! allocations a tick. The crowd's scratch buffers are no part of its state (each step clears
//! them before use), so a copy starts with them empty and `clone_from` leaves them as they are.

use super::{Crowd, Pedestrian};

impl Clone for Pedestrian {
    fn clone(&self) -> Self {
        // Every other field is `Copy`; one that is not would not compile here.
        Self { route: self.route.clone(), replay: self.replay.clone(), ..*self }
    }

    fn clone_from(&mut self, source: &Self) {
        let (mut route, mut replay) = (std::mem::take(&mut self.route), self.replay.take());
        route.clone_from(&source.route);
        replay.clone_from(&source.replay);
        *self = Self { route, replay, ..*source };
    }
}

impl Clone for Crowd {
    fn clone(&self) -> Self {
        Self {
            pedestrians: self.pedestrians.clone(),
            model: self.model,
            orca: self.orca.clone(),
            sfm: self.sfm.clone(),
            arrival: self.arrival,
            reactive_within_m: self.reactive_within_m,
            next_velocity: Vec::new(),
            everyone: Vec::new(),
            neighbours: Vec::new(),
            obstacle_points: Vec::new(),
            orca_scratch: Default::default(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        // Destructured so that a field added later must be decided on here.
        let Self {
            pedestrians,
            model,
            orca,
            sfm,
            arrival,
            reactive_within_m,
            next_velocity: _,
            everyone: _,
            neighbours: _,
            obstacle_points: _,
            orca_scratch: _,
        } = source;
        // `Vec::clone_from` reuses the memory and each element's own `clone_from`.
        self.pedestrians.clone_from(pedestrians);
        self.model = *model;
        self.orca.clone_from(orca);
        self.sfm.clone_from(sfm);
        self.arrival = *arrival;
        self.reactive_within_m = *reactive_within_m;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Arrival, OnGoal, PedestrianModelKind};
    use super::*;
    use crate::map::StaticMap;
    use socnav_core::Vec2;

    /// Eight people crossing a plaza (routes of different lengths), stepped `steps` times.
    fn crowd_after(steps: usize) -> Crowd {
        let people = (0..8)
            .map(|i| {
                let a = i as f64 * 0.8;
                let (start, goal) =
                    (Vec2::new(4.0 * a.cos(), 4.0 * a.sin()), Vec2::new(-4.0 * a.cos(), -4.0 * a.sin()));
                let route =
                    (0..=i % 3 + 1).map(|k| start.lerp(goal, k as f64 / (i % 3 + 1) as f64)).collect();
                Pedestrian::new(i, route, 0.3, 1.0 + 0.05 * i as f64, 0.0)
            })
            .collect();
        let arrival = Arrival { on_goal: OnGoal::Return, goal_slowdown_m: 0.5 };
        let mut crowd =
            Crowd::new(people, PedestrianModelKind::Orca, Default::default(), Default::default(), arrival);
        let map = StaticMap::new(&[]);
        for k in 0..steps {
            crowd.step(None, &map, k as f64 * 0.1, 0.1);
        }
        crowd
    }

    /// What a crowd will do: its people after 30 more steps.
    fn future(mut crowd: Crowd) -> Vec<Pedestrian> {
        let map = StaticMap::new(&[]);
        for k in 0..30 {
            crowd.step(None, &map, k as f64 * 0.1, 0.1);
        }
        crowd.pedestrians
    }

    #[test]
    fn clone_from_is_a_clone_and_steps_the_same() {
        let (source, mut target) = (crowd_after(40), crowd_after(3));
        // The target has stepped (its scratch buffers hold something) and differs.
        assert_ne!(source.pedestrians, target.pedestrians);
        target.clone_from(&source);
        assert_eq!(target.pedestrians, source.pedestrians);
        assert_eq!(future(target), future(source.clone()));
    }

    #[test]
    fn clone_from_keeps_the_routes_memory() {
        let source = crowd_after(10);
        let mut target = source.clone();
        let routes: Vec<*const Vec2> = target.pedestrians.iter().map(|p| p.route.as_ptr()).collect();
        target.clone_from(&source);
        let after: Vec<*const Vec2> = target.pedestrians.iter().map(|p| p.route.as_ptr()).collect();
        assert_eq!(routes, after, "clone_from allocated new routes");
    }
}
