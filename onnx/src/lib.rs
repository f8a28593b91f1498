//! ONNX Runtime for socnav's learned plugins.
//!
//! socnav links ONNX Runtime at run time (`ort`'s `load-dynamic`): [`runtime`] finds the library
//! (`ORT_DYLIB_PATH`, then the project's `.venv` made by `cargo xtask venv`), loads it once and
//! keeps the environment for the life of the process. [`OnnxModel`] loads a model, checks its
//! inputs and outputs against a [`Contract`] and runs it on `f32` buffers, or on tensors bound
//! once (`OnnxModel::bind`), without allocating per run. Every failure is an
//! [`OnnxError`] that says what was expected and what was found; nothing here panics on a missing
//! or wrong file.
#![warn(missing_docs)]

mod bound;
mod contract;
mod error;
mod model;
mod runtime;

pub use contract::{Contract, Dim, Port};
pub use error::OnnxError;
pub use model::OnnxModel;
pub use runtime::{find_library, runtime, LIBRARY_ENV};
