//! `VecEnv`: n environments stepped in one call on all cores, with the GIL released. Python's
//! `socnav.VecEnv` keeps the seeds and the auto-reset bookkeeping and calls `run` once a step.

use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_gym::vec_env::Command;
use socnav_gym::VecGymEnv;

use crate::env::{layout_of, metrics_dict};
use crate::errors;
use crate::spec::Spec;

/// n socnav environments of one description.
#[pyclass(module = "socnav._native", unsendable)]
pub struct VecEnv {
    inner: VecGymEnv,
}

/// One call's results: (floats (n·F), bytes (n·B), rewards, terminated, truncated, collided,
/// at_goal, faults).
type Batch<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Vec<Option<String>>,
);

#[pymethods]
impl VecEnv {
    #[new]
    fn new(n: usize, spec: &Spec) -> PyResult<Self> {
        Ok(Self { inner: VecGymEnv::new(&spec.inner, n).map_err(errors::gym)? })
    }

    /// Number of environments.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// `[(name, shape, dtype)]` of one environment's observation.
    fn layout(&self) -> Vec<(String, Vec<usize>, &'static str)> {
        layout_of(&self.inner.envs()[0])
    }

    /// Whether an observation is its one part's array rather than a dictionary.
    fn single_array(&self) -> bool {
        self.inner.envs()[0].layout().single_array
    }

    /// `(low, high, names)` of one environment's action box.
    fn action_box(&self) -> (Vec<f64>, Vec<f64>, Vec<&'static str>) {
        let a = self.inner.envs()[0].action_space();
        (a.low.to_vec(), a.high.to_vec(), a.names.to_vec())
    }

    /// Simulated seconds per step.
    fn step_s(&self) -> f64 {
        self.inner.envs()[0].step_s()
    }

    /// Runs one call: environment i is reset with `reset_seeds[i]` when that is not `None`,
    /// else stepped with `actions[i]` (an (n, 2) float64 array) when `step[i]`, else left as it
    /// is (`step=None`: every environment not reset is stepped).
    #[pyo3(signature = (actions, reset_seeds, step=None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        reset_seeds: Vec<Option<u64>>,
        step: Option<Vec<bool>>,
    ) -> PyResult<Batch<'py>> {
        let n = self.inner.len();
        let view = actions.as_array();
        let (rows, width) = view.dim();
        let step = step.unwrap_or_else(|| vec![true; n]);
        if rows != n || reset_seeds.len() != n || step.len() != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "expected {n} actions and {n} reset seeds, got {} and {}",
                rows,
                reset_seeds.len()
            )));
        }
        let flat: Vec<f64> = view.iter().copied().collect();
        let inner = &mut self.inner;
        let batch = py
            .detach(|| {
                let commands: Vec<Command> = reset_seeds
                    .iter()
                    .enumerate()
                    .map(|(i, seed)| match seed {
                        Some(s) => Command::Reset(*s),
                        None if step[i] => Command::Step(&flat[i * width..(i + 1) * width]),
                        None => Command::Keep,
                    })
                    .collect();
                inner.run(&commands)
            })
            .map_err(errors::gym)?;
        let flags = |f: fn(&socnav_gym::StepResult) -> bool| {
            PyArray1::from_vec(py, batch.steps.iter().map(f).collect::<Vec<bool>>())
        };
        Ok((
            PyArray1::from_vec(py, batch.floats),
            PyArray1::from_vec(py, batch.bytes),
            PyArray1::from_vec(py, batch.steps.iter().map(|s| s.reward).collect()),
            flags(|s| s.terminated),
            flags(|s| s.truncated),
            flags(|s| s.collided),
            flags(|s| s.at_goal),
            batch.steps.iter().map(|s| s.fault.clone()).collect(),
        ))
    }

    /// Every metric of environment `i`'s episode so far, by name.
    fn metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        let env = self
            .inner
            .envs()
            .get(i)
            .ok_or_else(|| pyo3::exceptions::PyIndexError::new_err(format!("no environment {i}")))?;
        env.metrics().map(|m| metrics_dict(py, &m)).transpose()
    }

    /// Environment `i`'s current frame as RGB bytes, `side_px` square.
    fn render<'py>(&self, py: Python<'py>, i: usize, side_px: u32) -> PyResult<Bound<'py, PyArray1<u8>>> {
        let env = self
            .inner
            .envs()
            .get(i)
            .ok_or_else(|| pyo3::exceptions::PyIndexError::new_err(format!("no environment {i}")))?;
        Ok(PyArray1::from_vec(py, env.render_rgb(side_px).map_err(errors::gym)?))
    }
}
