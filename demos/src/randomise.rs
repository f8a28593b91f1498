//! Per-episode randomisation of a scenario family for the expert's demonstrations
//! (`[demos.randomise]`): the crowd model, people's speeds, group sizes, extra people in the
//! open families, and door and corridor widths — so the learner sees more than the handful of
//! layouts the evaluation suite is built from.
//!
//! Seed-driven: the same family and seed give the same scenario. A draw that would put a start
//! or goal inside a wall is not used; the family runs as written instead.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use socnav_core::Vec2;
use socnav_sim::map::StaticMap;
use socnav_sim::scenario::{ObstacleSpec, PedestrianModelKind, RandomCrowdSpec, Scenario};

/// `[demos.randomise]`: what is drawn per episode, and for which share of the episodes.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomiseSpec {
    /// Share of the training and validation episodes randomised (0–1); the others, and every
    /// test episode, run the family as written.
    #[serde(default)]
    pub share: f64,
    /// The crowd model is drawn from these (empty: the family's own).
    #[serde(default)]
    pub crowd_models: Vec<PedestrianModelKind>,
    /// `[lo, hi]`: factor on the people's preferred (and group) speed.
    #[serde(default = "unit_range")]
    pub speed_scale: [f64; 2],
    /// `[lo, hi]`: people added to families without walls or a random crowd of their own,
    /// with random starts and goals around the robot's route.
    #[serde(default)]
    pub extra_people: [usize; 2],
    /// `[lo, hi]`: a walking group's size (where the family has a group).
    #[serde(default)]
    pub group_size: Option<[usize; 2]>,
    /// `[lo, hi]`: factor on every wall's offset across the line from the robot's start to its
    /// goal, so door and corridor widths change.
    #[serde(default = "unit_range")]
    pub lateral_scale: [f64; 2],
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

impl Default for RandomiseSpec {
    fn default() -> Self {
        Self {
            share: 0.0,
            crowd_models: Vec::new(),
            speed_scale: unit_range(),
            extra_people: [0, 0],
            group_size: None,
            lateral_scale: unit_range(),
        }
    }
}

impl RandomiseSpec {
    /// What is wrong with the spec, if anything: `(key, message)`.
    pub fn first_invalid(&self) -> Option<(&'static str, String)> {
        if !(0.0..=1.0).contains(&self.share) {
            return Some(("randomise.share", format!("must be in 0..=1, got {}", self.share)));
        }
        for (key, [lo, hi], max) in [
            ("randomise.speed_scale", self.speed_scale, 3.0),
            ("randomise.lateral_scale", self.lateral_scale, 3.0),
        ] {
            if !(lo.is_finite() && hi.is_finite() && 0.1 <= lo && lo <= hi && hi <= max) {
                return Some((key, format!("needs [lo, hi] with 0.1 ≤ lo ≤ hi ≤ {max}, got [{lo}, {hi}]")));
            }
        }
        for (key, range) in
            [("randomise.extra_people", Some(self.extra_people)), ("randomise.group_size", self.group_size)]
        {
            if let Some([lo, hi]) = range {
                if lo > hi || hi > 50 {
                    return Some((key, format!("needs [lo, hi] with lo ≤ hi ≤ 50, got [{lo}, {hi}]")));
                }
            }
        }
        None
    }

    /// `family` as randomised for `seed`, or as written when this episode is not in `share`
    /// or the draw would put a start or goal inside a wall.
    pub fn apply(&self, family: &Scenario, seed: u64) -> Scenario {
        // Its own stream: the episode's seed still drives the simulator as before.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x05EE_D0FD_E305);
        if self.share <= 0.0 || rng.random::<f64>() >= self.share {
            return family.clone();
        }
        let mut s = family.clone();
        if !self.crowd_models.is_empty() {
            s.pedestrians.model = self.crowd_models[rng.random_range(0..self.crowd_models.len())];
        }
        let speed = draw(&mut rng, self.speed_scale);
        s.pedestrians.preferred_speed_mps *= speed;
        for agent in &mut s.pedestrians.agent {
            agent.speed_mps = agent.speed_mps.map(|v| v * speed);
        }
        if let Some(group) = &mut s.pedestrians.group {
            group.speed_mps = group.speed_mps.map(|v| v * speed);
            if let Some([lo, hi]) = self.group_size {
                let n = rng.random_range(lo..=hi);
                (group.count_min, group.count_max) = (n, n);
            }
        }
        let (start, goal) = (Vec2::from(s.robot.start), Vec2::from(s.robot.goal));
        let along = (goal - start).normalized_or_zero();
        let across = along.perp();
        let [lo, hi] = self.extra_people;
        if s.obstacles.is_empty() && s.pedestrians.random.is_none() && hi > 0 {
            let n = rng.random_range(lo..=hi);
            if n > 0 {
                let corners = [start - across * 4.0 - along, goal + across * 4.0 + along];
                let min = [corners[0].x.min(corners[1].x), corners[0].y.min(corners[1].y)];
                let max = [corners[0].x.max(corners[1].x), corners[0].y.max(corners[1].y)];
                s.pedestrians.random =
                    Some(RandomCrowdSpec { count_min: n, count_max: n, min, max, discomfort_m: 0.2 });
            }
        }
        let k = draw(&mut rng, self.lateral_scale);
        let scale = |p: [f64; 2]| {
            let p = Vec2::from(p);
            let offset = (p - start).dot(across);
            let q = p + across * ((k - 1.0) * offset);
            [q.x, q.y]
        };
        for obstacle in &mut s.obstacles {
            match obstacle {
                ObstacleSpec::Segment { a, b, .. } => (*a, *b) = (scale(*a), scale(*b)),
                ObstacleSpec::Polygon { points, .. } => points.iter_mut().for_each(|p| *p = scale(*p)),
                ObstacleSpec::Circle { center, .. } => *center = scale(*center),
            }
        }
        if clear_of_walls(&s) {
            s
        } else {
            family.clone()
        }
    }
}

fn draw(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// Whether every start, waypoint and goal (the robot's, each person's, a group's members')
/// keeps its radius from the walls.
fn clear_of_walls(s: &Scenario) -> bool {
    if s.obstacles.is_empty() {
        return true;
    }
    let map = StaticMap::new(&s.obstacles);
    let clear = |p: [f64; 2], r: f64| map.distance(Vec2::from(p)) > r + 0.05;
    let r = s.pedestrians.radius_m;
    let robot = clear(s.robot.start, s.robot.radius_m) && clear(s.robot.goal, s.robot.radius_m);
    let agents = s.pedestrians.agent.iter().all(|a| {
        let margin = r + a.start_jitter_m.max(a.goal_jitter_m);
        clear(a.start, margin) && clear(a.goal, margin) && a.via.iter().all(|v| clear(*v, r))
    });
    let group = s.pedestrians.group.as_ref().is_none_or(|g| {
        let half_width = (g.count_max.saturating_sub(1)) as f64 / 2.0 * g.spacing_m;
        clear(g.start, r + half_width + g.jitter_m) && clear(g.goal, r + half_width + g.jitter_m)
    });
    robot && agents && group
}

#[cfg(test)]
mod tests {
    use super::*;

    fn family(name: &str) -> Scenario {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/scenarios").join(name);
        Scenario::load(&path).expect("shipped scenario")
    }

    fn spec() -> RandomiseSpec {
        RandomiseSpec {
            share: 1.0,
            crowd_models: vec![PedestrianModelKind::Orca, PedestrianModelKind::Sfm],
            speed_scale: [0.8, 1.2],
            extra_people: [1, 6],
            group_size: Some([2, 5]),
            lateral_scale: [0.9, 1.4],
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_scenario_and_share_zero_changes_nothing() {
        let doorway = family("doorway.toml");
        let a = format!("{:?}", spec().apply(&doorway, 7));
        assert_eq!(a, format!("{:?}", spec().apply(&doorway, 7)));
        let none = RandomiseSpec { share: 0.0, ..spec() };
        assert_eq!(format!("{:?}", none.apply(&doorway, 7)), format!("{doorway:?}"));
    }

    #[test]
    fn door_widths_change_and_stay_clear_of_every_start() {
        let doorway = family("doorway.toml");
        let widths: Vec<String> =
            (0..20).map(|seed| format!("{:?}", spec().apply(&doorway, seed).obstacles)).collect();
        let distinct: std::collections::BTreeSet<&String> = widths.iter().collect();
        assert!(distinct.len() > 10, "only {} distinct maps in 20 seeds", distinct.len());
        for seed in 0..50 {
            assert!(clear_of_walls(&spec().apply(&doorway, seed)), "seed {seed}");
        }
    }

    #[test]
    fn open_families_get_extra_people_and_group_sizes_are_drawn() {
        let group = family("walking_group.toml");
        let sizes: std::collections::BTreeSet<usize> = (0..40)
            .map(|seed| spec().apply(&group, seed).pedestrians.group.expect("a group").count_min)
            .collect();
        assert_eq!(sizes, (2..=5).collect());
        let extra = spec().apply(&group, 3).pedestrians.random.expect("extra people");
        assert!((1..=6).contains(&extra.count_min));
        // A family with walls gets none (they could be placed inside a wall).
        assert!(spec().apply(&family("doorway.toml"), 3).pedestrians.random.is_none());
    }

    #[test]
    fn bad_ranges_are_named() {
        let bad = RandomiseSpec { speed_scale: [1.2, 0.8], ..spec() };
        assert_eq!(bad.first_invalid().map(|(k, _)| k), Some("randomise.speed_scale"));
        let bad = RandomiseSpec { share: 1.5, ..spec() };
        assert_eq!(bad.first_invalid().map(|(k, _)| k), Some("randomise.share"));
        assert_eq!(spec().first_invalid(), None);
    }
}
