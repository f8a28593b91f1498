//! The stage kinds described once, so the glue around them is written once.
//!
//! Plugin authors implement one of the four named traits in [`crate::stage`]. Everything that
//! moves data between stages — the executor, the registry, the plugin ABI's shims, the
//! plugin-host adapter and the transport's stage nodes — works on any kind `K` through two
//! traits defined here:
//! - [`Kind`]: what a kind produces ([`Kind::Output`], the slot the executor owns), how the slot is
//!   cleared before a call, and what the kind refuses to run on. One marker type per kind:
//!   [`Perception`], [`Forecaster`], [`Social`], [`Kinematic`] (sealed).
//! - [`StageOf<K>`]: a stage of kind `K` seen uniformly: `reset`, and `step` from the
//!   [`Board`] — the observation and every output computed so far this tick. Each named trait
//!   has a blanket implementation of it (in [`crate::stage`]) that gathers its input struct from
//!   the board; a plugin library's stage implements it directly from the board.
//!
//! Adding an input field (say `scan` to [`SocialInput`](crate::SocialInput)) is therefore an
//! edit of `stage.rs` alone: the field and the line that gathers it from the board. The plugin
//! ABI passes the board itself ([`crate::abi::BoardRefs`]), so the field does not change it.

use std::sync::OnceLock;

use crate::messages::{CheckMessage, Forecast, LocalPlan, MessageFault, Observation, Perceived, VelocityCmd};
use crate::privileged::Simulation;
use crate::stage_error::StageError;

/// Which of the four stages a plugin implements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StageKind {
    /// Sensors → tracks and local image.
    Perception,
    /// Tracks → predicted paths.
    Forecaster,
    /// Tracks, forecasts, image → a timed local plan.
    Social,
    /// Local plan → velocity command.
    Kinematic,
}

impl StageKind {
    /// All kinds in execution order.
    pub const ALL: [StageKind; 4] =
        [StageKind::Perception, StageKind::Forecaster, StageKind::Social, StageKind::Kinematic];

    /// Position in [`Self::ALL`] (execution order): the slot of this kind in every per-stage
    /// array, such as the executor's timings.
    pub const fn index(self) -> usize {
        match self {
            StageKind::Perception => 0,
            StageKind::Forecaster => 1,
            StageKind::Social => 2,
            StageKind::Kinematic => 3,
        }
    }

    /// The TOML table name of this stage in a pipeline file.
    pub fn table_name(self) -> &'static str {
        match self {
            StageKind::Perception => "perception",
            StageKind::Forecaster => "forecaster",
            StageKind::Social => "social",
            StageKind::Kinematic => "kinematic",
        }
    }
}

impl std::fmt::Display for StageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.table_name())
    }
}

/// What a tick has produced so far, for the stage whose turn it is: the observation and the
/// outputs of the stages before it. An output not computed yet (or not handed over, as
/// across a process boundary for a stage that does not need it) is `None`, and its accessor
/// reads as an empty message.
#[derive(Clone, Copy)]
pub struct Board<'a> {
    /// The observation of this tick.
    pub observation: &'a Observation,
    /// Perception's output.
    pub perceived: Option<&'a Perceived>,
    /// The forecaster's output.
    pub forecast: Option<&'a Forecast>,
    /// The social planner's output.
    pub plan: Option<&'a LocalPlan>,
    /// Privileged access to the running simulation: `Some` only when the episode runs
    /// in-process in the simulator (see [`crate::privileged`]).
    pub simulation: Option<&'a dyn Simulation>,
}

impl<'a> Board<'a> {
    /// A board holding only the observation (what perception sees).
    pub fn new(observation: &'a Observation) -> Self {
        Self { observation, perceived: None, forecast: None, plan: None, simulation: None }
    }

    /// The same board with perception's output.
    pub fn with_perceived(self, perceived: &'a Perceived) -> Self {
        Self { perceived: Some(perceived), ..self }
    }

    /// The same board with the forecaster's output.
    pub fn with_forecast(self, forecast: &'a Forecast) -> Self {
        Self { forecast: Some(forecast), ..self }
    }

    /// The same board with the social planner's output.
    pub fn with_plan(self, plan: &'a LocalPlan) -> Self {
        Self { plan: Some(plan), ..self }
    }

    /// The same board with privileged access to `simulation`, when there is one.
    pub fn with_simulation(self, simulation: Option<&'a dyn Simulation>) -> Self {
        Self { simulation, ..self }
    }

    /// Perception's output (empty when absent).
    pub fn perceived(&self) -> &'a Perceived {
        self.perceived.unwrap_or(&empty().perceived)
    }

    /// The forecaster's output (empty when absent).
    pub fn forecast(&self) -> &'a Forecast {
        self.forecast.unwrap_or(&empty().forecast)
    }

    /// The social planner's output (empty when absent).
    pub fn plan(&self) -> &'a LocalPlan {
        self.plan.unwrap_or(&empty().plan)
    }
}

impl std::fmt::Debug for Board<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Board")
            .field("robot", &self.observation.robot)
            .field("perceived", &self.perceived.is_some())
            .field("forecast", &self.forecast.is_some())
            .field("plan", &self.plan.is_some())
            .field("simulation", &self.simulation.is_some())
            .finish()
    }
}

/// The messages an absent board entry reads as (made once per process, on first use).
struct Empty {
    perceived: Perceived,
    forecast: Forecast,
    plan: LocalPlan,
}

fn empty() -> &'static Empty {
    static EMPTY: OnceLock<Box<Empty>> = OnceLock::new();
    EMPTY.get_or_init(|| {
        Box::new(Empty {
            perceived: Perceived::default(),
            forecast: Forecast::default(),
            plan: LocalPlan::default(),
        })
    })
}

/// One stage kind (sealed: the four markers of this module).
pub trait Kind: sealed::Sealed + Send + Sync + Sized + 'static {
    /// Which kind.
    const KIND: StageKind;
    /// What a stage of this kind writes: the executor-owned slot.
    type Output: CheckMessage + Copy + Default + std::fmt::Debug + Send + 'static;

    /// Prepares the slot before the stage writes into it.
    fn clear(out: &mut Self::Output);

    /// Why the stage must not run on this board, if it must not (perception refuses an
    /// invalid observation; the later stages read only checked outputs).
    fn refuse(_board: &Board<'_>) -> Option<MessageFault> {
        None
    }
}

/// A stage of kind `K`, seen uniformly by everything that runs stages.
///
/// Implemented for every type implementing `K`'s named trait (see [`crate::stage`]), and by
/// a plugin library's stage. Not for plugin authors to implement directly.
pub trait StageOf<K: Kind>: Send {
    /// Starts a new episode.
    fn reset(&mut self);
    /// One tick: gathers this kind's input from `board` and writes `out`.
    fn step(&mut self, board: &Board<'_>, out: &mut K::Output) -> Result<(), StageError>;
}

/// Perception: observation → tracks and an ego-centred image.
#[derive(Debug)]
pub enum Perception {}
/// The forecaster: tracks → predicted paths.
#[derive(Debug)]
pub enum Forecaster {}
/// The social planner: tracks, forecasts, image → a timed local plan.
#[derive(Debug)]
pub enum Social {}
/// The kinematic planner: local plan → velocity command.
#[derive(Debug)]
pub enum Kinematic {}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Perception {}
    impl Sealed for super::Forecaster {}
    impl Sealed for super::Social {}
    impl Sealed for super::Kinematic {}
}

impl Kind for Perception {
    const KIND: StageKind = StageKind::Perception;
    type Output = Perceived;
    fn clear(out: &mut Perceived) {
        out.tracks.clear();
    }
    fn refuse(board: &Board<'_>) -> Option<MessageFault> {
        board.observation.first_fault()
    }
}

impl Kind for Forecaster {
    const KIND: StageKind = StageKind::Forecaster;
    type Output = Forecast;
    fn clear(out: &mut Forecast) {
        out.clear();
    }
}

impl Kind for Social {
    const KIND: StageKind = StageKind::Social;
    type Output = LocalPlan;
    fn clear(out: &mut LocalPlan) {
        out.clear();
    }
}

impl Kind for Kinematic {
    const KIND: StageKind = StageKind::Kinematic;
    type Output = VelocityCmd;
    fn clear(out: &mut VelocityCmd) {
        *out = VelocityCmd::ZERO;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_absent_entry_reads_as_an_empty_message() {
        let obs = Box::<Observation>::default();
        let board = Board::new(&obs);
        assert_eq!(board.perceived().tracks.count, 0);
        assert_eq!(board.forecast().count, 0);
        assert_eq!(board.plan().count, 0);
        let plan = LocalPlan { count: 1, ..LocalPlan::default() };
        assert_eq!(board.with_plan(&plan).plan().count, 1);
    }
}
