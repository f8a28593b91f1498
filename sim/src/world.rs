//! The simulation state of one episode — map, robot, crowd, lidar — its time step, and the
//! [`Observation`] it hands to a pipeline each tick.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use socnav_core::{Observation, Pose2, TrackedAgent, Tracks, Vec2, VelocityCmd};

use crate::map::{MapRaster, StaticMap};
use crate::pedestrians::{Arrival, Crowd, Neighbour, Pedestrian};
use crate::robot::{BaseLimits, RobotBody};
use crate::scenario::Scenario;
pub use crate::spawn::SpawnError;
use crate::spawn::{jitter, Placer};

/// Which sensors [`World::observe_selected`] reads (the robot's state and the oracle's people
/// always).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sensors {
    /// The lidar scan.
    pub scan: bool,
    /// The ego image of the static map.
    pub image: bool,
}

impl Sensors {
    /// Every sensor.
    pub const ALL: Sensors = Sensors { scan: true, image: true };
}

/// One running episode.
#[derive(Debug)]
pub struct World {
    /// The scenario being run.
    pub scenario: Scenario,
    /// The episode's seed.
    pub seed: u64,
    /// Static obstacles.
    pub map: StaticMap,
    raster: MapRaster,
    /// The robot.
    pub robot: RobotBody,
    /// The robot's goal (after jitter).
    pub goal: Vec2,
    /// The pedestrians.
    pub crowd: Crowd,
    /// Simulated time, s (`steps · dt`, so it never drifts).
    pub time_s: f64,
    /// Steps taken.
    pub steps: u64,
    sensor_rng: ChaCha8Rng,
}

impl World {
    /// Samples the episode of `scenario` for `seed`: the same seed always gives the same world.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self, SpawnError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut sensor_rng = ChaCha8Rng::seed_from_u64(seed);
        sensor_rng.set_stream(1);

        let r = &scenario.robot;
        let replay =
            scenario.pedestrians.replay.as_ref().and_then(|spec| Some((spec, spec.tracks.0.clone()?)));
        // Replay: the recording's time at the episode's start; the robot across the scene.
        let replay_start_s =
            replay.as_ref().map(|(_, t)| t.episode_start_s(scenario.scenario.duration_s, &mut rng));
        let (start, goal) = match &replay {
            Some((spec, tracks)) if spec.robot_across => tracks.robot_route(&mut rng),
            _ => (jitter(&mut rng, r.start, r.start_jitter_m), jitter(&mut rng, r.goal, r.goal_jitter_m)),
        };
        let yaw = r.start_yaw_rad.unwrap_or_else(|| (goal - start).angle());
        let robot = RobotBody {
            pose: Pose2::new(start.x, start.y, yaw),
            body_velocity: Vec2::ZERO,
            omega_rad_s: 0.0,
            radius_m: r.radius_m,
            kinematics: r.kinematics,
            limits: BaseLimits::from(r),
        };

        let p = &scenario.pedestrians;
        let mut peds: Vec<Pedestrian> = Vec::new();
        let mut speed = |rng: &mut ChaCha8Rng, fixed: Option<f64>| {
            fixed.unwrap_or(p.preferred_speed_mps)
                + if p.speed_jitter_mps > 0.0 {
                    rng.random_range(-p.speed_jitter_mps..=p.speed_jitter_mps)
                } else {
                    0.0
                }
        };
        for a in &p.agent {
            let s = jitter(&mut rng, a.start, a.start_jitter_m);
            let g = jitter(&mut rng, a.goal, a.goal_jitter_m);
            let mut route = vec![s];
            route.extend(a.via.iter().map(|v| Vec2::from(*v)));
            route.push(g);
            let v = speed(&mut rng, a.speed_mps);
            peds.push(Pedestrian::new(peds.len(), route, p.radius_m, v, a.start_delay_s));
        }
        let placer = Placer { scenario, seed, robot_start: start, robot_goal: goal };
        if let Some(c) = &p.circle {
            placer.circle(c, &mut rng, &mut peds, &mut speed)?;
        }
        if let Some(c) = &p.square {
            placer.square(c, &mut rng, &mut peds, &mut speed)?;
        }
        if let Some(c) = &p.random {
            placer.random(c, &mut rng, &mut peds, &mut speed)?;
        }
        if let Some(g) = &p.group {
            placer.group(g, &mut rng, &mut peds, &mut speed);
        }
        if let (Some((_, tracks)), Some(start_s)) = (&replay, replay_start_s) {
            replayed_people(tracks, start_s, scenario.scenario.duration_s, p.radius_m, &mut peds);
        }

        let map = StaticMap::new(&scenario.obstacles);
        let raster = MapRaster::new(&map, scenario.map.image_resolution_m, 8.0);
        let arrival = Arrival { on_goal: p.on_goal, goal_slowdown_m: p.goal_slowdown_m };
        let crowd = Crowd::new(peds, p.model, p.orca.clone(), p.sfm.clone(), arrival)
            .with_reactive_replay(p.replay.as_ref().map_or(0.0, |r| r.reactive_within_m));
        Ok(Self {
            scenario: scenario.clone(),
            seed,
            map,
            raster,
            robot,
            goal,
            crowd,
            time_s: 0.0,
            steps: 0,
            sensor_rng,
        })
    }

    /// Advances the world by one scenario step under `cmd`.
    pub fn step(&mut self, cmd: &VelocityCmd) {
        let dt = self.scenario.scenario.dt_s;
        let visible = self.scenario.scenario.robot_visible;
        step_bodies(&mut self.crowd, &mut self.robot, &self.map, visible, self.time_s, dt, cmd);
        self.steps += 1;
        self.time_s = self.steps as f64 * dt;
    }

    /// Fills `obs` with what the robot's sensors and the oracle report now.
    pub fn observe(&mut self, obs: &mut Observation) {
        self.observe_selected(obs, Sensors::ALL);
    }

    /// [`Self::observe`], skipping the sensors `sensors` leaves out (their parts of `obs` are
    /// left as they were): a consumer that reads only the robot and the people saves the
    /// lidar's ray casting and the image's copy. The lidar's noise stream advances only with
    /// the scans taken.
    pub fn observe_selected(&mut self, obs: &mut Observation, sensors: Sensors) {
        obs.robot = self.robot.state(self.time_s, self.goal);
        if sensors.scan {
            crate::lidar::scan(
                &self.scenario.lidar,
                self.robot.pose,
                self.time_s,
                &self.map,
                &self.crowd.pedestrians,
                &mut self.sensor_rng,
                &mut obs.scan,
            );
        }
        true_people(&self.crowd.pedestrians, self.time_s, &mut obs.ground_truth_agents);
        if sensors.image {
            self.raster.window(self.robot.pose.position, self.scenario.map.image_cells, &mut obs.static_map);
            obs.static_map.time_s = self.time_s;
        }
    }

    /// The robot is within the goal tolerance.
    pub fn robot_at_goal(&self) -> bool {
        self.robot.pose.position.distance(self.goal) <= self.scenario.robot.goal_tolerance_m
    }
}

/// Every pedestrian in the scene, as exact tracks at `time_s` (the oracle's view).
pub(crate) fn true_people(pedestrians: &[Pedestrian], time_s: f64, out: &mut Tracks) {
    out.clear();
    out.time_s = time_s;
    for p in pedestrians.iter().filter(|p| p.active) {
        let agent = TrackedAgent {
            id: p.id,
            _reserved: 0,
            position: p.position,
            velocity: p.velocity,
            radius_m: p.radius_m,
            position_cov_m2: [0.0; 4],
        };
        if out.push(agent).is_err() {
            break; // validated: scenarios hold at most MAX_AGENTS pedestrians
        }
    }
}

/// One simulation step of the moving bodies: the crowd reacts to the robot where it is now
/// (when `robot_visible`), then the robot follows `cmd`. The world and its forks share it.
pub(crate) fn step_bodies(
    crowd: &mut Crowd,
    robot: &mut RobotBody,
    map: &StaticMap,
    robot_visible: bool,
    time_s: f64,
    dt_s: f64,
    cmd: &VelocityCmd,
) {
    let seen = robot_visible.then(|| Neighbour {
        position: robot.pose.position,
        velocity: robot.world_velocity(),
        radius_m: robot.radius_m,
    });
    crowd.step(seen, map, time_s, dt_s);
    robot.step(cmd, dt_s);
}

/// Everyone whose track overlaps the episode (`start_s` to `start_s + duration_s` of the
/// recording), appearing where and when their track begins.
fn replayed_people(
    tracks: &std::sync::Arc<crate::pedestrians::replay::ReplayTracks>,
    start_s: f64,
    duration_s: f64,
    radius_m: f64,
    peds: &mut Vec<Pedestrian>,
) {
    for (index, track) in tracks.tracks.iter().enumerate() {
        let (first, last) = track.span_s();
        if last <= start_s || first >= start_s + duration_s || peds.len() >= crate::scenario::MAX_REPLAYED {
            continue;
        }
        let follow = crate::pedestrians::replay::Follow { tracks: tracks.clone(), index, start_s };
        let appear_s = (first - start_s).max(0.0);
        let here = follow.position_at(appear_s);
        let speed = track.mean_speed_mps();
        let mut p = Pedestrian::new(
            peds.len(),
            vec![here, track.points[track.points.len() - 1].1],
            radius_m,
            speed,
            appear_s,
        );
        p.velocity = (follow.position_at(appear_s + 0.1) - here) / 0.1;
        p.replay = Some(follow);
        peds.push(p);
    }
}
