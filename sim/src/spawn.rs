//! Seeded placement of generated crowds: CrowdNav's circle and square crossings, a random
//! crowd in a region, and a walking group. Every candidate start and goal keeps its clearance
//! (radius + other radius + discomfort) from the robot's start and goal and from the other
//! people's, as CrowdNav's generators do; a placement that cannot be satisfied is an error,
//! never a silent overlap.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use socnav_core::Vec2;

use crate::pedestrians::Pedestrian;
use crate::scenario::{CircleSpec, GroupSpec, RandomCrowdSpec, Scenario, SquareSpec};

/// Why an episode could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SpawnError {
    /// The random placement could not satisfy the clearance constraints.
    #[error("scenario {scenario}: could not place pedestrian {index} clear of the others after {tries} tries (seed {seed}); reduce the count or the discomfort distance")]
    Placement {
        /// Scenario name.
        scenario: String,
        /// Index of the pedestrian.
        index: usize,
        /// Tries made.
        tries: usize,
        /// Seed.
        seed: u64,
    },
    /// The pipeline's rate does not fit the scenario's time step.
    #[error("scenario {scenario} steps every {dt_s} s, pipeline rate {rate_hz} Hz: {problem}")]
    PipelineRate {
        /// Scenario name.
        scenario: String,
        /// The scenario's step, s.
        dt_s: f64,
        /// The pipeline's rate, Hz.
        rate_hz: f64,
        /// What does not fit.
        problem: String,
    },
}

pub(crate) fn jitter(rng: &mut ChaCha8Rng, p: [f64; 2], half_width_m: f64) -> Vec2 {
    if half_width_m <= 0.0 {
        return Vec2::from(p);
    }
    Vec2::new(
        p[0] + rng.random_range(-half_width_m..=half_width_m),
        p[1] + rng.random_range(-half_width_m..=half_width_m),
    )
}

const TRIES: usize = 10_000;

/// Places generated people for one episode.
pub struct Placer<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The episode seed (for error messages).
    pub seed: u64,
    /// The robot's start.
    pub robot_start: Vec2,
    /// The robot's goal.
    pub robot_goal: Vec2,
}

impl Placer<'_> {
    fn clear(&self, p: Vec2, peds: &[Pedestrian], discomfort: f64) -> bool {
        let r = self.scenario.pedestrians.radius_m;
        let robot_clear = r + self.scenario.robot.radius_m + discomfort;
        let human_clear = 2.0 * r + discomfort;
        p.distance(self.robot_start) >= robot_clear
            && p.distance(self.robot_goal) >= robot_clear
            && peds.iter().all(|o| {
                p.distance(o.route[0]) >= human_clear
                    && p.distance(*o.route.last().expect("route has a goal")) >= human_clear
            })
    }

    fn place(
        &self,
        rng: &mut ChaCha8Rng,
        peds: &mut Vec<Pedestrian>,
        speed: &mut impl FnMut(&mut ChaCha8Rng, Option<f64>) -> f64,
        discomfort: f64,
        mut sample: impl FnMut(&mut ChaCha8Rng) -> (Vec2, Vec2),
    ) -> Result<(), SpawnError> {
        for _ in 0..TRIES {
            let (start, goal) = sample(rng);
            if self.clear(start, peds, discomfort) && self.clear(goal, peds, discomfort) {
                let v = speed(rng, None);
                let index = peds.len();
                peds.push(Pedestrian::new(
                    index,
                    vec![start, goal],
                    self.scenario.pedestrians.radius_m,
                    v,
                    0.0,
                ));
                return Ok(());
            }
        }
        Err(SpawnError::Placement {
            scenario: self.scenario.scenario.name.clone(),
            index: peds.len(),
            tries: TRIES,
            seed: self.seed,
        })
    }

    /// CrowdNav's `generate_circle_crossing_human`: a random angle on the circle plus uniform
    /// noise; the goal is the opposite point.
    pub fn circle(
        &self,
        c: &CircleSpec,
        rng: &mut ChaCha8Rng,
        peds: &mut Vec<Pedestrian>,
        speed: &mut impl FnMut(&mut ChaCha8Rng, Option<f64>) -> f64,
    ) -> Result<(), SpawnError> {
        let center = Vec2::from(c.center);
        for _ in 0..c.count {
            self.place(rng, peds, speed, c.discomfort_m, |rng| {
                let angle = rng.random::<f64>() * std::f64::consts::TAU;
                let noise = Vec2::new(
                    (rng.random::<f64>() - 0.5) * 2.0 * c.jitter_m,
                    (rng.random::<f64>() - 0.5) * 2.0 * c.jitter_m,
                );
                let start = center + Vec2::from_angle(angle) * c.radius_m + noise;
                (start, center - (start - center))
            })?;
        }
        Ok(())
    }

    /// CrowdNav's `generate_square_crossing_human`: start on a random side of the square
    /// (x = ±U(0, w/2)), goal anywhere on the other side, y uniform across the width.
    pub fn square(
        &self,
        c: &SquareSpec,
        rng: &mut ChaCha8Rng,
        peds: &mut Vec<Pedestrian>,
        speed: &mut impl FnMut(&mut ChaCha8Rng, Option<f64>) -> f64,
    ) -> Result<(), SpawnError> {
        let center = Vec2::from(c.center);
        for _ in 0..c.count {
            self.place(rng, peds, speed, c.discomfort_m, |rng| {
                let sign = if rng.random::<f64>() > 0.5 { 1.0 } else { -1.0 };
                let start = center
                    + Vec2::new(
                        rng.random::<f64>() * c.width_m * 0.5 * sign,
                        (rng.random::<f64>() - 0.5) * c.width_m,
                    );
                let goal = center
                    + Vec2::new(
                        rng.random::<f64>() * c.width_m * 0.5 * -sign,
                        (rng.random::<f64>() - 0.5) * c.width_m,
                    );
                (start, goal)
            })?;
        }
        Ok(())
    }

    /// A crowd of `count_min..=count_max` people with uniform random starts and goals in a
    /// rectangle.
    pub fn random(
        &self,
        c: &RandomCrowdSpec,
        rng: &mut ChaCha8Rng,
        peds: &mut Vec<Pedestrian>,
        speed: &mut impl FnMut(&mut ChaCha8Rng, Option<f64>) -> f64,
    ) -> Result<(), SpawnError> {
        let n = rng.random_range(c.count_min..=c.count_max.max(c.count_min));
        let (lo, hi) = (Vec2::from(c.min), Vec2::from(c.max));
        let point =
            |rng: &mut ChaCha8Rng| Vec2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y));
        for _ in 0..n {
            self.place(rng, peds, speed, c.discomfort_m, |rng| (point(rng), point(rng)))?;
        }
        Ok(())
    }

    /// A group of `count_min..=count_max` people walking abreast, `spacing_m` apart, from
    /// `start` to `goal` at one shared speed (start and goal jittered together).
    pub fn group(
        &self,
        g: &GroupSpec,
        rng: &mut ChaCha8Rng,
        peds: &mut Vec<Pedestrian>,
        speed: &mut impl FnMut(&mut ChaCha8Rng, Option<f64>) -> f64,
    ) {
        let n = rng.random_range(g.count_min..=g.count_max.max(g.count_min));
        let start = jitter(rng, g.start, g.jitter_m);
        let goal = jitter(rng, g.goal, g.jitter_m);
        let side = (goal - start).normalized_or_zero().perp();
        let v = speed(rng, g.speed_mps);
        for k in 0..n {
            let offset = side * ((k as f64 - (n as f64 - 1.0) / 2.0) * g.spacing_m);
            let index = peds.len();
            peds.push(Pedestrian::new(
                index,
                vec![start + offset, goal + offset],
                self.scenario.pedestrians.radius_m,
                v,
                0.0,
            ));
        }
    }
}
