//! The in-process executor: builds a pipeline from its config and runs it tick by tick in the
//! fixed order perception → forecaster → social → kinematic.
//!
//! The executor owns every stage output (the [`Slots`]), times each stage (unless
//! [`Executor::set_stage_timing`] turns that off), and contains
//! faults: a stage error, a panic, or an invalid output (a NaN, a count past its capacity, a
//! zero time step: [`CheckMessage`]) yields a zero-velocity command and a [`StageFault`] in
//! the [`TickReport`] — never a crash. A tick allocates nothing unless
//! a fault has to be described.

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::config::{ConfigError, PipelineConfig, PipelineInfo};
use crate::kind::{self, Board, Kind, StageOf};
use crate::messages::{CheckMessage, Forecast, LocalPlan, Observation, Perceived, VelocityCmd};
pub use crate::panic_log::panic_message;
use crate::privileged::Simulation;
use crate::registry::Registry;
use crate::stage::{StageError, StageKind};

mod timing;
use timing::timed;
pub use timing::StageTiming;

/// The four built stages of one pipeline.
pub struct Pipeline {
    /// Name and rate.
    pub info: PipelineInfo,
    /// Perception stage.
    pub perception: Box<dyn StageOf<kind::Perception>>,
    /// Forecaster stage.
    pub forecaster: Box<dyn StageOf<kind::Forecaster>>,
    /// Social planner stage.
    pub social: Box<dyn StageOf<kind::Social>>,
    /// Kinematic planner stage.
    pub kinematic: Box<dyn StageOf<kind::Kinematic>>,
}

impl Pipeline {
    /// Builds every stage through the registry; the first configuration error is returned.
    pub fn build(cfg: &PipelineConfig, registry: &Registry) -> Result<Self, ConfigError> {
        Ok(Self {
            info: cfg.info(),
            perception: registry.build(&cfg.perception)?,
            forecaster: registry.build(&cfg.forecaster)?,
            social: registry.build(&cfg.social)?,
            kinematic: registry.build(&cfg.kinematic)?,
        })
    }

    /// Resets every stage for a new episode, containing panics: the first stage that
    /// panicked, if any (its state is then unknown).
    pub fn reset(&mut self) -> Option<StageFault> {
        let faults = [
            reset_stage(&mut *self.perception),
            reset_stage(&mut *self.forecaster),
            reset_stage(&mut *self.social),
            reset_stage(&mut *self.kinematic),
        ];
        faults.into_iter().flatten().next()
    }
}

/// Executor-owned outputs of each stage, reused every tick.
#[derive(Clone, Debug, Default)]
pub struct Slots {
    /// Perception output.
    pub perceived: Perceived,
    /// Forecaster output.
    pub forecast: Forecast,
    /// Social planner output.
    pub plan: LocalPlan,
    /// Kinematic planner output.
    pub cmd: VelocityCmd,
}

/// What went wrong in a stage.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultKind {
    /// The stage returned an error.
    Error(StageError),
    /// The stage panicked; the panic message.
    Panic(String),
    /// The stage's output was invalid: a NaN, a count past its capacity, a value out of
    /// range ([`crate::messages::MessageFault`]'s description).
    InvalidOutput(String),
    /// The stage was handed an invalid observation (the same description).
    InvalidInput(String),
    /// No command arrived within the watchdog time, ms; the stage is the first one (in
    /// pipeline order) that had not answered the tick.
    Watchdog(u64),
}

/// A fault in one stage during one tick.
#[derive(Clone, Debug, PartialEq)]
pub struct StageFault {
    /// Which stage.
    pub stage: StageKind,
    /// What happened.
    pub kind: FaultKind,
}

impl std::fmt::Display for StageFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.kind {
            FaultKind::Error(e) => write!(f, "{} stage failed: {e}", self.stage),
            FaultKind::Panic(m) => write!(f, "{} stage panicked: {m}", self.stage),
            FaultKind::InvalidOutput(what) => write!(f, "{} stage produced {what}", self.stage),
            FaultKind::InvalidInput(what) => write!(f, "{} stage was given {what}", self.stage),
            FaultKind::Watchdog(ms) => {
                write!(
                    f,
                    "no velocity command within {ms} ms (watchdog): the {} stage has not answered this tick; zero velocity sent",
                    self.stage
                )
            }
        }
    }
}

impl std::error::Error for StageFault {}

/// The outcome of one tick: the command to send, and the fault if one stopped the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct TickReport {
    /// The command for the base (zero when `fault` is set).
    pub cmd: VelocityCmd,
    /// The fault that forced a stop, if any.
    pub fault: Option<StageFault>,
}

/// Runs one [`Pipeline`] tick by tick.
pub struct Executor {
    pipeline: Pipeline,
    slots: Box<Slots>,
    timings: [StageTiming; 4],
    /// A stage whose `reset` failed: its state is unknown, so every tick of this episode
    /// reports the fault and stops the robot until a later reset succeeds.
    reset_fault: Option<StageFault>,
    /// Whether a stage reads the laser scan ([`Registry::reads_scan`]; true when unknown).
    reads_scan: bool,
    /// Whether each stage call is timed into `timings` ([`Self::set_stage_timing`]).
    time_stages: bool,
}

impl Executor {
    /// Wraps a built pipeline.
    pub fn new(pipeline: Pipeline) -> Self {
        Self {
            pipeline,
            slots: Box::default(),
            timings: [StageTiming::default(); 4],
            reset_fault: None,
            reads_scan: true,
            time_stages: true,
        }
    }

    /// Builds the pipeline from its config and wraps it.
    pub fn from_config(cfg: &PipelineConfig, registry: &Registry) -> Result<Self, ConfigError> {
        let mut executor = Self::new(Pipeline::build(cfg, registry)?);
        executor.reads_scan = registry.reads_scan(cfg);
        Ok(executor)
    }

    /// The pipeline's name and rate.
    pub fn info(&self) -> &PipelineInfo {
        &self.pipeline.info
    }

    /// Starts a new episode: resets every stage, the outputs and the timings. A stage that
    /// panics in `reset` is contained like a panic in a tick: the first such fault is kept and
    /// every tick reports it (zero velocity) until a later reset succeeds.
    pub fn reset(&mut self) {
        self.reset_fault = self.pipeline.reset();
        *self.slots = Slots::default();
        self.timings = [StageTiming::default(); 4];
    }

    /// The latest stage outputs.
    pub fn slots(&self) -> &Slots {
        &self.slots
    }

    /// Timing statistics per stage, in [`StageKind::ALL`] order.
    pub fn timings(&self) -> &[StageTiming; 4] {
        &self.timings
    }

    /// Whether each stage call is timed (the default). Off, no clock is read around a stage
    /// and [`Self::timings`] stays at zero, calls included: for batch evaluation, which reads
    /// no timing, where two clock reads per stage were about 6 % of a CrowdNav episode. What
    /// the stages compute is the same either way.
    pub fn set_stage_timing(&mut self, on: bool) {
        self.time_stages = on;
    }

    /// Runs perception → forecaster → social → kinematic on one observation.
    pub fn tick(&mut self, obs: &Observation) -> TickReport {
        self.tick_with(obs, None)
    }

    /// [`Self::tick`], handing the social planner privileged access to the running
    /// `simulation` when there is one (see [`crate::privileged`]).
    pub fn tick_with(&mut self, obs: &Observation, simulation: Option<&dyn Simulation>) -> TickReport {
        if let Some(fault) = &self.reset_fault {
            self.slots.cmd = VelocityCmd::ZERO;
            return TickReport { cmd: VelocityCmd::ZERO, fault: Some(fault.clone()) };
        }
        match self.run_stages(obs, simulation) {
            Ok(()) => TickReport { cmd: self.slots.cmd, fault: None },
            Err(fault) => {
                self.slots.cmd = VelocityCmd::ZERO;
                TickReport { cmd: VelocityCmd::ZERO, fault: Some(fault) }
            }
        }
    }

    fn run_stages(
        &mut self,
        obs: &Observation,
        simulation: Option<&dyn Simulation>,
    ) -> Result<(), StageFault> {
        let Self { pipeline, slots, timings, time_stages, .. } = self;
        let Slots { perceived, forecast, plan, cmd } = &mut **slots;
        let on = *time_stages;
        let board = Board::new(obs);
        run_stage_in(&mut *pipeline.perception, timings, on, &board, perceived)?;
        let board = board.with_perceived(perceived);
        run_stage_in(&mut *pipeline.forecaster, timings, on, &board, forecast)?;
        let board = board.with_forecast(forecast);
        run_stage_in(&mut *pipeline.social, timings, on, &board.with_simulation(simulation), plan)?;
        run_stage_in(&mut *pipeline.kinematic, timings, on, &board.with_plan(plan), cmd)
    }
}

/// [`run_stage`], timed into its kind's slot of `timings` ([`StageKind::index`]).
pub fn run_stage_timed<K: Kind>(
    stage: &mut dyn StageOf<K>,
    timings: &mut [StageTiming; 4],
    board: &Board<'_>,
    out: &mut K::Output,
) -> Result<(), StageFault> {
    run_stage(stage, &mut timings[K::KIND.index()], board, out)
}

/// Runs one stage as the executor does: refuses a board its kind must not run on (an invalid
/// observation), clears the output, times the call, contains panics and checks the output.
/// Multi-process stage nodes and the gym use this runner, so that a stage behaves the same in
/// or out of process.
pub fn run_stage<K: Kind>(
    stage: &mut dyn StageOf<K>,
    timing: &mut StageTiming,
    board: &Board<'_>,
    out: &mut K::Output,
) -> Result<(), StageFault> {
    run_stage_maybe_timed(stage, Some(timing), board, out)
}

/// [`run_stage`], timed into its kind's slot of `timings` when `on`.
fn run_stage_in<K: Kind>(
    stage: &mut dyn StageOf<K>,
    timings: &mut [StageTiming; 4],
    on: bool,
    board: &Board<'_>,
    out: &mut K::Output,
) -> Result<(), StageFault> {
    run_stage_maybe_timed(stage, on.then(|| &mut timings[K::KIND.index()]), board, out)
}

/// [`run_stage`], timed only when given a `timing` to record into.
fn run_stage_maybe_timed<K: Kind>(
    stage: &mut dyn StageOf<K>,
    timing: Option<&mut StageTiming>,
    board: &Board<'_>,
    out: &mut K::Output,
) -> Result<(), StageFault> {
    if let Some(fault) = K::refuse(board) {
        return Err(StageFault { stage: K::KIND, kind: FaultKind::InvalidInput(fault.to_string()) });
    }
    K::clear(out);
    timed(timing, K::KIND, || stage.step(board, out))?;
    check(K::KIND, out)
}

/// What drives the robot: the in-process [`Executor`], or a client of stages running in other
/// processes. The episode loop cannot tell them apart.
pub trait Controller {
    /// The pipeline's name and rate.
    fn info(&self) -> &PipelineInfo;
    /// Starts an episode.
    fn reset(&mut self);
    /// One tick: the command for this observation, and the fault if the robot had to stop.
    fn tick(&mut self, obs: &Observation) -> TickReport;
    /// One tick inside the simulator, which stages may use through privileged access. A
    /// controller whose stages run elsewhere cannot pass it on and ticks as [`Self::tick`].
    fn tick_in_simulation(&mut self, obs: &Observation, _simulation: &dyn Simulation) -> TickReport {
        self.tick(obs)
    }
    /// Per-stage timing so far, in `StageKind::ALL` order (zeros when not measured here).
    fn timings(&self) -> [StageTiming; 4] {
        [StageTiming::default(); 4]
    }
    /// Whether a stage reads the observation's laser scan: a simulator skips the ray casting
    /// (and records no scan) where none does. True unless known otherwise.
    fn reads_scan(&self) -> bool {
        true
    }
    /// Hands the last tick's forecast and plan to `read`, borrowed where they lie, when this
    /// controller can see them, and says whether it did. Called only by a recording episode,
    /// so a tick that is not recorded reads nothing (and none copies the two messages, about
    /// 50 kB, to hand them on).
    fn read_outputs(&self, _read: &mut dyn FnMut(&Forecast, &LocalPlan)) -> bool {
        false
    }
}

impl Controller for Executor {
    fn info(&self) -> &PipelineInfo {
        &self.pipeline.info
    }
    fn reset(&mut self) {
        Executor::reset(self)
    }
    fn tick(&mut self, obs: &Observation) -> TickReport {
        Executor::tick(self, obs)
    }
    fn tick_in_simulation(&mut self, obs: &Observation, simulation: &dyn Simulation) -> TickReport {
        Executor::tick_with(self, obs, Some(simulation))
    }
    fn timings(&self) -> [StageTiming; 4] {
        self.timings
    }
    fn reads_scan(&self) -> bool {
        self.reads_scan
    }
    fn read_outputs(&self, read: &mut dyn FnMut(&Forecast, &LocalPlan)) -> bool {
        read(&self.slots.forecast, &self.slots.plan);
        true
    }
}

/// Runs a stage's `reset`, turning a panic into a fault that names the reset.
pub fn reset_stage<K: Kind>(stage: &mut dyn StageOf<K>) -> Option<StageFault> {
    catch_unwind(AssertUnwindSafe(|| stage.reset())).err().map(|payload| StageFault {
        stage: K::KIND,
        kind: FaultKind::Panic(format!("in reset: {}", panic_message(&payload))),
    })
}

fn check(stage: StageKind, output: &impl CheckMessage) -> Result<(), StageFault> {
    output.check().map_err(|fault| StageFault { stage, kind: FaultKind::InvalidOutput(fault.to_string()) })
}

#[cfg(test)]
mod tests;
