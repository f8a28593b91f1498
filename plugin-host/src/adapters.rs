//! [`LibraryStage`]: a stage living in a plugin library, seen through the ordinary stage trait
//! of its own kind — and only that one.
//!
//! The library's `step` reads its inputs as the struct of the kind it declared; handing it
//! another kind's inputs would be undefined behaviour. So a `LibraryStage<K>` checks, when it
//! is created, that the library declares kind `K`, and implements only `K`'s trait:
//!
//! ```
//! fn is_perception<T: socnav_core::Perception>() {}
//! is_perception::<socnav_plugin_host::adapters::LibraryStage<socnav_plugin_host::adapters::AsPerception>>();
//! ```
//!
//! ```compile_fail
//! fn is_perception<T: socnav_core::Perception>() {}
//! is_perception::<socnav_plugin_host::adapters::LibraryStage<socnav_plugin_host::adapters::AsForecaster>>();
//! ```

use std::ffi::c_void;
use std::marker::PhantomData;

use socnav_core::abi::{
    CreateArgs, ErrorBuffer, ForecasterInputs, KinematicInputs, PerceptionInputs, SocialInputs, StrRef,
    STEP_OK, STEP_PANIC,
};
use socnav_core::{
    ConfigError, Forecast, Forecaster, KinematicInput, KinematicPlanner, LocalPlan, Observation, Perceived,
    Perception, RobotState, SocialInput, SocialPlanner, StageConfig, StageError, StageKind, Tracks,
    VelocityCmd,
};

use crate::library::LoadedPlugin;

/// The stage kind a [`LibraryStage`] is used as (sealed: one marker per kind).
pub trait Kind: sealed::Sealed {
    /// The kind the library must declare.
    const KIND: StageKind;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::AsPerception {}
    impl Sealed for super::AsForecaster {}
    impl Sealed for super::AsSocial {}
    impl Sealed for super::AsKinematic {}
}

/// A library perception stage.
#[derive(Debug)]
pub enum AsPerception {}
/// A library forecaster.
#[derive(Debug)]
pub enum AsForecaster {}
/// A library social planner.
#[derive(Debug)]
pub enum AsSocial {}
/// A library kinematic planner.
#[derive(Debug)]
pub enum AsKinematic {}

impl Kind for AsPerception {
    const KIND: StageKind = StageKind::Perception;
}
impl Kind for AsForecaster {
    const KIND: StageKind = StageKind::Forecaster;
}
impl Kind for AsSocial {
    const KIND: StageKind = StageKind::Social;
}
impl Kind for AsKinematic {
    const KIND: StageKind = StageKind::Kinematic;
}

/// One stage instance inside a plugin library, usable only as its declared kind `K`.
#[derive(Debug)]
pub struct LibraryStage<K: Kind> {
    inner: DynStage,
    kind: PhantomData<K>,
}

impl<K: Kind> LibraryStage<K> {
    /// Loads the table's `library`, checks that it declares kind `K` (and its ABI version and
    /// layout), and creates the stage with the table's parameters.
    pub fn create(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let plugin = LoadedPlugin::for_stage(cfg, K::KIND)?;
        Ok(Self { inner: DynStage::create(plugin, cfg)?, kind: PhantomData })
    }

    /// The plugin's name.
    pub fn name(&self) -> &'static str {
        self.inner.plugin.name
    }
}

/// The untyped stage: private, so nothing outside can call it as another kind.
struct DynStage {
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
    fn create(plugin: LoadedPlugin, cfg: &StageConfig) -> Result<Self, ConfigError> {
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

impl Perception for LibraryStage<AsPerception> {
    fn reset(&mut self) {
        self.inner.reset_state();
    }
    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError> {
        let inputs = PerceptionInputs { observation: obs };
        self.inner.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl Forecaster for LibraryStage<AsForecaster> {
    fn reset(&mut self) {
        self.inner.reset_state();
    }
    fn forecast(
        &mut self,
        robot: &RobotState,
        tracks: &Tracks,
        out: &mut Forecast,
    ) -> Result<(), StageError> {
        let inputs = ForecasterInputs { robot, tracks };
        self.inner.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl SocialPlanner for LibraryStage<AsSocial> {
    fn reset(&mut self) {
        self.inner.reset_state();
    }
    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        let inputs = SocialInputs {
            robot: input.robot,
            tracks: input.tracks,
            forecast: input.forecast,
            image: input.image,
        };
        self.inner.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}

impl KinematicPlanner for LibraryStage<AsKinematic> {
    fn reset(&mut self) {
        self.inner.reset_state();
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
        self.inner.step(&inputs as *const _ as *const c_void, out as *mut _ as *mut c_void)
    }
}
