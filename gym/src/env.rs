//! [`GymEnv`]: one environment — a scenario, the agent's actions and, with a pipeline, the
//! stages around the agent.
//!
//! One environment step is one simulation step without a pipeline, and one pipeline tick
//! (`round(period / dt)` simulation steps, as in `socnav run`) with one. Each step:
//! 1. the action is clipped into the action box (a non-finite value is an error);
//! 2. it becomes the base's command — directly, or through the pipeline's kinematic planner
//!    tracking the agent's plan;
//! 3. the world advances under that command, the reward is summed over its simulation steps,
//!    and the episode ends at the goal (`terminated`), at a collision when
//!    `terminate_on_collision` (`terminated`), or when time runs out (`truncated`);
//! 4. otherwise the next observation is made: the sensors, then the pipeline's stages before
//!    the agent.
//!
//! A stage fault stops the robot for that step and is recorded, as in `socnav run`.

use socnav_core::executor::{run_stage_timed, Pipeline, Slots, StageTiming};
use socnav_core::{Board, Observation, PipelineConfig, StageFault, VelocityCmd};
use socnav_sim::metrics::SocialMetrics;
use socnav_sim::world::Sensors;
use socnav_sim::{EpisodeStepper, Recording, Scenario};

use crate::action::{subgoal_plan, velocity_command, ActionSpace};
use crate::error::GymError;
use crate::observation::{Layout, ObservationData, Observer, Sources};
use crate::reward::{reward, StepEvents};
use crate::spec::{AgentRole, EnvSpec, ObservationKind};

/// What one environment step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepResult {
    /// The reward, summed over the step's simulation steps.
    pub reward: f64,
    /// The episode ended at the goal or at a collision.
    pub terminated: bool,
    /// The episode ran out of time.
    pub truncated: bool,
    /// The robot touched a person or a wall during the step.
    pub collided: bool,
    /// The robot reached its goal.
    pub at_goal: bool,
    /// The stage fault that stopped the robot, if any.
    pub fault: Option<String>,
}

/// One environment.
pub struct GymEnv {
    spec: EnvSpec,
    scenario: Scenario,
    pipeline: Option<Pipeline>,
    slots: Box<Slots>,
    timings: [StageTiming; 4],
    steps_per_action: usize,
    action_space: ActionSpace,
    observer: Observer,
    episode: Option<Episode>,
    obs: Box<Observation>,
    data: ObservationData,
}

struct Episode {
    stepper: EpisodeStepper,
    /// A stage panicked in `reset`: its state is unknown, so the robot stays stopped (and the
    /// fault recorded) every step of this episode, as the executor does.
    reset_fault: Option<StageFault>,
    /// The fault of the stages run for the current observation, if any.
    pending_fault: Option<StageFault>,
    done: bool,
}

impl GymEnv {
    /// Loads the scenario (and the pipeline, with its stages built from the built-in plugins
    /// and `library = "…"` stages) and checks the options.
    pub fn new(spec: EnvSpec) -> Result<Self, GymError> {
        spec.check()?;
        let scenario = Scenario::load(&spec.scenario)?;
        if spec.observation == ObservationKind::Image && scenario.map.image_cells == 0 {
            return Err(GymError::Combination(format!(
                "observation \"image\" needs a map image, and {} gives the robot none ([map] \
                 image_cells = 0); use another observation or set image_cells",
                spec.scenario.display()
            )));
        }
        let (pipeline, steps_per_action) = match &spec.pipeline {
            Some(path) => {
                let cfg = PipelineConfig::load(path)?;
                let pipeline = Pipeline::build(&cfg, &socnav_builtins::builtin_registry())?;
                let every = socnav_sim::episode::steps_per_tick(pipeline.info.rate_hz, &scenario)?;
                (Some(pipeline), every)
            }
            None => (None, 1),
        };
        let action_space = ActionSpace::of(spec.agent, &scenario.robot);
        let observer = Observer::new(
            spec.observation,
            spec.max_people,
            scenario.map.image_cells,
            scenario.lidar.beams,
            spec.agent == AgentRole::Kinematic,
        );
        Ok(Self {
            spec,
            scenario,
            pipeline,
            slots: Box::default(),
            timings: [StageTiming::default(); 4],
            steps_per_action,
            action_space,
            observer,
            episode: None,
            obs: Box::default(),
            data: ObservationData::default(),
        })
    }

    /// The environment's description.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The action box.
    pub fn action_space(&self) -> &ActionSpace {
        &self.action_space
    }

    /// The observation's parts.
    pub fn layout(&self) -> &Layout {
        self.observer.layout()
    }

    /// Simulated time of one environment step, s.
    pub fn step_s(&self) -> f64 {
        self.steps_per_action as f64 * self.scenario.scenario.dt_s
    }

    /// Environment steps the scenario's duration allows.
    pub fn max_episode_steps(&self) -> usize {
        self.scenario.max_steps().div_ceil(self.steps_per_action)
    }

    /// Starts the episode of `seed` (the same seed, the same episode) and makes its first
    /// observation.
    pub fn reset(&mut self, seed: u64) -> Result<&ObservationData, GymError> {
        let name = self
            .pipeline
            .as_ref()
            .map_or("agent".to_owned(), |p| format!("{} (agent: {:?})", p.info.name, self.spec.agent));
        let stepper = EpisodeStepper::new(&self.scenario, seed, &name)?;
        let reset_fault = self.pipeline.as_mut().and_then(Pipeline::reset);
        *self.slots = Slots::default();
        self.timings = [StageTiming::default(); 4];
        self.episode = Some(Episode { stepper, reset_fault, pending_fault: None, done: false });
        self.observe();
        Ok(&self.data)
    }

    /// The latest observation.
    pub fn observation(&self) -> &ObservationData {
        &self.data
    }

    /// Applies `action` for one environment step.
    pub fn step(&mut self, action: &[f64]) -> Result<StepResult, GymError> {
        let action = self.action_space.clip(action)?;
        let episode = self.episode.as_mut().ok_or(GymError::State("step before reset: call reset first"))?;
        if episode.done {
            return Err(GymError::State("the episode has ended: call reset"));
        }
        let kinematics = self.scenario.robot.kinematics;
        let mut fault = episode.pending_fault.take();
        let cmd = match (self.spec.agent, &mut self.pipeline) {
            (AgentRole::Social, Some(p)) if fault.is_none() => {
                let Slots { perceived, forecast, plan, cmd } = &mut *self.slots;
                subgoal_plan(&self.obs.robot, action, plan);
                let board =
                    Board::new(&self.obs).with_perceived(perceived).with_forecast(forecast).with_plan(plan);
                match run_stage_timed(&mut *p.kinematic, &mut self.timings, &board, cmd) {
                    Ok(()) => *cmd,
                    Err(f) => {
                        fault = Some(f);
                        VelocityCmd::ZERO
                    }
                }
            }
            _ if fault.is_some() => VelocityCmd::ZERO,
            _ => velocity_command(kinematics, action),
        };
        let mut result = StepResult { fault: fault.as_ref().map(|f| f.to_string()), ..StepResult::default() };
        let dt_s = self.scenario.scenario.dt_s;
        let terminate_on_collision = self.spec.terminate_on_collision;
        let stepper = &mut episode.stepper;
        let mut frame_fault = result.fault.clone();
        for _ in 0..self.steps_per_action {
            let before_m = stepper.world().robot.pose.position.distance(stepper.world().goal);
            let report = stepper.step(&cmd, frame_fault.take());
            let collided = stepper.in_contact();
            let events = StepEvents {
                collided,
                at_goal: report.at_goal,
                time_up: report.time_up,
                min_gap_m: stepper.min_gap_last_step_m(),
                progress_m: before_m - stepper.world().robot.pose.position.distance(stepper.world().goal),
                dt_s,
            };
            result.reward += reward(self.spec.reward, &events);
            result.collided |= collided;
            result.at_goal |= report.at_goal;
            result.terminated = report.at_goal || (collided && terminate_on_collision);
            result.truncated = report.time_up && !result.terminated;
            if result.terminated || result.truncated {
                break;
            }
        }
        episode.done = result.terminated || result.truncated;
        self.observe();
        Ok(result)
    }

    /// The episode so far as a recording (`None` before the first reset).
    pub fn recording(&self) -> Option<&Recording> {
        self.episode.as_ref().map(|e| e.stepper.recording())
    }

    /// Every metric of the episode so far, as `socnav eval` computes it.
    pub fn metrics(&self) -> Option<SocialMetrics> {
        self.recording().map(SocialMetrics::compute)
    }

    /// The episode has ended.
    pub fn done(&self) -> bool {
        self.episode.as_ref().is_some_and(|e| e.done)
    }

    /// The current frame as a `side_px` square RGB picture.
    pub fn render_rgb(&self, side_px: u32) -> Result<Vec<u8>, GymError> {
        let episode =
            self.episode.as_ref().ok_or(GymError::State("render before reset: call reset first"))?;
        let rec = episode.stepper.recording();
        Ok(socnav_sim::replay::frame_rgb(rec, rec.frames.len() - 1, side_px)?)
    }

    /// Reads the sensors, runs the stages before the agent and fills the observation.
    fn observe(&mut self) {
        let Some(episode) = self.episode.as_mut() else { return };
        // A pipeline's stages may read every sensor; the agent alone, only what it observes.
        let sensors = match self.pipeline {
            Some(_) => Sensors::ALL,
            None => Sensors {
                scan: self.spec.observation == ObservationKind::Scan,
                image: self.spec.observation == ObservationKind::Image,
            },
        };
        episode.stepper.observe_selected(&mut self.obs, sensors);
        let obs = &*self.obs;
        let slots = &mut *self.slots;
        if let Some(p) = &mut self.pipeline {
            episode.pending_fault = match &episode.reset_fault {
                Some(fault) => Some(fault.clone()),
                None => {
                    front_stages(p, self.spec.agent, &mut self.timings, obs, &episode.stepper, slots).err()
                }
            };
        }
        let (people, image) = match self.pipeline {
            Some(_) => (&slots.perceived.tracks, &slots.perceived.image),
            None => (&obs.ground_truth_agents, &obs.static_map),
        };
        let plan = (self.spec.agent == AgentRole::Kinematic).then_some(&slots.plan);
        let image = if self.spec.observation == ObservationKind::Image { image } else { &obs.static_map };
        let src = Sources {
            robot: &obs.robot,
            v_pref_mps: self.scenario.robot.max_speed_mps,
            people,
            image,
            scan: &obs.scan,
            plan,
        };
        self.observer.fill(&src, &mut self.data);
    }
}

/// The pipeline's stages before the agent: perception and forecaster, and the social planner
/// when the agent is the kinematic planner.
fn front_stages(
    p: &mut Pipeline,
    agent: AgentRole,
    timings: &mut [StageTiming; 4],
    obs: &Observation,
    stepper: &EpisodeStepper,
    slots: &mut Slots,
) -> Result<(), StageFault> {
    let Slots { perceived, forecast, plan, .. } = slots;
    let board = Board::new(obs);
    run_stage_timed(&mut *p.perception, timings, &board, perceived)?;
    let board = board.with_perceived(perceived);
    run_stage_timed(&mut *p.forecaster, timings, &board, forecast)?;
    if agent == AgentRole::Kinematic {
        let board = board.with_forecast(forecast).with_simulation(Some(stepper.world()));
        run_stage_timed(&mut *p.social, timings, &board, plan)?;
    }
    Ok(())
}
