//! [`CheckMessage`]: what the executor verifies in every stage output before anyone reads it.
//!
//! A message's counts are plain public fields, so a stage (a library plugin, a process on the
//! other side of shared memory) can write a count past the array it describes, a zero time
//! step or a NaN. Each message reports the first such fault as a [`MessageFault`]; the
//! executor turns it into a stage fault and a safe stop. The checks run before the message's
//! own accessors, which also clamp to capacity, so a bad count can never index out of bounds.

/// The first thing wrong with a message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MessageFault {
    /// A NaN or infinite value, by field name.
    NonFinite(&'static str),
    /// A count larger than the array it describes.
    OverCapacity {
        /// The count field, e.g. `forecast.count`.
        field: &'static str,
        /// Its value.
        count: u64,
        /// The array's length.
        capacity: usize,
    },
    /// A value outside the range the field's consumers rely on.
    OutOfRange {
        /// The field, e.g. `forecast.dt_s`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be, e.g. `> 0`.
        expected: &'static str,
    },
}

impl std::fmt::Display for MessageFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MessageFault::NonFinite(field) => write!(f, "a non-finite value in `{field}`"),
            MessageFault::OverCapacity { field, count, capacity } => {
                write!(f, "`{field}` = {count}, past the message's capacity of {capacity}")
            }
            MessageFault::OutOfRange { field, value, expected } => {
                write!(f, "`{field}` = {value} (must be {expected})")
            }
        }
    }
}

/// Reports the first fault a message holds.
pub trait CheckMessage {
    /// `Ok` when every count is within capacity and every meaningful value is valid, else the
    /// first fault found.
    fn check(&self) -> Result<(), MessageFault>;

    /// The first fault, if any.
    fn first_fault(&self) -> Option<MessageFault> {
        self.check().err()
    }
}

/// `Err(OverCapacity)` when `count` exceeds `capacity`.
pub(crate) fn within_capacity(field: &'static str, count: u32, capacity: usize) -> Result<(), MessageFault> {
    if count as usize > capacity {
        Err(MessageFault::OverCapacity { field, count: count as u64, capacity })
    } else {
        Ok(())
    }
}

/// `Err(NonFinite)` unless every value is finite.
pub(crate) fn all_finite(field: &'static str, values: &[f64]) -> Result<(), MessageFault> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(MessageFault::NonFinite(field))
    }
}
