//! socnav-plugin-host: stages from shared libraries.
//!
//! [`install`] gives a [`Registry`] the ability to build any stage whose table says
//! `library = "path/libname.so"` instead of `plugin = "name"`. Before calling anything in the
//! library the host checks, in order: the file exists, is a complete ELF shared object (a
//! truncated file would otherwise pass `dlopen` and kill the process with SIGBUS), loads, it exports
//! `socnav_plugin_declaration`, its ABI version equals ours, its message-layout hash equals
//! ours, and it implements the stage kind of the table it is in. Libraries stay loaded for the
//! life of the process (they are never unloaded, so no code or static can vanish under a live
//! stage). A library stage ([`adapters::DynStage`]) reaches the executor as a
//! [`LibraryStage<K>`](socnav_core::abi::LibraryStage) of its declared kind only, so the executor
//! cannot tell it from a compiled-in one and nothing can call it as another kind.
#![warn(missing_docs)]

pub mod adapters;
#[cfg(target_os = "linux")]
mod elf_check;
mod library;

pub use library::{load_declaration, LoadedPlugin};

use adapters::DynStage;
use socnav_core::abi::AbiStage;
use socnav_core::{ConfigError, LibraryLoader, Registry, StageConfig, StageKind};

/// The [`LibraryLoader`] backed by `libloading`.
#[derive(Debug, Default)]
pub struct DylibLoader;

impl LibraryLoader for DylibLoader {
    fn load(&self, cfg: &StageConfig, kind: StageKind) -> Result<Box<dyn AbiStage>, ConfigError> {
        Ok(Box::new(DynStage::create(cfg, kind)?))
    }
}

/// Lets `registry` build `library = "…"` stages.
pub fn install(registry: &mut Registry) {
    registry.set_library_loader(Box::new(DylibLoader));
}
