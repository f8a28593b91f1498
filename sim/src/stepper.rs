//! One episode advanced a step at a time by whoever drives the robot: [`crate::episode`]'s
//! loop with a pipeline, or an outside agent (the Python environment, `socnav-gym`).
//!
//! The stepper owns the [`World`] and the episode's [`Frame`]s, so whatever drives it gets the
//! same recording, the same metrics and the same collision rule (`[scoring]`) as
//! `socnav run`: one episode, one set of rules, whichever caller.

use socnav_core::{Observation, VelocityCmd};

use crate::recording::{Frame, PedestrianFrame, Recording, RecordingHeader, RobotFrame, FORMAT};
use crate::scenario::Scenario;
use crate::scoring::{closest_approach_m, contacts, CollisionCheck};
use crate::world::{SpawnError, World};

/// What the step just taken did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// The robot's centre is within the goal tolerance.
    pub at_goal: bool,
    /// The scenario's duration has run out.
    pub time_up: bool,
}

/// An episode in progress.
#[derive(Debug)]
pub struct EpisodeStepper {
    world: World,
    recording: Recording,
    max_steps: usize,
    touched: Vec<u32>,
}

/// Most frames an episode reserves room for when it starts (a 0.1 s step: 409.6 s); longer
/// episodes grow the list as they go.
const RESERVED_FRAMES_MAX: usize = 4096;

impl EpisodeStepper {
    /// Samples the episode of `scenario` for `seed` (as [`World::new`]), recorded under the
    /// name `pipeline`.
    pub fn new(scenario: &Scenario, seed: u64, pipeline: &str) -> Result<Self, SpawnError> {
        let world = World::new(scenario, seed)?;
        let header = RecordingHeader {
            format: FORMAT.into(),
            scenario: scenario.scenario.name.clone(),
            pipeline: pipeline.to_owned(),
            seed,
            dt_s: scenario.scenario.dt_s,
            duration_s: scenario.scenario.duration_s,
            robot_radius_m: world.robot.radius_m,
            robot_start: [world.robot.pose.position.x, world.robot.pose.position.y],
            goal: [world.goal.x, world.goal.y],
            goal_tolerance_m: scenario.robot.goal_tolerance_m,
            obstacles: scenario.obstacles.clone(),
            scoring: scenario.scoring,
        };
        let max_steps = scenario.max_steps();
        // Every frame the episode may record, held from the start (growing the list as it went
        // copied it about seven times over in a CrowdNav episode), up to a bound: a scenario
        // may ask for more steps than anyone could hold.
        let mut frames = Vec::with_capacity(max_steps.saturating_add(1).min(RESERVED_FRAMES_MAX));
        frames.push(frame_of(&world, &VelocityCmd::ZERO, None));
        Ok(Self { world, recording: Recording { header, frames }, max_steps, touched: Vec::new() })
    }

    /// The simulation.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Fills `obs` with what the robot's sensors and the oracle report now.
    pub fn observe(&mut self, obs: &mut Observation) {
        self.world.observe(obs);
    }

    /// [`Self::observe`] with only the sensors `sensors` names (see [`World::observe_selected`]).
    pub fn observe_selected(&mut self, obs: &mut Observation, sensors: crate::world::Sensors) {
        self.world.observe_selected(obs, sensors);
    }

    /// Steps taken so far.
    pub fn steps(&self) -> usize {
        self.recording.frames.len() - 1
    }

    /// Steps the scenario's duration allows.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Advances the world one step under `cmd`, recording the frame (with the tick's `fault`,
    /// if there was one).
    pub fn step(&mut self, cmd: &VelocityCmd, fault: Option<String>) -> StepReport {
        self.world.step(cmd);
        self.recording.frames.push(frame_of(&self.world, cmd, fault));
        StepReport { at_goal: self.world.robot_at_goal(), time_up: self.steps() >= self.max_steps }
    }

    /// Attaches what the pipeline's stages produced at the last frame's time to that frame.
    pub fn attach_stages(&mut self, stages: crate::stage_frame::StageFrame) {
        if let Some(last) = self.recording.frames.last_mut() {
            last.stages = Some(Box::new(stages));
        }
    }

    /// Whether the step that ended at the last frame touched a person or a wall, by the
    /// scenario's `[scoring] collision` rule (never at the start).
    pub fn in_contact(&mut self) -> bool {
        let n = self.recording.frames.len();
        let (last, previous) =
            (&self.recording.frames[n - 1], n.checked_sub(2).map(|k| &self.recording.frames[k]));
        let wall = contacts(
            self.recording.header.scoring.collision,
            &self.world.map,
            self.world.robot.radius_m,
            previous,
            last,
            &mut self.touched,
        );
        wall || !self.touched.is_empty()
    }

    /// The smallest edge-to-edge gap between the robot and a person over the last step (by
    /// the scenario's collision rule: at its end, or over the whole step when swept); `None`
    /// with nobody in the scene. Negative while they overlap.
    pub fn min_gap_last_step_m(&self) -> Option<f64> {
        let n = self.recording.frames.len();
        let last = &self.recording.frames[n - 1];
        let previous = match self.recording.header.scoring.collision {
            CollisionCheck::Swept => n.checked_sub(2).map(|k| &self.recording.frames[k]),
            CollisionCheck::EndOfStep => None,
        };
        let r = self.world.robot.radius_m;
        let p1 = socnav_core::Vec2::new(last.robot.x, last.robot.y);
        last.pedestrians
            .iter()
            .map(|ped| {
                let q1 = socnav_core::Vec2::new(ped.x, ped.y);
                let before =
                    previous.and_then(|f| f.pedestrians.iter().find(|o| o.id == ped.id).map(|o| (f, o)));
                let centres = match before {
                    Some((f, o)) => closest_approach_m(
                        socnav_core::Vec2::new(f.robot.x, f.robot.y),
                        p1,
                        socnav_core::Vec2::new(o.x, o.y),
                        q1,
                    ),
                    None => p1.distance(q1),
                };
                centres - r - ped.radius_m
            })
            .reduce(f64::min)
    }

    /// The frames so far, the start included.
    pub fn frames(&self) -> &[Frame] {
        &self.recording.frames
    }

    /// The episode so far, as a [`Recording`] (borrowed: metrics and pictures read it in place).
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// The episode as a [`Recording`].
    pub fn into_recording(self) -> Recording {
        self.recording
    }
}

fn frame_of(world: &World, cmd: &VelocityCmd, fault: Option<String>) -> Frame {
    let r = &world.robot;
    let v = r.world_velocity();
    Frame {
        t_s: world.time_s,
        robot: RobotFrame {
            x: r.pose.position.x,
            y: r.pose.position.y,
            theta: r.pose.theta_rad,
            vx: v.x,
            vy: v.y,
            omega: r.omega_rad_s,
        },
        cmd: [cmd.vx_mps, cmd.vy_mps, cmd.omega_rad_s],
        pedestrians: world
            .crowd
            .pedestrians
            .iter()
            .filter(|p| p.active)
            .map(|p| PedestrianFrame {
                id: p.id,
                x: p.position.x,
                y: p.position.y,
                vx: p.velocity.x,
                vy: p.velocity.y,
                radius_m: p.radius_m,
                sees_robot: world.crowd.sees_robot(p, r.pose.position, world.scenario.scenario.robot_visible),
            })
            .collect(),
        fault,
        stages: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(scoring: &str) -> Scenario {
        let text = format!(
            "[scenario]\nname = \"t\"\nduration_s = 2.0\ndt_s = 0.1\n\n[robot]\nstart = [0.0, 0.0]\ngoal = [8.0, 0.0]\n\
             max_accel_mps2 = 100.0\n\n[pedestrians]\nmodel = \"sfm\"\n\n[[pedestrians.agent]]\nstart = [1.5, 0.0]\ngoal = [1.5, 0.0]\n\n{scoring}"
        );
        Scenario::parse(std::path::Path::new("t.toml"), &text).unwrap()
    }

    #[test]
    fn steps_record_frames_and_report_contact_and_time() {
        let s = scenario("");
        let mut stepper = EpisodeStepper::new(&s, 3, "agent").unwrap();
        assert_eq!((stepper.steps(), stepper.max_steps()), (0, 20));
        let gap0 = stepper.min_gap_last_step_m().unwrap();
        assert!(gap0 > 0.5, "{gap0}");
        let mut touched_at = None;
        let mut last = None;
        for k in 1..=20 {
            let report = stepper.step(&VelocityCmd::unicycle(1.0, 0.0), None);
            if stepper.in_contact() && touched_at.is_none() {
                touched_at = Some(k);
                assert!(stepper.min_gap_last_step_m().unwrap() < 0.0);
            }
            assert_eq!(report.time_up, k == 20);
            last = Some(report);
        }
        assert!(touched_at.is_some(), "driving into a standing person touches them");
        assert!(!last.unwrap().at_goal);
        let rec = stepper.into_recording();
        assert_eq!(rec.frames.len(), 21);
        assert_eq!(rec.header.pipeline, "agent");
    }

    #[test]
    fn a_swept_gap_sees_a_graze_in_the_middle_of_a_step() {
        // One long step carries the robot through the person: the end positions are clear,
        // the swept gap is not.
        let text = "[scenario]\nname = \"t\"\nduration_s = 2.0\ndt_s = 1.0\n\n[robot]\nstart = [0.0, 0.0]\ngoal = [8.0, 0.0]\n\
                    max_speed_mps = 3.0\nmax_accel_mps2 = 100.0\n\n[pedestrians]\nmodel = \"sfm\"\n\n[[pedestrians.agent]]\nstart = [1.5, 0.0]\ngoal = [1.5, 0.0]\n\n\
                    [scoring]\ncollision = \"swept\"\n";
        let s = Scenario::parse(std::path::Path::new("t.toml"), text).unwrap();
        let mut stepper = EpisodeStepper::new(&s, 3, "agent").unwrap();
        stepper.step(&VelocityCmd::unicycle(3.0, 0.0), None);
        assert!(stepper.min_gap_last_step_m().unwrap() < 0.0);
        assert!(stepper.in_contact());
    }
}
