//! [`Registry`]: named factories for each stage kind.
//!
//! Each plugin crate exposes `pub fn register(r: &mut Registry)`; a binary calls the ones it
//! wants. A factory receives the stage's [`StageConfig`] and returns the ready stage or a
//! [`ConfigError`] that names file, line and key.

use std::any::Any;
use std::collections::BTreeMap;

use crate::abi::{AbiStage, LibraryStage};
use crate::config::{ConfigError, StageConfig};
use crate::kind::{Kind, StageOf};
use crate::stage::StageKind;

/// Builds a stage of kind `K` from its configuration.
pub type Factory<K> = Box<dyn Fn(&StageConfig) -> Result<Box<dyn StageOf<K>>, ConfigError> + Send + Sync>;

/// What `socnav plugins` shows about a plugin.
#[derive(Clone, Debug)]
pub struct PluginInfo {
    /// Registry name, used as `plugin = "name"`.
    pub name: String,
    /// One line on what it does.
    pub summary: String,
    /// Its parameters with their defaults, as a TOML table body.
    pub defaults_toml: String,
    /// Whether the stage reads the laser scan (a perception stage the observation's, a
    /// kinematic planner its input's). A simulator skips the ray casting in a pipeline where no
    /// stage does. True unless the plugin says otherwise ([`Self::without_scan`]), and for
    /// every plugin loaded from a library.
    pub reads_scan: bool,
}

impl PluginInfo {
    /// Describes a plugin whose parameters are the `Default` of `P`.
    pub fn new<P: serde::Serialize + Default>(name: &str, summary: &str) -> Self {
        let defaults_toml = toml::to_string(&P::default())
            .unwrap_or_else(|e| format!("# defaults could not be rendered: {e}\n"));
        Self { name: name.to_owned(), summary: summary.to_owned(), defaults_toml, reads_scan: true }
    }

    /// The same, for a stage that never reads the laser scan.
    pub fn without_scan(mut self) -> Self {
        self.reads_scan = false;
        self
    }
}

/// A factory as stored: a [`Factory`] of the entry's own kind, behind `Any` so that one table
/// holds all four kinds.
struct Entry {
    info: PluginInfo,
    factory: Box<dyn Any + Send + Sync>,
}

/// Builds stages from shared libraries (`library = "…"` in a stage table). The host crate
/// `socnav-plugin-host` implements it; `core` itself never opens a library.
pub trait LibraryLoader: Send + Sync {
    /// Loads the library `cfg.library()`, checks that it implements `kind`, and creates its
    /// stage with the table's parameters.
    fn load(&self, cfg: &StageConfig, kind: StageKind) -> Result<Box<dyn AbiStage>, ConfigError>;
}

/// Named plugin factories for the four stage kinds, and optionally a loader for plugin
/// libraries.
#[derive(Default)]
pub struct Registry {
    entries: BTreeMap<(StageKind, String), Entry>,
    loader: Option<Box<dyn LibraryLoader>>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers a factory of kind `K` under `info.name`, replacing any earlier one of that
    /// kind and name. The factory returns the stage as its kind's trait object:
    ///
    /// ```
    /// # use socnav_core::{kind, Forecaster, Forecast, PluginInfo, Registry, RobotState, StageError, Tracks};
    /// struct Still;
    /// impl Forecaster for Still {
    ///     fn forecast(&mut self, _: &RobotState, _: &Tracks, _: &mut Forecast) -> Result<(), StageError> {
    ///         Ok(())
    ///     }
    /// }
    /// let mut r = Registry::new();
    /// r.add::<kind::Forecaster>(PluginInfo::new::<()>("still", "never moves"), |_cfg| Ok(Box::new(Still)));
    /// assert_eq!(r.names(socnav_core::StageKind::Forecaster), ["still"]);
    /// ```
    pub fn add<K: Kind>(
        &mut self,
        info: PluginInfo,
        factory: impl Fn(&StageConfig) -> Result<Box<dyn StageOf<K>>, ConfigError> + Send + Sync + 'static,
    ) {
        let factory: Factory<K> = Box::new(factory);
        self.entries.insert((K::KIND, info.name.clone()), Entry { info, factory: Box::new(factory) });
    }

    /// Builds the stage of kind `K` that `cfg` names — a registered plugin, or a plugin library
    /// through the loader — or explains which names exist.
    pub fn build<K: Kind>(&self, cfg: &StageConfig) -> Result<Box<dyn StageOf<K>>, ConfigError> {
        if cfg.library().is_some() {
            let loader = self.loader.as_ref().ok_or_else(|| {
                cfg.library_error("this program cannot load plugin libraries (no loader installed)")
            })?;
            let stage = LibraryStage::<K>::new(loader.load(cfg, K::KIND)?)
                .map_err(|declared| cfg.library_error(format!("the loader returned a {declared} stage")))?;
            return Ok(Box::new(stage));
        }
        let factory = self
            .entries
            .get(&(K::KIND, cfg.plugin().to_owned()))
            .and_then(|e| e.factory.downcast_ref::<Factory<K>>())
            .ok_or_else(|| cfg.unknown_plugin(self.names(K::KIND)))?;
        factory(cfg)
    }

    /// Installs the loader used for `library = "…"` stages.
    pub fn set_library_loader(&mut self, loader: Box<dyn LibraryLoader>) {
        self.loader = Some(loader);
    }

    /// Registered names for a stage kind, sorted.
    pub fn names(&self, kind: StageKind) -> Vec<String> {
        self.infos(kind).into_iter().map(|i| i.name.clone()).collect()
    }

    /// Whether a stage of `pipeline` reads the laser scan: its perception or its kinematic
    /// planner (the two stages given it), unless both are built-ins that say they do not.
    pub fn reads_scan(&self, pipeline: &crate::PipelineConfig) -> bool {
        let reads = |cfg: &StageConfig| {
            cfg.library().is_some() || self.info(cfg.kind(), cfg.plugin()).is_none_or(|i| i.reads_scan)
        };
        reads(&pipeline.perception) || reads(&pipeline.kinematic)
    }

    /// The registered plugin `name` of `kind`.
    pub fn info(&self, kind: StageKind, name: &str) -> Option<&PluginInfo> {
        self.entries.get(&(kind, name.to_owned())).map(|e| &e.info)
    }

    /// Registered plugins of a stage kind, sorted by name.
    pub fn infos(&self, kind: StageKind) -> Vec<&PluginInfo> {
        self.entries.iter().filter(|((k, _), _)| *k == kind).map(|(_, e)| &e.info).collect()
    }
}
