//! [`Registry`]: named factories for each stage kind.
//!
//! Each plugin crate exposes `pub fn register(r: &mut Registry)`; a binary calls the ones it
//! wants. A factory receives the stage's [`StageConfig`] and returns the ready stage or a
//! [`ConfigError`] that names file, line and key.

use std::collections::BTreeMap;

use crate::config::{ConfigError, StageConfig};
use crate::stage::{Forecaster, KinematicPlanner, Perception, SocialPlanner, StageKind};

/// Builds a stage from its configuration.
pub type Factory<T> = Box<dyn Fn(&StageConfig) -> Result<Box<T>, ConfigError> + Send + Sync>;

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

struct Entry<T: ?Sized> {
    info: PluginInfo,
    factory: Factory<T>,
}

/// Builds stages from shared libraries (`library = "…"` in a stage table). The host crate
/// `socnav-plugin-host` implements it; `core` itself never opens a library.
pub trait LibraryLoader: Send + Sync {
    /// A perception stage from the library `cfg.library()`.
    fn perception(&self, cfg: &StageConfig) -> Result<Box<dyn Perception>, ConfigError>;
    /// A forecaster from the library.
    fn forecaster(&self, cfg: &StageConfig) -> Result<Box<dyn Forecaster>, ConfigError>;
    /// A social planner from the library.
    fn social(&self, cfg: &StageConfig) -> Result<Box<dyn SocialPlanner>, ConfigError>;
    /// A kinematic planner from the library.
    fn kinematic(&self, cfg: &StageConfig) -> Result<Box<dyn KinematicPlanner>, ConfigError>;
}

/// Named plugin factories for the four stage kinds, and optionally a loader for plugin
/// libraries.
#[derive(Default)]
pub struct Registry {
    perception: BTreeMap<String, Entry<dyn Perception>>,
    forecaster: BTreeMap<String, Entry<dyn Forecaster>>,
    social: BTreeMap<String, Entry<dyn SocialPlanner>>,
    kinematic: BTreeMap<String, Entry<dyn KinematicPlanner>>,
    loader: Option<Box<dyn LibraryLoader>>,
}

macro_rules! stage_accessors {
    ($add:ident, $build:ident, $field:ident, $trait:ident, $kind:expr, $load:ident) => {
        /// Registers a factory under `info.name`, replacing any earlier one of that name.
        pub fn $add(
            &mut self,
            info: PluginInfo,
            factory: impl Fn(&StageConfig) -> Result<Box<dyn $trait>, ConfigError> + Send + Sync + 'static,
        ) {
            self.$field.insert(info.name.clone(), Entry { info, factory: Box::new(factory) });
        }

        /// Builds the plugin the stage config names, or explains which names exist.
        pub fn $build(&self, cfg: &StageConfig) -> Result<Box<dyn $trait>, ConfigError> {
            if cfg.library().is_some() {
                return match &self.loader {
                    Some(l) => l.$load(cfg),
                    None => {
                        Err(cfg
                            .library_error("this program cannot load plugin libraries (no loader installed)"))
                    }
                };
            }
            match self.$field.get(cfg.plugin()) {
                Some(e) => (e.factory)(cfg),
                None => Err(cfg.unknown_plugin(self.names($kind))),
            }
        }
    };
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    stage_accessors!(
        add_perception,
        build_perception,
        perception,
        Perception,
        StageKind::Perception,
        perception
    );
    stage_accessors!(
        add_forecaster,
        build_forecaster,
        forecaster,
        Forecaster,
        StageKind::Forecaster,
        forecaster
    );
    stage_accessors!(add_social, build_social, social, SocialPlanner, StageKind::Social, social);
    stage_accessors!(
        add_kinematic,
        build_kinematic,
        kinematic,
        KinematicPlanner,
        StageKind::Kinematic,
        kinematic
    );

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
        let reads = |cfg: &StageConfig, entries: &dyn Fn(&str) -> Option<bool>| {
            cfg.library().is_some() || entries(cfg.plugin()).unwrap_or(true)
        };
        reads(&pipeline.perception, &|n| self.perception.get(n).map(|e| e.info.reads_scan))
            || reads(&pipeline.kinematic, &|n| self.kinematic.get(n).map(|e| e.info.reads_scan))
    }

    /// Registered plugins of a stage kind, sorted by name.
    pub fn infos(&self, kind: StageKind) -> Vec<&PluginInfo> {
        match kind {
            StageKind::Perception => self.perception.values().map(|e| &e.info).collect(),
            StageKind::Forecaster => self.forecaster.values().map(|e| &e.info).collect(),
            StageKind::Social => self.social.values().map(|e| &e.info).collect(),
            StageKind::Kinematic => self.kinematic.values().map(|e| &e.info).collect(),
        }
    }
}
