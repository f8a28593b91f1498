//! `socnav._native`: the Rust side of the Python package `socnav` (pyo3, abi3).
//!
//! - [`spec`]: `Spec`, an environment's description from Python's keyword arguments.
//! - [`env`]: `Env`, one [`socnav_gym::GymEnv`]; the Python `SocNavEnv` wraps it.
//! - [`vec_env`]: `VecEnv`, n environments stepped on all cores with the GIL released.
//! - [`runs`]: `run` and `eval`, the CLI's episode and suite evaluation; `read_recording`.
//!
//! Observations cross as two flat numpy arrays (floats, bytes) that Python views part by part
//! without copying; each array takes over the Rust buffer it was filled in.

mod env;
mod errors;
mod runs;
mod spec;
mod vec_env;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<spec::Spec>()?;
    m.add_class::<env::Env>()?;
    m.add_class::<vec_env::VecEnv>()?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::eval, m)?)?;
    m.add_function(wrap_pyfunction!(runs::read_recording, m)?)?;
    m.add("METRIC_NAMES", socnav_sim::metrics::SocialMetrics::NAMES.to_vec())?;
    Ok(())
}
