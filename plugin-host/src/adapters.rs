//! [`DynStage`]: a stage living in a plugin library, seen through the ordinary stage traits.

use std::ffi::c_void;

use socnav_core::abi::{
    CreateArgs, ErrorBuffer, ForecasterInputs, KinematicInputs, PerceptionInputs, SocialInputs, StrRef,
    STEP_OK, STEP_PANIC,
};
use socnav_core::{
    ConfigError, Forecast, Forecaster, KinematicInput, KinematicPlanner, LocalPlan, Observation, Perceived,
    Perception, RobotState, SocialInput, SocialPlanner, StageConfig, StageError, Tracks, VelocityCmd,
};

use crate::library::LoadedPlugin;

/// One stage instance inside a plugin library.
pub struct DynStage {
    plugin: LoadedPlugin,
    state: *mut c_void,
    error: Box<ErrorBuffer>,
}

// SAFETY: export_plugin! only accepts stages implementing the (Send) stage traits, and the
// state is only touched through `&mut self`.
unsafe impl Send for DynStage {}

impl std::fmt::Debug for DynStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DynStage").field("plugin", &self.plugin.name).finish_non_exhaustive()
    }
}

impl DynStage {
    /// Calls the library's `create` with this stage's configuration.
    pub fn create(plugin: LoadedPlugin, cfg: &StageConfig) -> Result<Self, ConfigError> {
        let (path, source, params) = cfg.abi_parts();
        let info = cfg.pipeline();
        let args = CreateArgs {
            config_path: StrRef::new(&path),
            config_source: StrRef::new(&source),
            params_toml: StrRef::new(&params),
            pipeline_name: StrRef::new(&info.name),
            rate_hz: info.rate_hz,
        };
        let mut error = Box::<ErrorBuffer>::default();
        // SAFETY: the declaration was checked (version, layout, kind); the arguments outlive
        // the call.
        let state = unsafe { (plugin.declaration.create)(&args, &mut *error) };
        if state.is_null() {
            return Err(cfg.library_error(format!(
                "plugin \"{}\" could not be created: {}",
                plugin.name,
                error.message()
            )));
        }
        Ok(Self { plugin, state, error })
    }

    /// The plugin's name.
    pub fn name(&self) -> &'static str {
        self.plugin.name
    }

    fn step(&mut self, inputs: *const c_void, output: *mut c_void) -> Result<(), StageError> {
        self.error.len = 0;
        // SAFETY: `state` came from this library's `create`; `inputs` and `output` match the
        // declared stage kind (checked when loading).
        let code = unsafe { (self.plugin.declaration.step)(self.state, inputs, output, &mut *self.error) };
        match code {
            STEP_OK => Ok(()),
            STEP_PANIC => Err(StageError::Panicked(self.error.message())),
            _ => Err(StageError::Failed(self.error.message())),
        }
    }

    fn reset_state(&mut self) {
        // SAFETY: `state` came from this library's `create`.
        unsafe { (self.plugin.declaration.reset)(self.state) }
    }
}

impl Drop for DynStage {
    fn drop(&mut self) {
        // SAFETY: `state` came from `create` and is not used after this.
        unsafe { (self.plugin.declaration.destroy)(self.state) }
    }
}

impl Perception for DynStage {
    fn reset(&mut self) {
        self.reset_state();
    }
    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError> {
        let inputs = PerceptionInputs { observation: obs };
        self.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl Forecaster for DynStage {
    fn reset(&mut self) {
        self.reset_state();
    }
    fn forecast(
        &mut self,
        robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        let inputs = ForecasterInputs { robot, tracks };
        self.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl SocialPlanner for DynStage {
    fn reset(&mut self) {
        self.reset_state();
    }
    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        let inputs = SocialInputs {
            robot: input.robot,
            tracks: input.tracks,
            forecast: input.forecast,
            image: input.image,
        };
        self.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl KinematicPlanner for DynStage {
    fn reset(&mut self) {
        self.reset_state();
    }
    fn command(&mut self, input: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        let inputs = KinematicInputs {
            robot: input.robot,
            plan: input.plan,
            tracks: input.tracks,
            forecast: input.forecast,
            image: input.image,
            scan: input.scan,
        };
        self.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}
