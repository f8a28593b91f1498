//! The versioned C ABI for run-time plugins.
//!
//! A plugin shared library exports one symbol, [`DECLARATION_SYMBOL`], a function returning a
//! pointer to a static [`PluginDeclaration`]: ABI version, a hash of the layout of every
//! message type ([`LAYOUT_HASH`]), the stage kind, the plugin's name and `extern "C"` shims
//! (create / reset / step / destroy). The host checks the version and the hash before calling
//! anything. Only `#[repr(C)]` plain data and raw pointers cross the boundary — never a
//! `Box<dyn Trait>`, `String` or `Vec` — and every shim catches panics.
//!
//! Plugin authors do not touch any of this directly: they implement one of the stage traits
//! and write one line, [`export_plugin!`](crate::export_plugin).

mod layout;
mod library_stage;
#[doc(hidden)]
pub mod shims;

pub use layout::LAYOUT_HASH;
pub use library_stage::{AbiStage, LibraryStage};

use std::ffi::c_void;

use crate::kind::Board;
use crate::messages::{Forecast, LocalPlan, Observation, Perceived};
use crate::stage::StageKind;

/// Version of the declaration and of the shims' calling convention. Bumped on any change
/// (2: the declaration says the library's panic strategy; 3: `step` reads a [`BoardRefs`]
/// for every kind instead of one inputs struct per kind).
pub const ABI_VERSION: u32 = 3;

/// [`PluginDeclaration::panic_strategy`] of a library built with `panic = "unwind"` (the
/// default): its panics are caught by the shims and reported as stage faults.
pub const PANIC_UNWIND: u32 = 1;
/// [`PluginDeclaration::panic_strategy`] of a library built with `panic = "abort"`: any panic
/// in it would abort the host process, so the host refuses to load it.
pub const PANIC_ABORT: u32 = 2;

/// The panic strategy of the crate this expands in ([`PANIC_UNWIND`] or [`PANIC_ABORT`]).
#[macro_export]
macro_rules! panic_strategy {
    () => {
        if cfg!(panic = "unwind") {
            $crate::abi::PANIC_UNWIND
        } else {
            $crate::abi::PANIC_ABORT
        }
    };
}

/// The exported symbol (a `extern "C" fn() -> *const PluginDeclaration`), NUL-terminated.
pub const DECLARATION_SYMBOL: &[u8] = b"socnav_plugin_declaration\0";

/// Capacity of the error buffer the host hands to every shim, bytes.
pub const ERROR_CAPACITY: usize = 2048;

/// A step succeeded.
pub const STEP_OK: i32 = 0;
/// A step returned a stage error; the message is in the error buffer.
pub const STEP_ERROR: i32 = 1;
/// A step panicked; the panic message is in the error buffer.
pub const STEP_PANIC: i32 = 2;

/// A borrowed UTF-8 string: pointer and length, valid for the duration of a call (or for the
/// life of the library, for the plugin's name).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct StrRef {
    /// First byte.
    pub ptr: *const u8,
    /// Length in bytes.
    pub len: usize,
}

impl StrRef {
    /// Borrows a static string.
    pub const fn from_static(s: &'static str) -> Self {
        Self { ptr: s.as_ptr(), len: s.len() }
    }

    /// Borrows a string for the duration of a call.
    pub fn new(s: &str) -> Self {
        Self { ptr: s.as_ptr(), len: s.len() }
    }

    /// The string.
    ///
    /// # Safety
    /// `ptr` must point to `len` bytes of valid UTF-8 that outlive `'a`.
    pub unsafe fn as_str<'a>(&self) -> &'a str {
        if self.len == 0 {
            return "";
        }
        // SAFETY: guaranteed by the caller.
        unsafe { std::str::from_utf8_unchecked(std::slice::from_raw_parts(self.ptr, self.len)) }
    }
}

/// A host-owned buffer into which a shim writes its error message.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct ErrorBuffer {
    /// Bytes used.
    pub len: u32,
    /// UTF-8 message (truncated at a character boundary when too long).
    pub bytes: [u8; ERROR_CAPACITY],
}

impl Default for ErrorBuffer {
    fn default() -> Self {
        Self { len: 0, bytes: [0; ERROR_CAPACITY] }
    }
}

impl std::fmt::Debug for ErrorBuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("ErrorBuffer").field(&self.message()).finish()
    }
}

impl ErrorBuffer {
    /// Stores `message`, truncated to the capacity.
    pub fn set(&mut self, message: &str) {
        let mut end = message.len().min(ERROR_CAPACITY);
        while !message.is_char_boundary(end) {
            end -= 1;
        }
        self.bytes[..end].copy_from_slice(&message.as_bytes()[..end]);
        self.len = end as u32;
    }

    /// The stored message.
    pub fn message(&self) -> String {
        let n = (self.len as usize).min(ERROR_CAPACITY);
        String::from_utf8_lossy(&self.bytes[..n]).into_owned()
    }
}

/// What `create` receives: the stage's configuration, as the host parsed it.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct CreateArgs {
    /// Path of the pipeline file (for error messages).
    pub config_path: StrRef,
    /// The whole pipeline file's text (so errors can name lines).
    pub config_source: StrRef,
    /// The stage table's effective values (overrides applied), as TOML.
    pub params_toml: StrRef,
    /// Pipeline name.
    pub pipeline_name: StrRef,
    /// Pipeline rate, Hz.
    pub rate_hz: f64,
}

/// The tick's [`Board`] across the ABI: what a library stage gathers its inputs from. An
/// entry the stage's kind does not read (an output computed after it) is null.
///
/// Passing the board rather than one struct per kind keeps the ABI independent of which
/// fields a kind's input struct has: a library gathers them with its own copy of
/// [`crate::stage`].
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct BoardRefs {
    /// The observation (never null).
    pub observation: *const Observation,
    /// Perception's output, or null.
    pub perceived: *const Perceived,
    /// The forecaster's output, or null.
    pub forecast: *const Forecast,
    /// The social planner's output, or null.
    pub plan: *const LocalPlan,
}

impl BoardRefs {
    /// The pointers of `board` (its privileged simulation access does not cross the ABI).
    pub fn of(board: &Board<'_>) -> Self {
        fn ptr<T>(r: Option<&T>) -> *const T {
            r.map_or(std::ptr::null(), |r| r as *const T)
        }
        Self {
            observation: board.observation,
            perceived: ptr(board.perceived),
            forecast: ptr(board.forecast),
            plan: ptr(board.plan),
        }
    }

    /// The board these pointers describe, without simulation access.
    ///
    /// # Safety
    /// `observation` must be valid, and every other pointer null or valid, for `'a`.
    pub unsafe fn board<'a>(&self) -> Board<'a> {
        // SAFETY: guaranteed by the caller.
        unsafe {
            Board {
                observation: &*self.observation,
                perceived: self.perceived.as_ref(),
                forecast: self.forecast.as_ref(),
                plan: self.plan.as_ref(),
                simulation: None,
            }
        }
    }
}

/// Builds the plugin's stage; null on failure (message in the error buffer).
pub type CreateFn = unsafe extern "C" fn(args: *const CreateArgs, err: *mut ErrorBuffer) -> *mut c_void;
/// Starts a new episode.
pub type ResetFn = unsafe extern "C" fn(state: *mut c_void);
/// One tick: `inputs` points to a [`BoardRefs`], `output` to the kind's output message.
/// Returns [`STEP_OK`], [`STEP_ERROR`] or [`STEP_PANIC`].
pub type StepFn = unsafe extern "C" fn(
    state: *mut c_void,
    inputs: *const c_void,
    output: *mut c_void,
    err: *mut ErrorBuffer,
) -> i32;
/// Frees the stage.
pub type DestroyFn = unsafe extern "C" fn(state: *mut c_void);

/// The one thing a plugin library exports. `abi_version` and `layout_hash` come first and
/// stay first in every future version, so a host can always read them safely.
#[repr(C)]
#[derive(Debug)]
pub struct PluginDeclaration {
    /// [`ABI_VERSION`] of the socnav-core the plugin was built with.
    pub abi_version: u32,
    /// [`kind_code`] of the stage kind implemented.
    pub stage_kind: u32,
    /// [`LAYOUT_HASH`] of the socnav-core the plugin was built with.
    pub layout_hash: u64,
    /// The plugin's name (static).
    pub name: StrRef,
    /// Constructor.
    pub create: CreateFn,
    /// Episode reset.
    pub reset: ResetFn,
    /// Tick.
    pub step: StepFn,
    /// Destructor.
    pub destroy: DestroyFn,
    /// How the library was built to handle panics: [`PANIC_UNWIND`] or [`PANIC_ABORT`]
    /// (`export_plugin!` fills it in from the library's own build).
    pub panic_strategy: u32,
}

// SAFETY: a declaration is immutable static data (function pointers and a pointer to a static
// string) that is only ever read.
unsafe impl Sync for PluginDeclaration {}

/// The ABI code of a stage kind.
pub const fn kind_code(kind: StageKind) -> u32 {
    kind.index() as u32 + 1
}

/// The stage kind of an ABI code.
pub fn kind_from_code(code: u32) -> Option<StageKind> {
    StageKind::ALL.into_iter().find(|k| kind_code(*k) == code)
}
