//! `Env`: one environment for Python. `reset` and `step` return the observation as two flat
//! arrays (floats, bytes) that `socnav.SocNavEnv` splits into its parts as views.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_gym::observation::{Dtype, ObservationData};
use socnav_gym::{GymEnv, StepResult};

use crate::errors;
use crate::spec::Spec;

/// One socnav environment.
#[pyclass(module = "socnav._native", unsendable)]
pub struct Env {
    inner: GymEnv,
}

/// An observation as Python gets it: (floats, bytes).
pub type ObservationArrays<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<u8>>);

/// The observation as (floats, bytes) numpy arrays that own copies of the environment's
/// buffers (one copy each, from the environment's reused buffer).
pub fn observation_arrays<'py>(py: Python<'py>, data: &ObservationData) -> ObservationArrays<'py> {
    (PyArray1::from_slice(py, &data.floats), PyArray1::from_slice(py, &data.bytes))
}

/// A step's outcome as a Python tuple's tail: reward, terminated, truncated, info.
pub fn step_info<'py>(py: Python<'py>, r: &StepResult) -> PyResult<Bound<'py, PyDict>> {
    let info = PyDict::new(py);
    info.set_item("collided", r.collided)?;
    info.set_item("at_goal", r.at_goal)?;
    if let Some(f) = &r.fault {
        info.set_item("fault", f)?;
    }
    Ok(info)
}

/// Every metric of `metrics` by name.
pub fn metrics_dict<'py>(
    py: Python<'py>,
    metrics: &socnav_sim::metrics::SocialMetrics,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, value) in socnav_sim::metrics::SocialMetrics::NAMES.iter().zip(metrics.values()) {
        d.set_item(*name, value)?;
    }
    Ok(d)
}

/// The layout as `[(name, shape, dtype)]`, dtype `"float32"`, `"uint8"` or `"mask"`.
pub fn layout_of(env: &GymEnv) -> Vec<(String, Vec<usize>, &'static str)> {
    env.layout()
        .parts
        .iter()
        .map(|p| {
            let dtype = match p.dtype {
                Dtype::F32 => "float32",
                Dtype::U8 => "uint8",
                Dtype::Mask => "mask",
            };
            (p.name.to_owned(), p.shape.clone(), dtype)
        })
        .collect()
}

#[pymethods]
impl Env {
    #[new]
    fn new(spec: &Spec) -> PyResult<Self> {
        Ok(Self { inner: GymEnv::new(spec.inner.clone()).map_err(errors::gym)? })
    }

    /// `[(name, shape, dtype)]` of the observation's parts.
    fn layout(&self) -> Vec<(String, Vec<usize>, &'static str)> {
        layout_of(&self.inner)
    }

    /// Whether the observation is its one part's array rather than a dictionary.
    fn single_array(&self) -> bool {
        self.inner.layout().single_array
    }

    /// `(low, high, names)` of the action box.
    fn action_box(&self) -> (Vec<f64>, Vec<f64>, Vec<&'static str>) {
        let a = self.inner.action_space();
        (a.low.to_vec(), a.high.to_vec(), a.names.to_vec())
    }

    /// Simulated seconds per step.
    fn step_s(&self) -> f64 {
        self.inner.step_s()
    }

    /// Steps the scenario's duration allows.
    fn max_episode_steps(&self) -> usize {
        self.inner.max_episode_steps()
    }

    /// The scenario's name.
    fn scenario_name(&self) -> String {
        self.inner.scenario().scenario.name.clone()
    }

    /// Starts the episode of `seed`; returns (floats, bytes).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<ObservationArrays<'py>> {
        let inner = &mut self.inner;
        py.detach(|| inner.reset(seed).map(|_| ())).map_err(errors::gym)?;
        Ok(observation_arrays(py, self.inner.observation()))
    }

    /// Applies `action` (float64, 2 values); returns (floats, bytes, reward, terminated,
    /// truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<u8>>, f64, bool, bool, Bound<'py, PyDict>)>
    {
        let action: Vec<f64> = action.as_array().iter().copied().collect();
        let inner = &mut self.inner;
        let r = py.detach(|| inner.step(&action)).map_err(errors::gym)?;
        let info = step_info(py, &r)?;
        if r.terminated || r.truncated {
            if let Some(m) = self.inner.metrics() {
                info.set_item("metrics", metrics_dict(py, &m)?)?;
            }
        }
        let (floats, bytes) = observation_arrays(py, self.inner.observation());
        Ok((floats, bytes, r.reward, r.terminated, r.truncated, info))
    }

    /// Every metric of the episode so far, by name (`None` before the first reset).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.inner.metrics().map(|m| metrics_dict(py, &m)).transpose()
    }

    /// The current frame as a (side, side, 3) uint8 RGB array.
    fn render<'py>(&self, py: Python<'py>, side_px: u32) -> PyResult<Bound<'py, PyArray1<u8>>> {
        let rgb = self.inner.render_rgb(side_px).map_err(errors::gym)?;
        Ok(PyArray1::from_vec(py, rgb))
    }

    /// Writes the episode so far as a socnav recording: `.jsonl` (what `socnav render` and
    /// `socnav run --record` use) or `.mcap` (Foxglove).
    fn save_recording(&self, path: PathBuf) -> PyResult<()> {
        let rec = self
            .inner
            .recording()
            .ok_or_else(|| errors::gym(socnav_gym::GymError::State("nothing to save before reset")))?;
        socnav_cli::mcap_recording::write_any(rec, &[], &path).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
        })
    }
}
