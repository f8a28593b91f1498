//! Rust errors as Python exceptions: a bad argument or file is a `ValueError` (a missing file
//! a `FileNotFoundError`), a call out of order a `RuntimeError`.

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use socnav_gym::GymError;

/// The exception for `e`.
pub fn gym(e: GymError) -> PyErr {
    match e {
        GymError::State(_) | GymError::Picture(_) => PyRuntimeError::new_err(e.to_string()),
        GymError::Config(c) => config(c),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The exception for a configuration error.
pub fn config(e: socnav_core::ConfigError) -> PyErr {
    let text = e.to_string();
    if matches!(e, socnav_core::ConfigError::Io { .. }) {
        PyFileNotFoundError::new_err(text)
    } else {
        PyValueError::new_err(text)
    }
}

/// The exception for a failed run.
pub fn run(e: socnav_cli::RunError) -> PyErr {
    match e {
        socnav_cli::RunError::Config(c) => config(c),
        other => PyValueError::new_err(other.to_string()),
    }
}
