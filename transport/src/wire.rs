//! What travels on the wire: a core message in an [`Envelope`] with its episode, tick and the
//! fault (if the producing stage, or one before it, failed this tick).

use iceoryx2::prelude::ZeroCopySend;
use socnav_core::{
    FaultKind, Forecast, LocalPlan, Observation, Perceived, StageError, StageFault, StageKind, VelocityCmd,
};

/// A core message that may travel in an envelope; [`Self::wire_name`] is its iceoryx2 type
/// name: the message's name and the layout hash of the envelope around it
/// (`socnav_core::abi::LAYOUT_HASH`, mixed with the envelope's size), so peers built from
/// differing messages fail to open the service instead of misreading it — with no version
/// number to bump by hand.
///
/// Sealed: implementing it is what makes [`Envelope<T>`] shareable as raw bytes between
/// processes, which is sound only for the pointer-free `#[repr(C)]` core messages listed
/// here. A type holding a reference cannot opt in:
///
/// ```compile_fail
/// #[derive(Clone, Copy, Default, Debug)]
/// struct Borrowed(&'static str);
/// impl socnav_transport::WirePayload for Borrowed {
///     const MESSAGE: &'static str = "Borrowed";
///     fn wire_name() -> &'static str {
///         "borrowed"
///     }
/// }
/// ```
pub trait WirePayload: sealed::Sealed + Copy + Default + std::fmt::Debug + 'static {
    /// The message's name.
    const MESSAGE: &'static str;
    /// The iceoryx2 type name: `socnav::Envelope<MESSAGE>/<layout hash>`.
    fn wire_name() -> &'static str;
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

/// The wire name of `T`'s envelope (see [`WirePayload`]).
fn wire_name_of<T: WirePayload>() -> String {
    let hash = socnav_core::abi::LAYOUT_HASH ^ (std::mem::size_of::<Envelope<T>>() as u64).rotate_left(32);
    format!("socnav::Envelope<{}>/{hash:016x}", T::MESSAGE)
}

macro_rules! wire_payload {
    ($($t:ty => $name:literal),* $(,)?) => {$(
        impl WirePayload for $t {
            const MESSAGE: &'static str = $name;
            fn wire_name() -> &'static str {
                static NAME: std::sync::OnceLock<String> = std::sync::OnceLock::new();
                NAME.get_or_init(wire_name_of::<$t>)
            }
        }
    )*};
}

wire_payload! {
    socnav_core::LaserScan => "LaserScan",
    Observation => "Observation",
    Perceived => "Perceived",
    Forecast => "Forecast",
    LocalPlan => "LocalPlan",
    VelocityCmd => "VelocityCmd",
}

/// The kind of fault a [`FaultWire`] carries, as the number on the wire.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultCode {
    /// The stage returned an error.
    Error = 1,
    /// The stage panicked.
    Panic = 2,
    /// The stage's output was invalid.
    InvalidOutput = 3,
    /// No command within the watchdog time.
    Watchdog = 4,
    /// The stage was handed an invalid observation.
    InvalidInput = 5,
}

impl FaultCode {
    /// Every code.
    pub const ALL: [FaultCode; 5] = [
        FaultCode::Error,
        FaultCode::Panic,
        FaultCode::InvalidOutput,
        FaultCode::Watchdog,
        FaultCode::InvalidInput,
    ];

    /// The code of a wire number.
    pub fn of(number: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|c| *c as u32 == number)
    }
}

/// Longest fault message carried, bytes.
pub const FAULT_CAPACITY: usize = 480;

/// A stage fault in plain data.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct FaultWire {
    /// 0: no fault; else `socnav_core::abi::kind_code` of the faulty stage.
    pub stage: u32,
    /// Which fault: a [`FaultCode`] as a number (0: none).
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
        let (code, text) = match &f.kind {
            FaultKind::Error(e) => (FaultCode::Error, e.to_string()),
            FaultKind::Panic(m) => (FaultCode::Panic, m.clone()),
            FaultKind::InvalidOutput(what) => (FaultCode::InvalidOutput, what.clone()),
            FaultKind::Watchdog(ms) => (FaultCode::Watchdog, ms.to_string()),
            FaultKind::InvalidInput(what) => (FaultCode::InvalidInput, what.clone()),
        };
        let mut w =
            Self { stage: socnav_core::abi::kind_code(f.stage), kind: code as u32, ..Self::default() };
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
        let kind = match FaultCode::of(self.kind) {
            Some(FaultCode::Panic) => FaultKind::Panic(text),
            Some(FaultCode::InvalidOutput) => FaultKind::InvalidOutput(text),
            Some(FaultCode::Watchdog) => FaultKind::Watchdog(text.parse().unwrap_or(0)),
            Some(FaultCode::InvalidInput) => FaultKind::InvalidInput(text),
            Some(FaultCode::Error) | None => FaultKind::Error(StageError::Failed(text)),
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
        T::wire_name()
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

    #[test]
    fn wire_names_carry_the_layout_hash_and_differ_by_message() {
        let hash = format!("{:016x}", socnav_core::abi::LAYOUT_HASH);
        assert!(Forecast::wire_name().starts_with("socnav::Envelope<Forecast>/"));
        assert_ne!(Forecast::wire_name(), LocalPlan::wire_name());
        assert_ne!(&Forecast::wire_name()[27..], hash, "the envelope's size is mixed in");
        assert_eq!(Forecast::wire_name(), Forecast::wire_name());
    }
}
