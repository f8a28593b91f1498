//! `socnav bench --sim`: what the simulator itself costs — the crowd step alone (ORCA and the
//! social force model, 5 / 20 / 50 people, in a square room of four walls) and the whole
//! simulated step (crowd, robot, lidar scan, oracle tracks and the map raster), measured side by
//! side in one run. Figures, not assertions.
//!
//! Each case is the default circle crossing with `n` people (as [`crate::bench`]) inside walls
//! 1 m outside its circle; the robot stands still, so the numbers are the simulator's alone.
//! Episodes restart with the next seed until `steps` steps have been timed.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use socnav_core::{Observation, VelocityCmd};
use socnav_sim::pedestrians::Neighbour;
use socnav_sim::scenario::{ObstacleSpec, PedestrianModelKind};
use socnav_sim::{Scenario, World};

use crate::bench::{circle_crossing_with, percentile};
use crate::{RunError, DEFAULT_SCENARIO_TOML};

/// One model and crowd size.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SimRow {
    /// `orca` or `sfm`.
    pub model: String,
    /// People in the scene.
    pub pedestrians: usize,
    /// Steps timed.
    pub steps: usize,
    /// The crowd step alone, median, µs.
    pub crowd_p50_us: f64,
    /// The crowd step alone, mean, µs.
    pub crowd_mean_us: f64,
    /// The whole step (crowd + robot) and an observation (lidar, tracks, raster), median, µs.
    pub step_p50_us: f64,
    /// Whole steps per second, mean.
    pub steps_per_s: f64,
}

/// The scenario of one case: `n` people of `model` in a square room.
fn case(base: &Scenario, model: PedestrianModelKind, n: usize) -> Scenario {
    let mut s = circle_crossing_with(base, n);
    s.pedestrians.model = model;
    let half = s.pedestrians.circle.as_ref().map_or(5.0, |c| c.radius_m + 1.0);
    let corners = [[-half, -half], [half, -half], [half, half], [-half, half]];
    s.obstacles = (0..4).map(|k| ObstacleSpec::Segment { a: corners[k], b: corners[(k + 1) % 4] }).collect();
    s
}

/// Times the crowd step and the whole step for each model and crowd size.
pub fn run(pedestrian_counts: &[usize], steps: usize) -> Result<Vec<SimRow>, RunError> {
    if steps == 0 {
        return Err(RunError::Arguments("--ticks must be at least 1".into()));
    }
    let base = Scenario::parse(Path::new("configs/scenarios/circle_crossing.toml"), DEFAULT_SCENARIO_TOML)?;
    let mut rows = Vec::new();
    for (model, name) in [(PedestrianModelKind::Orca, "orca"), (PedestrianModelKind::Sfm, "sfm")] {
        for &n in pedestrian_counts {
            let scenario = case(&base, model, n);
            let dt = scenario.scenario.dt_s;
            let mut obs = Box::<Observation>::default();
            let (mut crowd_us, mut step_us) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
            let mut seed = 0;
            while crowd_us.len() < steps {
                let mut world = World::new(&scenario, seed)?;
                seed += 1;
                // The crowd alone, on a copy of the world (the robot where it stands).
                let mut crowd = world.crowd.clone();
                let robot = Neighbour {
                    position: world.robot.pose.position,
                    velocity: Default::default(),
                    radius_m: 0.3,
                };
                for k in 0..scenario.max_steps().min(steps - crowd_us.len()) {
                    let t = Instant::now();
                    crowd.step(Some(robot), &world.map, k as f64 * dt, dt);
                    crowd_us.push(t.elapsed().as_secs_f64() * 1e6);
                }
                for _ in 0..scenario.max_steps() {
                    if step_us.len() >= steps {
                        break;
                    }
                    let t = Instant::now();
                    world.step(&VelocityCmd::ZERO);
                    world.observe(&mut obs);
                    step_us.push(t.elapsed().as_secs_f64() * 1e6);
                }
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let (crowd_mean, step_mean) = (mean(&crowd_us), mean(&step_us));
            crowd_us.sort_by(f64::total_cmp);
            step_us.sort_by(f64::total_cmp);
            rows.push(SimRow {
                model: name.to_owned(),
                pedestrians: n,
                steps,
                crowd_p50_us: percentile(&crowd_us, 0.5),
                crowd_mean_us: crowd_mean,
                step_p50_us: percentile(&step_us, 0.5),
                steps_per_s: 1e6 / step_mean,
            });
        }
    }
    Ok(rows)
}

/// The rows as an aligned table.
pub fn to_text(rows: &[SimRow]) -> String {
    let mut s = String::from("simulator, circle crossing in a square room of four walls, robot standing\n");
    s.push_str("model  people  steps  crowd p50 [µs]  crowd mean [µs]  step+observe p50 [µs]  steps/s\n");
    for r in rows {
        s.push_str(&format!(
            "{:<5}  {:>6}  {:>5}  {:>14.1}  {:>15.1}  {:>21.1}  {:>7.0}\n",
            r.model, r.pedestrians, r.steps, r.crowd_p50_us, r.crowd_mean_us, r.step_p50_us, r.steps_per_s
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_models_and_every_crowd_size_are_timed_in_a_walled_room() {
        let rows = run(&[3, 8], 40).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!(rows.iter().map(|r| r.model.as_str()).collect::<Vec<_>>(), ["orca", "orca", "sfm", "sfm"]);
        for r in &rows {
            assert_eq!(r.steps, 40);
            assert!(r.crowd_p50_us > 0.0 && r.step_p50_us > 0.0 && r.steps_per_s > 0.0, "{r:?}");
        }
        let base = Scenario::parse(Path::new("c.toml"), DEFAULT_SCENARIO_TOML).unwrap();
        assert_eq!(case(&base, PedestrianModelKind::Sfm, 20).obstacles.len(), 4);
        assert!(to_text(&rows).contains("sfm"));
    }
}
