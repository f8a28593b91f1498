//! Timing a stage call: the statistics an executor keeps per stage, and the runner's wrapper
//! that times a call (or not) and turns its panic or error into a [`StageFault`].

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

use super::{panic_message, FaultKind, StageFault};
use crate::stage::{StageError, StageKind};

/// Running timing statistics of one stage, nanoseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StageTiming {
    /// Number of calls.
    pub calls: u64,
    /// Sum of call durations.
    pub total_ns: u64,
    /// Longest call.
    pub max_ns: u64,
    /// Most recent call.
    pub last_ns: u64,
}

impl StageTiming {
    fn record(&mut self, ns: u64) {
        self.calls += 1;
        self.total_ns += ns;
        self.max_ns = self.max_ns.max(ns);
        self.last_ns = ns;
    }

    /// Mean call duration, ns (0 before the first call).
    pub fn mean_ns(&self) -> f64 {
        if self.calls == 0 {
            0.0
        } else {
            self.total_ns as f64 / self.calls as f64
        }
    }
}

/// Runs `f`, timed into `timing` when there is one (no clock is read otherwise), a panic or
/// an error turned into the stage's fault.
pub(super) fn timed(
    timing: Option<&mut StageTiming>,
    stage: StageKind,
    f: impl FnOnce() -> Result<(), StageError>,
) -> Result<(), StageFault> {
    let timing = timing.map(|t| (t, Instant::now()));
    let result = catch_unwind(AssertUnwindSafe(f));
    if let Some((timing, start)) = timing {
        timing.record(start.elapsed().as_nanos() as u64);
    }
    match result {
        Ok(Ok(())) => Ok(()),
        Ok(Err(StageError::Panicked(m))) => Err(StageFault { stage, kind: FaultKind::Panic(m) }),
        Ok(Err(e)) => Err(StageFault { stage, kind: FaultKind::Error(e) }),
        Err(payload) => Err(StageFault { stage, kind: FaultKind::Panic(panic_message(&payload)) }),
    }
}
