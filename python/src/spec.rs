//! `Spec`: an environment's description, made once from Python's keyword arguments and handed
//! to `Env` and `VecEnv`.

use std::path::PathBuf;

use pyo3::prelude::*;
use socnav_gym::{AgentRole, EnvSpec};

use crate::errors;

/// What an environment is made of (see `socnav.SocNavEnv` for the arguments).
#[pyclass(module = "socnav._native", frozen)]
pub struct Spec {
    pub(crate) inner: EnvSpec,
}

#[pymethods]
impl Spec {
    #[new]
    #[pyo3(signature = (scenario, pipeline=None, agent=None, observation="tracks", reward="crowdnav", max_people=10, terminate_on_collision=true))]
    fn new(
        scenario: PathBuf,
        pipeline: Option<PathBuf>,
        agent: Option<&str>,
        observation: &str,
        reward: &str,
        max_people: usize,
        terminate_on_collision: bool,
    ) -> PyResult<Self> {
        let mut spec = EnvSpec::new(scenario);
        spec.agent = match agent {
            Some(a) => a.parse().map_err(errors::gym)?,
            None if pipeline.is_some() => AgentRole::Social,
            None => AgentRole::Base,
        };
        spec.pipeline = pipeline;
        spec.observation = observation.parse().map_err(errors::gym)?;
        spec.reward = reward.parse().map_err(errors::gym)?;
        spec.max_people = max_people;
        spec.terminate_on_collision = terminate_on_collision;
        spec.check().map_err(errors::gym)?;
        Ok(Self { inner: spec })
    }
}
