//! Finding and loading the ONNX Runtime shared library, once per process.
//!
//! Order: the file named by `ORT_DYLIB_PATH`; else `onnxruntime/capi/` of a `.venv` in the
//! current directory or one above it, then beside the executable or above it, then in the source
//! tree this crate was built from. `cargo xtask venv` puts `onnxruntime==1.31.1` there.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ort::environment::Environment;

use crate::OnnxError;

/// Environment variable naming the ONNX Runtime library.
pub const LIBRARY_ENV: &str = "ORT_DYLIB_PATH";

#[cfg(target_os = "linux")]
const LIBRARY_PREFIX: &str = "libonnxruntime.so";
#[cfg(target_os = "macos")]
const LIBRARY_PREFIX: &str = "libonnxruntime.";
#[cfg(target_os = "windows")]
const LIBRARY_PREFIX: &str = "onnxruntime.dll";
#[cfg(not(any(target_os = "linux", target_os = "macos", target_os = "windows")))]
const LIBRARY_PREFIX: &str = "libonnxruntime.so";

/// Where the ONNX Runtime library is, without loading it.
pub fn find_library() -> Result<PathBuf, OnnxError> {
    if let Some(path) = std::env::var_os(LIBRARY_ENV).filter(|p| !p.is_empty()) {
        let path = PathBuf::from(path);
        return if path.is_file() { Ok(path) } else { Err(OnnxError::LibraryPathMissing(path)) };
    }
    let mut roots: Vec<PathBuf> = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        roots.extend(cwd.ancestors().map(Path::to_path_buf));
    }
    if let Some(dir) = std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf)) {
        roots.extend(dir.ancestors().map(Path::to_path_buf));
    }
    // This crate lives at <workspace>/onnx.
    roots.extend(Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().skip(1).map(Path::to_path_buf));
    let mut searched = Vec::new();
    for root in roots {
        let venv = root.join(".venv");
        if !venv.is_dir() {
            continue;
        }
        searched.push(venv.display().to_string());
        if let Some(found) = library_in_venv(&venv) {
            return Ok(found);
        }
    }
    let searched = if searched.is_empty() {
        format!("${LIBRARY_ENV} (unset) and a .venv in or above the current directory")
    } else {
        format!("${LIBRARY_ENV} (unset) and {}", searched.join(", "))
    };
    Err(OnnxError::LibraryNotFound { searched })
}

/// `<venv>/lib/python3.*/site-packages/onnxruntime/capi/libonnxruntime.so*` (or `Lib/…` on Windows).
fn library_in_venv(venv: &Path) -> Option<PathBuf> {
    let mut site_packages = vec![venv.join("Lib").join("site-packages")];
    if let Ok(entries) = std::fs::read_dir(venv.join("lib")) {
        let mut pythons: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("python")))
            .collect();
        pythons.sort();
        site_packages.extend(pythons.into_iter().map(|p| p.join("site-packages")));
    }
    site_packages.into_iter().find_map(|sp| {
        let capi = sp.join("onnxruntime").join("capi");
        let mut libraries: Vec<PathBuf> = std::fs::read_dir(&capi)
            .ok()?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with(LIBRARY_PREFIX)))
            .collect();
        libraries.sort();
        libraries.pop()
    })
}

static RUNTIME: OnceLock<Result<Environment, OnnxError>> = OnceLock::new();

/// The process's ONNX Runtime environment, loading the library on first use.
///
/// A failure is remembered: the library is looked for once per process.
pub fn runtime() -> Result<&'static Environment, OnnxError> {
    RUNTIME.get_or_init(load).as_ref().map_err(Clone::clone)
}

fn load() -> Result<Environment, OnnxError> {
    let path = find_library()?;
    let path = path.canonicalize().unwrap_or(path);
    let failed = |message: String| OnnxError::LibraryLoad { path: path.clone(), message };
    let builder = ort::init_from(&path).map_err(|e| failed(e.to_string()))?;
    let environment =
        builder.with_name("socnav").with_telemetry(false).build().map_err(|e| failed(e.to_string()))?;
    tracing::debug!(library = %path.display(), "loaded ONNX Runtime");
    Ok(environment)
}
