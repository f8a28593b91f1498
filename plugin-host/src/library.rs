//! Opening a plugin library and checking its declaration before anything in it is called.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use socnav_core::abi::{self, PluginDeclaration};
use socnav_core::{ConfigError, StageConfig, StageKind};

/// A checked declaration from a library that stays loaded for the life of the process.
#[derive(Clone, Copy, Debug)]
pub struct LoadedPlugin {
    /// The declaration (points into the library, which is never unloaded).
    pub declaration: &'static PluginDeclaration,
    /// The plugin's name.
    pub name: &'static str,
}

/// Libraries opened so far, by canonical path; leaked on purpose (never unloaded).
fn opened() -> &'static Mutex<HashMap<PathBuf, &'static libloading::Library>> {
    static OPENED: OnceLock<Mutex<HashMap<PathBuf, &'static libloading::Library>>> = OnceLock::new();
    OPENED.get_or_init(Default::default)
}

fn open(path: &Path) -> Result<&'static libloading::Library, String> {
    if !path.exists() {
        return Err(format!("plugin library {} does not exist", path.display()));
    }
    let canonical = path.canonicalize().map_err(|e| format!("{}: {e}", path.display()))?;
    let mut map = opened().lock().unwrap_or_else(|p| p.into_inner());
    if let Some(lib) = map.get(&canonical) {
        return Ok(lib);
    }
    #[cfg(target_os = "linux")]
    crate::elf_check::check_shared_object(&canonical)?;
    // SAFETY: loading a library runs its initialisers; socnav plugins are Rust cdylibs built
    // with export_plugin!, and anything else is rejected below before any of its functions is
    // called. Initialisers of arbitrary libraries are the user's responsibility, as with any
    // plugin system.
    let lib = unsafe { libloading::Library::new(&canonical) }
        .map_err(|e| format!("cannot load plugin library {}: {e}", path.display()))?;
    let lib: &'static libloading::Library = Box::leak(Box::new(lib));
    map.insert(canonical, lib);
    Ok(lib)
}

/// Opens `path` and returns its checked declaration.
pub fn load_declaration(path: &Path) -> Result<LoadedPlugin, String> {
    let lib = open(path)?;
    let symbol_name =
        String::from_utf8_lossy(&abi::DECLARATION_SYMBOL[..abi::DECLARATION_SYMBOL.len() - 1]).into_owned();
    // SAFETY: the symbol, if present, is `extern "C" fn() -> *const PluginDeclaration` by the
    // contract of export_plugin!; its absence is reported.
    let get: libloading::Symbol<'static, unsafe extern "C" fn() -> *const PluginDeclaration> = unsafe {
        lib.get(abi::DECLARATION_SYMBOL)
    }
    .map_err(|_| format!("{} is not a socnav plugin: it does not export `{symbol_name}`", path.display()))?;
    // SAFETY: calling the exported function; it returns a pointer to a static.
    let ptr = unsafe { get() };
    if ptr.is_null() {
        return Err(format!("{}: `{symbol_name}` returned null", path.display()));
    }
    // Read the two leading fields first: they have the same place in every ABI version.
    // SAFETY: every declaration starts with `abi_version: u32`, and a u64 hash at offset 8.
    let (version, hash) = unsafe {
        let base = ptr as *const u8;
        (std::ptr::read_unaligned(base as *const u32), std::ptr::read_unaligned(base.add(8) as *const u64))
    };
    if version != abi::ABI_VERSION {
        return Err(format!(
            "{}: plugin ABI version {version}, but this socnav speaks version {}; rebuild the plugin against this socnav-core",
            path.display(),
            abi::ABI_VERSION
        ));
    }
    if hash != abi::LAYOUT_HASH {
        return Err(format!(
            "{}: message layout hash {hash:#018x} differs from this socnav's {:#018x}; the plugin was built against a socnav-core whose messages differ — rebuild it",
            path.display(),
            abi::LAYOUT_HASH
        ));
    }
    // SAFETY: version and layout match ours, so the whole declaration has our layout.
    let declaration: &'static PluginDeclaration = unsafe { &*ptr };
    if declaration.panic_strategy != abi::PANIC_UNWIND {
        return Err(format!(
            "{} was built with `panic = \"abort\"`: a panic in it would abort this whole process instead of being reported as a stage fault; rebuild it with the default `panic = \"unwind\"` (remove `panic = \"abort\"` from its Cargo profile)",
            path.display()
        ));
    }
    // SAFETY: the name is a static string of the loaded (never unloaded) library.
    let name = unsafe { declaration.name.as_str() };
    Ok(LoadedPlugin { declaration, name })
}

impl LoadedPlugin {
    /// Loads the library of a `library = "…"` stage and checks it implements `kind`.
    pub fn for_stage(cfg: &StageConfig, kind: StageKind) -> Result<Self, ConfigError> {
        let path = cfg.library().ok_or_else(|| cfg.library_error("no `library` given"))?;
        let loaded = load_declaration(path).map_err(|m| cfg.library_error(m))?;
        match abi::kind_from_code(loaded.declaration.stage_kind) {
            Some(k) if k == kind => Ok(loaded),
            Some(k) => Err(cfg.library_error(format!(
                "{} provides a {k} plugin (\"{}\"), but it is configured in [{}]",
                path.display(),
                loaded.name,
                kind.table_name()
            ))),
            None => Err(cfg.library_error(format!(
                "{} declares unknown stage kind code {}",
                path.display(),
                loaded.declaration.stage_kind
            ))),
        }
    }
}
