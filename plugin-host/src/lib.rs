//! socnav-plugin-host: stages from shared libraries.
//!
//! [`install`] gives a [`Registry`] the ability to build any stage whose table says
//! `library = "path/libname.so"` instead of `plugin = "name"`. Before calling anything in the
//! library the host checks, in order: the file exists, is a complete ELF shared object (a
//! truncated file would otherwise pass `dlopen` and kill the process with SIGBUS), loads, it exports
//! `socnav_plugin_declaration`, its ABI version equals ours, its message-layout hash equals
//! ours, and it implements the stage kind of the table it is in. Libraries stay loaded for the
//! life of the process (they are never unloaded, so no code or static can vanish under a live
//! stage). A library stage ([`adapters::LibraryStage`]) implements the ordinary trait of its own
//! kind only, so the executor cannot tell it from a compiled-in one and nothing can call it as
//! another kind.
#![warn(missing_docs)]

pub mod adapters;
#[cfg(target_os = "linux")]
mod elf_check;
mod library;

pub use library::{load_declaration, LoadedPlugin};

use adapters::{AsForecaster, AsKinematic, AsPerception, AsSocial, LibraryStage};
use socnav_core::{
    ConfigError, Forecaster, KinematicPlanner, LibraryLoader, Perception, Registry, SocialPlanner,
    StageConfig,
};

/// The [`LibraryLoader`] backed by `libloading`.
#[derive(Debug, Default)]
pub struct DylibLoader;

impl LibraryLoader for DylibLoader {
    fn perception(&self, cfg: &StageConfig) -> Result<Box<dyn Perception>, ConfigError> {
        Ok(Box::new(LibraryStage::<AsPerception>::create(cfg)?))
    }
    fn forecaster(&self, cfg: &StageConfig) -> Result<Box<dyn Forecaster>, ConfigError> {
        Ok(Box::new(LibraryStage::<AsForecaster>::create(cfg)?))
    }
    fn social(&self, cfg: &StageConfig) -> Result<Box<dyn SocialPlanner>, ConfigError> {
        Ok(Box::new(LibraryStage::<AsSocial>::create(cfg)?))
    }
    fn kinematic(&self, cfg: &StageConfig) -> Result<Box<dyn KinematicPlanner>, ConfigError> {
        Ok(Box::new(LibraryStage::<AsKinematic>::create(cfg)?))
    }
}

/// Lets `registry` build `library = "…"` stages.
pub fn install(registry: &mut Registry) {
    registry.set_library_loader(Box::new(DylibLoader));
}
