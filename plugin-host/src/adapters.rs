//! [`DynStage`]: one stage instance inside a plugin library, as the untyped [`AbiStage`] that
//! `socnav-core` wraps into a [`LibraryStage<K>`](socnav_core::abi::LibraryStage) of the kind
//! the library declared (and only that kind).

use std::ffi::c_void;

use socnav_core::abi::{AbiStage, BoardRefs, CreateArgs, ErrorBuffer, StrRef, STEP_OK, STEP_PANIC};
use socnav_core::{ConfigError, StageConfig, StageError, StageKind};

use crate::library::LoadedPlugin;

/// A library's stage: its state pointer, the declaration's shims and the error buffer they
/// write into.
pub struct DynStage {
    plugin: LoadedPlugin,
    kind: StageKind,
    state: *mut c_void,
    error: Box<ErrorBuffer>,
}

// SAFETY: export_plugin! only accepts stages implementing the (Send) stage traits, and the
// state is only touched through `&mut self`.
unsafe impl Send for DynStage {}

impl std::fmt::Debug for DynStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DynStage")
            .field("plugin", &self.plugin.name)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

impl DynStage {
    /// Loads the table's `library`, checks that it declares `kind` (and its ABI version and
    /// layout), and calls the library's `create` with the table's parameters.
    pub fn create(cfg: &StageConfig, kind: StageKind) -> Result<Self, ConfigError> {
        let plugin = LoadedPlugin::for_stage(cfg, kind)?;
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
        Ok(Self { plugin, kind, state, error })
    }
}

// SAFETY: `kind` is the kind `LoadedPlugin::for_stage` found declared by the library.
unsafe impl AbiStage for DynStage {
    fn kind(&self) -> StageKind {
        self.kind
    }

    fn name(&self) -> &str {
        self.plugin.name
    }

    fn reset(&mut self) {
        // SAFETY: `state` came from this library's `create`.
        unsafe { (self.plugin.declaration.reset)(self.state) }
    }

    unsafe fn step(&mut self, board: &BoardRefs, output: *mut c_void) -> Result<(), StageError> {
        self.error.len = 0;
        // SAFETY: `state` came from this library's `create`; the caller guarantees `board`
        // and `output` (the declared kind's output message).
        let code = unsafe {
            (self.plugin.declaration.step)(
                self.state,
                board as *const BoardRefs as *const c_void,
                output,
                &mut *self.error,
            )
        };
        match code {
            STEP_OK => Ok(()),
            STEP_PANIC => Err(StageError::Panicked(self.error.message())),
            _ => Err(StageError::Failed(self.error.message())),
        }
    }
}

impl Drop for DynStage {
    fn drop(&mut self) {
        // SAFETY: `state` came from `create` and is not used after this.
        unsafe { (self.plugin.declaration.destroy)(self.state) }
    }
}
