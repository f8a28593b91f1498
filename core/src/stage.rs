//! The four stage traits a pipeline is made of, in the order the executor runs them:
//! [`Perception`] → [`Forecaster`] → [`SocialPlanner`] → [`KinematicPlanner`].
//!
//! Contract shared by all four:
//! - A stage is built by its registry factory from its TOML table; the factory validates every
//!   parameter and fails with a [`ConfigError`](crate::ConfigError) naming file, line and key.
//! - [`reset`](Forecaster::reset) is called at the start of every episode.
//! - Inputs arrive by reference; the output is an executor-owned slot the stage overwrites.
//!   A stage allocates nothing per tick.
//! - An error, a panic, or a NaN/inf in the output makes the executor stop the robot for that
//!   tick and report the fault; the next tick calls the stage again.
//!
//! Each kind is described once, here: its trait, its input struct and how that input is
//! gathered from the tick's [`Board`] (the `impl StageOf<kind::…>` under each trait). The
//! executor, registry, plugin ABI and transport run every kind through that one description
//! ([`crate::kind`]).

pub use crate::kind::StageKind;
pub use crate::stage_error::StageError;

use crate::kind::{self, Board, StageOf};
use crate::messages::{
    Forecast, LaserScan, LocalPlan, Observation, OccupancyImage, Perceived, RobotState, Tracks, VelocityCmd,
};
use crate::privileged::Simulation;

/// Turns sensor data into tracked agents and an ego-centred image.
pub trait Perception: Send {
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Writes this tick's tracks and image into `out`.
    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError>;
}

impl<T: Perception + ?Sized> StageOf<kind::Perception> for T {
    fn reset(&mut self) {
        Perception::reset(self)
    }
    fn step(&mut self, board: &Board<'_>, out: &mut Perceived) -> Result<(), StageError> {
        self.perceive(board.observation, out)
    }
}

/// Predicts where each tracked pedestrian will be over the horizon.
pub trait Forecaster: Send {
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Writes one [`AgentForecast`](crate::AgentForecast) per track into `out`.
    fn forecast(&mut self, robot: &RobotState, tracks: &Tracks, out: &mut Forecast)
        -> Result<(), StageError>;
}

impl<T: Forecaster + ?Sized> StageOf<kind::Forecaster> for T {
    fn reset(&mut self) {
        Forecaster::reset(self)
    }
    fn step(&mut self, board: &Board<'_>, out: &mut Forecast) -> Result<(), StageError> {
        self.forecast(&board.observation.robot, &board.perceived().tracks, out)
    }
}

/// What the social planner sees each tick.
#[derive(Clone, Copy)]
pub struct SocialInput<'a> {
    /// The robot's state and goal.
    pub robot: &'a RobotState,
    /// Tracked agents.
    pub tracks: &'a Tracks,
    /// Their forecasts.
    pub forecast: &'a Forecast,
    /// Ego-centred image of the static surroundings.
    pub image: &'a OccupancyImage,
    /// Privileged access to the running simulation: `Some` only when the episode runs
    /// in-process in the simulator (see [`crate::privileged`]); `None` on a robot, in a stage
    /// process and behind the plugin C ABI.
    pub simulation: Option<&'a dyn Simulation>,
}

impl<'a> SocialInput<'a> {
    /// The input of a stage that sees only what a robot sees (no [`Self::simulation`]).
    pub fn new(
        robot: &'a RobotState,
        tracks: &'a Tracks,
        forecast: &'a Forecast,
        image: &'a OccupancyImage,
    ) -> Self {
        Self { robot, tracks, forecast, image, simulation: None }
    }

    /// The same input with privileged access to `simulation`.
    pub fn with_simulation(self, simulation: Option<&'a dyn Simulation>) -> Self {
        Self { simulation, ..self }
    }

    /// What the social planner reads off the tick's board.
    pub fn gather(board: &Board<'a>) -> Self {
        let perceived = board.perceived();
        Self {
            robot: &board.observation.robot,
            tracks: &perceived.tracks,
            forecast: board.forecast(),
            image: &perceived.image,
            simulation: board.simulation,
        }
    }
}

impl std::fmt::Debug for SocialInput<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SocialInput")
            .field("robot", self.robot)
            .field("tracks", &self.tracks.count)
            .field("forecast", &self.forecast.count)
            .field("simulation", &self.simulation.is_some())
            .finish_non_exhaustive()
    }
}

/// Produces a timed local plan that is socially appropriate.
pub trait SocialPlanner: Send {
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Writes the local plan for the next few seconds into `out`.
    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError>;
}

impl<T: SocialPlanner + ?Sized> StageOf<kind::Social> for T {
    fn reset(&mut self) {
        SocialPlanner::reset(self)
    }
    fn step(&mut self, board: &Board<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        self.plan(&SocialInput::gather(board), out)
    }
}

/// What the kinematic planner sees each tick.
#[derive(Clone, Copy, Debug)]
pub struct KinematicInput<'a> {
    /// The robot's state and goal.
    pub robot: &'a RobotState,
    /// The local plan to follow.
    pub plan: &'a LocalPlan,
    /// Tracked agents.
    pub tracks: &'a Tracks,
    /// Their forecasts.
    pub forecast: &'a Forecast,
    /// Ego-centred image of the static surroundings.
    pub image: &'a OccupancyImage,
    /// The raw scan, for planners that check it directly.
    pub scan: &'a LaserScan,
}

impl<'a> KinematicInput<'a> {
    /// What the kinematic planner reads off the tick's board.
    pub fn gather(board: &Board<'a>) -> Self {
        let perceived = board.perceived();
        Self {
            robot: &board.observation.robot,
            plan: board.plan(),
            tracks: &perceived.tracks,
            forecast: board.forecast(),
            image: &perceived.image,
            scan: &board.observation.scan,
        }
    }
}

/// Tracks the local plan within the robot's dynamics and outputs a velocity command.
pub trait KinematicPlanner: Send {
    /// Called at the start of each episode.
    fn reset(&mut self) {}
    /// Writes this tick's velocity command into `out`.
    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError>;
}

impl<T: KinematicPlanner + ?Sized> StageOf<kind::Kinematic> for T {
    fn reset(&mut self) {
        KinematicPlanner::reset(self)
    }
    fn step(&mut self, board: &Board<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        self.command(&KinematicInput::gather(board), out)
    }
}
