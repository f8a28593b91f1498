//! [`LibraryStage`]: a stage living in a plugin library, usable as its declared kind — and only
//! that one.
//!
//! The library's `step` reads its output pointer as the message of the kind it declared;
//! handing it another kind's output would be undefined behaviour. A loader
//! ([`crate::LibraryLoader`], implemented by `socnav-plugin-host`) returns the stage untyped as
//! an [`AbiStage`] that states its kind; [`LibraryStage::new`] accepts it only as that kind, and
//! a `LibraryStage<K>` implements only `StageOf<K>`:
//!
//! ```
//! fn is_perception<T: socnav_core::kind::StageOf<socnav_core::kind::Perception>>() {}
//! is_perception::<socnav_core::abi::LibraryStage<socnav_core::kind::Perception>>();
//! ```
//!
//! ```compile_fail
//! fn is_perception<T: socnav_core::kind::StageOf<socnav_core::kind::Perception>>() {}
//! is_perception::<socnav_core::abi::LibraryStage<socnav_core::kind::Forecaster>>();
//! ```

use std::ffi::c_void;
use std::marker::PhantomData;

use super::BoardRefs;
use crate::kind::{Board, Kind, StageOf};
use crate::stage::{StageError, StageKind};

/// A stage behind the plugin C ABI, seen untyped.
///
/// # Safety
/// [`Self::kind`] must be the kind the library declared: `step` hands its output pointer to
/// the library as that kind's output message.
pub unsafe trait AbiStage: Send {
    /// The kind the library declared.
    fn kind(&self) -> StageKind;
    /// The plugin's name.
    fn name(&self) -> &str;
    /// Starts a new episode.
    fn reset(&mut self);
    /// One tick.
    ///
    /// # Safety
    /// `output` must point to a valid, exclusively borrowed output message of
    /// [`Self::kind`]; `board`'s pointers must be valid for the call.
    unsafe fn step(&mut self, board: &BoardRefs, output: *mut c_void) -> Result<(), StageError>;
}

/// A library stage usable as kind `K` only.
pub struct LibraryStage<K: Kind> {
    inner: Box<dyn AbiStage>,
    kind: PhantomData<K>,
}

impl<K: Kind> LibraryStage<K> {
    /// Accepts `inner` as a stage of kind `K`; the kind it declares instead, if it does not
    /// declare `K`.
    pub fn new(inner: Box<dyn AbiStage>) -> Result<Self, StageKind> {
        match inner.kind() {
            k if k == K::KIND => Ok(Self { inner, kind: PhantomData }),
            other => Err(other),
        }
    }

    /// The plugin's name.
    pub fn name(&self) -> &str {
        self.inner.name()
    }
}

impl<K: Kind> std::fmt::Debug for LibraryStage<K> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LibraryStage").field("kind", &K::KIND).field("plugin", &self.name()).finish()
    }
}

impl<K: Kind> StageOf<K> for LibraryStage<K> {
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn step(&mut self, board: &Board<'_>, out: &mut K::Output) -> Result<(), StageError> {
        let refs = BoardRefs::of(board);
        // SAFETY: `new` checked that the library declares `K`, whose output `out` is; the
        // board's references outlive the call.
        unsafe { self.inner.step(&refs, out as *mut K::Output as *mut c_void) }
    }
}
