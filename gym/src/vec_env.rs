//! [`VecGymEnv`]: n environments of one spec stepped in one call, on all cores (rayon).
//!
//! Resets are the caller's to ask for, per environment, as gymnasium's vector environments
//! do with `autoreset_mode = NEXT_STEP`: an environment whose episode ended is reset by the
//! next call (its action ignored, reward 0, neither terminated nor truncated). Results are
//! laid out environment by environment, so a batch equals n single environments stepped in
//! turn, whatever the thread count. [`Command::Keep`] lets a caller reset some environments in
//! the same step (Stable-Baselines3's auto-reset) and leave the others be.

use rayon::prelude::*;

use crate::env::{GymEnv, StepResult};
use crate::error::GymError;
use crate::observation::ObservationData;
use crate::spec::EnvSpec;

/// What one environment does this call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command<'a> {
    /// Start the episode of this seed.
    Reset(u64),
    /// Apply this action.
    Step(&'a [f64]),
    /// Leave the environment as it is (its observation is returned again, nothing else).
    Keep,
}

/// One batched call's results, environment by environment.
#[derive(Clone, Debug, Default)]
pub struct BatchResult {
    /// Observation floats, `floats_per_env` per environment.
    pub floats: Vec<f32>,
    /// Observation bytes, `bytes_per_env` per environment.
    pub bytes: Vec<u8>,
    /// Each environment's step (all defaults for one that was reset).
    pub steps: Vec<StepResult>,
}

/// n environments.
pub struct VecGymEnv {
    envs: Vec<GymEnv>,
}

impl VecGymEnv {
    /// `n` environments of `spec`.
    pub fn new(spec: &EnvSpec, n: usize) -> Result<Self, GymError> {
        if n == 0 {
            return Err(GymError::Combination("a vector environment needs at least one environment".into()));
        }
        let envs = (0..n).map(|_| GymEnv::new(spec.clone())).collect::<Result<_, _>>()?;
        Ok(Self { envs })
    }

    /// The environments.
    pub fn envs(&self) -> &[GymEnv] {
        &self.envs
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: there is at least one environment.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Runs one command per environment, in parallel; the first error, in environment order,
    /// is returned.
    pub fn run(&mut self, commands: &[Command<'_>]) -> Result<BatchResult, GymError> {
        if commands.len() != self.envs.len() {
            return Err(GymError::Action(format!(
                "batch has {} entries for {} environments",
                commands.len(),
                self.envs.len()
            )));
        }
        let outcomes: Vec<Result<StepResult, GymError>> = self
            .envs
            .par_iter_mut()
            .zip(commands.par_iter())
            .map(|(env, command)| match command {
                Command::Reset(seed) => env.reset(*seed).map(|_| StepResult::default()),
                Command::Step(action) => env.step(action),
                Command::Keep => Ok(StepResult::default()),
            })
            .collect();
        let mut batch = BatchResult::default();
        for (env, outcome) in self.envs.iter().zip(outcomes) {
            batch.steps.push(outcome?);
            let ObservationData { floats, bytes } = env.observation();
            batch.floats.extend_from_slice(floats);
            batch.bytes.extend_from_slice(bytes);
        }
        Ok(batch)
    }
}
