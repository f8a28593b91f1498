//! [`StageError`]: why a stage could not produce its output this tick.

/// Why a stage could not produce its output this tick.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StageError {
    /// The inputs were unusable (for example a NaN robot pose).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A message's fixed capacity was exceeded.
    #[error(transparent)]
    Capacity(#[from] crate::messages::CapacityError),
    /// Any other failure, described by the stage.
    #[error("{0}")]
    Failed(String),
    /// The stage panicked behind a boundary that turned the panic into a value (a plugin
    /// library); the executor reports it as a panic.
    #[error("panicked: {0}")]
    Panicked(String),
}
