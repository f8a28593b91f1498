//! socnav-transport: the only crate that depends on iceoryx2.
//!
//! A pipeline named `P` runs over five publish-subscribe services — `socnav/P/observation`,
//! `…/perceived`, `…/forecast`, `…/plan`, `…/cmd` — each paired with an event service that
//! wakes the readers, so nobody polls. Payloads are the core messages inside an [`Envelope`]
//! (episode, tick, fault) and are written straight into shared memory by the stage that
//! produces them.
//!
//! - [`StageNode`]: one stage as its own process (`socnav node PIPELINE --stage NAME`); it
//!   runs the stage exactly as the in-process executor would (same runners, same fault rules).
//! - [`RemoteController`]: the command side (the simulator, or a real-robot adapter): publishes
//!   observations, waits for commands, and sends zero velocity when none arrives within the
//!   watchdog time.
//! - [`cleanup_dead_nodes`]: removes shared-memory resources left by crashed processes.
//!
//! Modes ([`TransportMode`](socnav_core::config::TransportMode)): **lockstep** — each tick
//! waits for every stage, so a run is bit-identical to an in-process one — and **real time** —
//! the command side ticks at `rate_hz` on the wall clock and every stage uses the latest
//! sample of its inputs.
#![warn(missing_docs)]

mod cleanup;
mod controller;
mod endpoints;
pub mod latency;
mod stage_node;
mod wire;

pub use cleanup::cleanup_dead_nodes;
pub use controller::RemoteController;
pub use endpoints::{pipeline_scope, service_name, Input, Output, Topic};
pub use stage_node::{StageNode, StageNodeExit};
pub use wire::{Envelope, FaultWire, WirePayload};

/// Inter-process services (shared memory between processes).
pub use iceoryx2::service::ipc::Service as Ipc;
/// Intra-process services (threads of one process).
pub use iceoryx2::service::local::Service as Local;

/// Transport failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TransportError {
    /// iceoryx2 refused an operation.
    #[error("iceoryx2: {0}")]
    Ipc(String),
    /// Stage processes did not connect in time.
    #[error("{0}")]
    Startup(String),
    /// The pipeline could not be built.
    #[error(transparent)]
    Config(#[from] socnav_core::ConfigError),
}

/// Quiets iceoryx2's own logging to errors (override with `IOX2_LOG_LEVEL`).
pub fn init_logging() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
}

pub(crate) fn ipc_err(context: &str, e: impl std::fmt::Debug) -> TransportError {
    TransportError::Ipc(format!("{context}: {e:?}"))
}
