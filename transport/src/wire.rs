//! What travels on the wire: a core message in an [`Envelope`] with its episode, tick and the
//! fault (if the producing stage, or one before it, failed this tick).

use iceoryx2::prelude::ZeroCopySend;
use socnav_core::{
    FaultKind, Forecast, LocalPlan, Observation, Perceived, StageError, StageFault, StageKind, VelocityCmd,
};

/// A core message that may travel in an envelope; `WIRE_NAME` is its iceoryx2 type name
/// (versioned, so incompatible peers fail to open the service instead of misreading it).
///
/// Sealed: implementing it is what makes [`Envelope<T>`] shareable as raw bytes between
/// processes, which is sound only for the pointer-free `#[repr(C)]` core messages listed
/// here. A type holding a reference cannot opt in:
///
/// ```compile_fail
/// #[derive(Clone, Copy, Default, Debug)]
/// struct Borrowed(&'static str);
/// impl socnav_transport::WirePayload for Borrowed {
///     const WIRE_NAME: &'static str = "borrowed";
/// }
/// ```
pub trait WirePayload: sealed::Sealed + Copy + Default + std::fmt::Debug + 'static {
    /// The iceoryx2 type name.
    const WIRE_NAME: &'static str;
}

mod sealed {
    /// Only this module's list of core messages may travel.
    pub trait Sealed {}
    impl Sealed for socnav_core::LaserScan {}
    impl Sealed for socnav_core::Observation {}
    impl Sealed for socnav_core::Perceived {}
    impl Sealed for socnav_core::Forecast {}
    impl Sealed for socnav_core::LocalPlan {}
    impl Sealed for socnav_core::VelocityCmd {}
}

impl WirePayload for socnav_core::LaserScan {
    const WIRE_NAME: &'static str = "socnav::Envelope<LaserScan>/1";
}
impl WirePayload for Observation {
    const WIRE_NAME: &'static str = "socnav::Envelope<Observation>/1";
}
impl WirePayload for Perceived {
    const WIRE_NAME: &'static str = "socnav::Envelope<Perceived>/1";
}
impl WirePayload for Forecast {
    const WIRE_NAME: &'static str = "socnav::Envelope<Forecast>/1";
}
impl WirePayload for LocalPlan {
    const WIRE_NAME: &'static str = "socnav::Envelope<LocalPlan>/1";
}
impl WirePayload for VelocityCmd {
    const WIRE_NAME: &'static str = "socnav::Envelope<VelocityCmd>/1";
}

/// Longest fault message carried, bytes.
pub const FAULT_CAPACITY: usize = 480;

/// A stage fault in plain data.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct FaultWire {
    /// 0: no fault; else `socnav_core::abi::kind_code` of the faulty stage.
    pub stage: u32,
    /// 1 error, 2 panic, 3 invalid output, 4 watchdog, 5 invalid input.
    pub kind: u32,
    /// Bytes used in `message`.
    pub len: u32,
    /// The error text, the panic message, the invalid value's description or the watchdog's ms.
    pub message: [u8; FAULT_CAPACITY],
}

impl Default for FaultWire {
    fn default() -> Self {
        Self { stage: 0, kind: 0, len: 0, message: [0; FAULT_CAPACITY] }
    }
}

impl FaultWire {
    /// No fault.
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether a fault is carried.
    pub fn is_fault(&self) -> bool {
        self.stage != 0
    }

    /// Encodes a fault.
    pub fn from_fault(f: &StageFault) -> Self {
        let (kind, text) = match &f.kind {
            FaultKind::Error(e) => (1, e.to_string()),
            FaultKind::Panic(m) => (2, m.clone()),
            FaultKind::InvalidOutput(what) => (3, what.clone()),
            FaultKind::Watchdog(ms) => (4, ms.to_string()),
            FaultKind::InvalidInput(what) => (5, what.clone()),
        };
        let mut w = Self { stage: socnav_core::abi::kind_code(f.stage), kind, ..Self::default() };
        let mut end = text.len().min(FAULT_CAPACITY);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        w.message[..end].copy_from_slice(&text.as_bytes()[..end]);
        w.len = end as u32;
        w
    }

    /// Decodes the fault; its `Display` is the same text the in-process executor reports.
    pub fn to_fault(&self) -> Option<StageFault> {
        let stage: StageKind = socnav_core::abi::kind_from_code(self.stage)?;
        let text =
            String::from_utf8_lossy(&self.message[..(self.len as usize).min(FAULT_CAPACITY)]).into_owned();
        let kind = match self.kind {
            2 => FaultKind::Panic(text),
            3 => FaultKind::InvalidOutput(text),
            4 => FaultKind::Watchdog(text.parse().unwrap_or(0)),
            5 => FaultKind::InvalidInput(text),
            _ => FaultKind::Error(StageError::Failed(text)),
        };
        Some(StageFault { stage, kind })
    }
}

/// A message with its place in the run.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct Envelope<T: WirePayload> {
    /// Episode counter of the command side (stages reset when it changes).
    pub episode: u64,
    /// Tick within the episode, from 0.
    pub tick: u64,
    /// Set when this tick's output could not be produced.
    pub fault: FaultWire,
    /// The message.
    pub payload: T,
}

// SAFETY: `Envelope<T>` is `#[repr(C)]`, `Copy`, and holds only plain data (the core
// messages are pointer-free, fixed-capacity `#[repr(C)]` types); it is valid to share between
// processes as raw bytes.
unsafe impl<T: WirePayload> ZeroCopySend for Envelope<T> {
    unsafe fn type_name() -> &'static str {
        T::WIRE_NAME
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_round_trip_with_the_same_text() {
        let faults = [
            StageFault { stage: StageKind::Forecaster, kind: FaultKind::Panic("boom".into()) },
            StageFault {
                stage: StageKind::Social,
                kind: FaultKind::Error(StageError::InvalidInput("bad".into())),
            },
            StageFault {
                stage: StageKind::Kinematic,
                kind: FaultKind::InvalidOutput("a non-finite value in `cmd`".into()),
            },
            StageFault {
                stage: StageKind::Perception,
                kind: FaultKind::InvalidInput(
                    "`scan.count` = 5000, past the message's capacity of 1440".into(),
                ),
            },
            StageFault { stage: StageKind::Kinematic, kind: FaultKind::Watchdog(250) },
        ];
        for f in faults {
            let back = FaultWire::from_fault(&f).to_fault().unwrap();
            assert_eq!(back.to_string(), f.to_string());
        }
        assert!(FaultWire::none().to_fault().is_none());
    }
}
