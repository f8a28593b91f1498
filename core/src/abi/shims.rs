//! The `extern "C"` shims behind [`export_plugin!`](crate::export_plugin). Each one catches
//! panics; errors and panic messages go into the host's [`ErrorBuffer`].
//!
//! A stage lives behind the boundary as a thin `*mut Held<dyn StageOf<K>>`, created and
//! destroyed on the plugin's side only. One generic set of shims serves all four kinds.

use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::{BoardRefs, CreateArgs, ErrorBuffer};
use super::{STEP_ERROR, STEP_OK, STEP_PANIC};
use crate::config::{ConfigError, PipelineInfo, StageConfig};
use crate::kind::{Kind, StageOf};
use crate::panic_log::panic_message;
use crate::stage::StageError;

/// A stage and what its last `reset` left: a panic there makes every step fail with that
/// message until a later reset succeeds (the host cannot be told from `reset` itself, which
/// returns nothing across the ABI).
pub struct Held<T: ?Sized> {
    reset_panic: Option<String>,
    stage: Box<T>,
}

impl<T: ?Sized> Held<T> {
    fn reset_with(&mut self, reset: impl FnOnce(&mut T)) {
        let stage = &mut *self.stage;
        self.reset_panic = catch_unwind(AssertUnwindSafe(|| reset(stage)))
            .err()
            .map(|payload| format!("in reset: {}", panic_message(&payload)));
    }

    /// The stage, or the reset's panic as a step error.
    fn ready(&mut self) -> Result<&mut T, StageError> {
        match &self.reset_panic {
            Some(m) => Err(StageError::Panicked(m.clone())),
            None => Ok(&mut *self.stage),
        }
    }
}

/// Builds a stage of kind `K` from the host's arguments with `ctor`.
///
/// # Safety
/// `args` and `err` must be valid pointers from the host.
pub unsafe fn create<K: Kind>(
    args: *const CreateArgs,
    err: *mut ErrorBuffer,
    ctor: impl FnOnce(&StageConfig) -> Result<Box<dyn StageOf<K>>, ConfigError>,
) -> *mut c_void {
    // SAFETY: the host passes valid pointers that outlive the call.
    let (args, err) = unsafe { (&*args, &mut *err) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the host passes UTF-8 strings that outlive the call.
        let (path, source, params, name) = unsafe {
            (
                args.config_path.as_str(),
                args.config_source.as_str(),
                args.params_toml.as_str(),
                args.pipeline_name.as_str(),
            )
        };
        let info = PipelineInfo { name: name.to_owned(), rate_hz: args.rate_hz };
        let cfg = StageConfig::from_abi(K::KIND, path, source, params, info)?;
        ctor(&cfg)
    }));
    match result {
        Ok(Ok(stage)) => {
            let held: Box<Held<dyn StageOf<K>>> = Box::new(Held { reset_panic: None, stage });
            Box::into_raw(held) as *mut c_void
        }
        Ok(Err(e)) => {
            err.set(&e.to_string());
            std::ptr::null_mut()
        }
        Err(payload) => {
            err.set(&format!("panicked while being created: {}", panic_message(&payload)));
            std::ptr::null_mut()
        }
    }
}

fn guarded(err: *mut ErrorBuffer, f: impl FnOnce() -> Result<(), StageError>) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => STEP_OK,
        Ok(Err(StageError::Panicked(m))) => {
            // SAFETY: the host passes a valid error buffer.
            unsafe { (*err).set(&m) };
            STEP_PANIC
        }
        Ok(Err(e)) => {
            // SAFETY: the host passes a valid error buffer.
            unsafe { (*err).set(&e.to_string()) };
            STEP_ERROR
        }
        Err(payload) => {
            // SAFETY: as above.
            unsafe { (*err).set(&panic_message(&payload)) };
            STEP_PANIC
        }
    }
}

/// Resets the stage. A panic is contained and kept: every later step reports it.
///
/// # Safety
/// `state` must come from this library's `create` for kind `K`.
pub unsafe extern "C" fn reset<K: Kind>(state: *mut c_void) {
    // SAFETY: `state` is a `Held<dyn StageOf<K>>` made by `create`.
    let s = unsafe { &mut *(state as *mut Held<dyn StageOf<K>>) };
    s.reset_with(|stage| stage.reset());
}

/// Frees the stage.
///
/// # Safety
/// `state` must come from this library's `create` for kind `K` and not be used afterwards.
pub unsafe extern "C" fn destroy<K: Kind>(state: *mut c_void) {
    if state.is_null() {
        return;
    }
    // SAFETY: `state` was made by `Box::into_raw` in `create`.
    let b = unsafe { Box::from_raw(state as *mut Held<dyn StageOf<K>>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
}

/// One tick of a stage of kind `K`: gathers its input from the board as this library's copy
/// of [`crate::stage`] describes it.
///
/// # Safety
/// Pointers from the host: `state` from `create` for kind `K`, `inputs` a [`BoardRefs`],
/// `output` a `K::Output`, `err` an [`ErrorBuffer`].
pub unsafe extern "C" fn step<K: Kind>(
    state: *mut c_void,
    inputs: *const c_void,
    output: *mut c_void,
    err: *mut ErrorBuffer,
) -> i32 {
    guarded(err, || {
        // SAFETY: see the function's contract.
        let (s, board, out) = unsafe {
            (
                &mut *(state as *mut Held<dyn StageOf<K>>),
                (*(inputs as *const BoardRefs)).board(),
                &mut *(output as *mut K::Output),
            )
        };
        s.ready()?.step(&board, out)
    })
}

/// Exports a stage implementation from a `cdylib` as a socnav plugin.
///
/// ```ignore
/// socnav_core::export_plugin!(forecaster, "kalman", KalmanForecaster::from_config);
/// ```
///
/// The first argument is the stage kind (`perception`, `forecaster`, `social` or
/// `kinematic`), the second the plugin's name, the third a function
/// `fn(&StageConfig) -> Result<T, ConfigError>` where `T` implements that stage's trait.
/// A library exports exactly one plugin.
#[macro_export]
macro_rules! export_plugin {
    (perception, $name:expr, $ctor:path) => {
        $crate::__export_plugin!(Perception, $name, $ctor);
    };
    (forecaster, $name:expr, $ctor:path) => {
        $crate::__export_plugin!(Forecaster, $name, $ctor);
    };
    (social, $name:expr, $ctor:path) => {
        $crate::__export_plugin!(Social, $name, $ctor);
    };
    (kinematic, $name:expr, $ctor:path) => {
        $crate::__export_plugin!(Kinematic, $name, $ctor);
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_plugin {
    ($kind:ident, $name:expr, $ctor:path) => {
        /// The socnav plugin declaration of this library.
        #[no_mangle]
        pub extern "C" fn socnav_plugin_declaration() -> *const $crate::abi::PluginDeclaration {
            type K = $crate::kind::$kind;
            unsafe extern "C" fn create(
                args: *const $crate::abi::CreateArgs,
                err: *mut $crate::abi::ErrorBuffer,
            ) -> *mut ::std::ffi::c_void {
                $crate::panic_log::install();
                // SAFETY: the host passes valid pointers.
                unsafe {
                    $crate::abi::shims::create::<K>(args, err, |cfg| {
                        $ctor(cfg).map(|s| {
                            ::std::boxed::Box::new(s) as ::std::boxed::Box<dyn $crate::kind::StageOf<K>>
                        })
                    })
                }
            }
            static DECLARATION: $crate::abi::PluginDeclaration = $crate::abi::PluginDeclaration {
                abi_version: $crate::abi::ABI_VERSION,
                stage_kind: $crate::abi::kind_code(<K as $crate::kind::Kind>::KIND),
                layout_hash: $crate::abi::LAYOUT_HASH,
                name: $crate::abi::StrRef::from_static($name),
                create,
                reset: $crate::abi::shims::reset::<K>,
                step: $crate::abi::shims::step::<K>,
                destroy: $crate::abi::shims::destroy::<K>,
                panic_strategy: $crate::panic_strategy!(),
            };
            &DECLARATION
        }
    };
}

/// A `create` that always fails; for declarations that must never be instantiated (test
/// fixtures of mismatched ABIs).
///
/// # Safety
/// `err` must be a valid error buffer.
pub unsafe extern "C" fn never_create(_args: *const CreateArgs, err: *mut ErrorBuffer) -> *mut c_void {
    // SAFETY: the host passes a valid error buffer.
    unsafe { (*err).set("this declaration cannot create stages") };
    std::ptr::null_mut()
}
