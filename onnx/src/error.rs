//! [`OnnxError`]: every way loading or running a model can fail.

use std::path::PathBuf;

/// Why ONNX Runtime or a model could not be used.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OnnxError {
    /// No ONNX Runtime library was found.
    #[error(
        "ONNX Runtime library not found (looked for {searched}); set ORT_DYLIB_PATH to \
         libonnxruntime.so, or run `cargo xtask venv` to install onnxruntime==1.31.1 into .venv"
    )]
    LibraryNotFound {
        /// Where it looked, for the message.
        searched: String,
    },
    /// `ORT_DYLIB_PATH` names a file that does not exist.
    #[error("ORT_DYLIB_PATH={0} does not exist")]
    LibraryPathMissing(PathBuf),
    /// The library exists but could not be loaded (wrong file, wrong version).
    #[error("could not load ONNX Runtime from {path}: {message}")]
    LibraryLoad {
        /// The library.
        path: PathBuf,
        /// ort's reason.
        message: String,
    },
    /// The model file does not exist.
    #[error("model file {0} does not exist")]
    ModelMissing(PathBuf),
    /// ONNX Runtime refused the model file.
    #[error("could not load model {path}: {message}")]
    ModelLoad {
        /// The model.
        path: PathBuf,
        /// ONNX Runtime's reason.
        message: String,
    },
    /// The model's inputs or outputs do not follow the contract.
    #[error("model {path} does not follow the {contract} contract: {message}")]
    Contract {
        /// The model.
        path: PathBuf,
        /// The contract's name.
        contract: String,
        /// What differs.
        message: String,
    },
    /// Running the model failed.
    #[error("running model {path}: {message}")]
    Run {
        /// The model.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}
