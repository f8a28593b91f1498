//! The plain-data messages that flow between stages.
//!
//! Every message is `#[repr(C)]`, `Copy`, holds no pointer and has a fixed capacity
//! (a count plus an array), so the same bytes can be placed in shared memory or handed across
//! a C ABI. Capacities are the `MAX_*` constants below; writers that would exceed them get an
//! error instead of a silent truncation. Times are seconds, distances metres, angles radians.
//!
//! Each message reports the first fault it holds — a count past its capacity, a NaN, a zero
//! time step ([`CheckMessage::check`]); the executor refuses such outputs.

mod check;
mod forecast;
mod laser_scan;
mod local_plan;
mod observation;
mod occupancy_image;
mod robot_state;
mod tracks;
mod velocity_cmd;

pub use check::{CheckMessage, MessageFault};
pub use forecast::{AgentForecast, Forecast, ForecastInstant, ForecastPoint};
pub use laser_scan::LaserScan;
pub use local_plan::{LocalPlan, PlanPoint};
pub use observation::{Observation, Perceived};
pub use occupancy_image::OccupancyImage;
pub use robot_state::{BaseLimits, Kinematics, RobotState};
pub use tracks::{TrackedAgent, Tracks};
pub use velocity_cmd::VelocityCmd;

/// Most lidar beams in one [`LaserScan`].
pub const MAX_BEAMS: usize = 1440;
/// Most agents in [`Tracks`] and [`Forecast`].
pub const MAX_AGENTS: usize = 64;
/// Most future points per agent in a [`Forecast`].
pub const MAX_FORECAST_POINTS: usize = 32;
/// Largest side, in cells, of an [`OccupancyImage`].
pub const MAX_IMAGE_SIDE: usize = 128;
/// Most waypoints in a [`LocalPlan`].
pub const MAX_PLAN_POINTS: usize = 64;

/// A message could not take another element: its fixed capacity is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{message} holds at most {capacity} elements")]
pub struct CapacityError {
    /// Which message overflowed.
    pub message: &'static str,
    /// Its capacity.
    pub capacity: usize,
}
