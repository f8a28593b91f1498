//! `socnav plugins [--library PATH]…`: every registered plugin, by stage, with its parameters
//! and defaults; and each given plugin library, once loaded and checked as a pipeline would.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use socnav_core::StageKind;

/// Arguments of `socnav plugins`.
#[derive(Args)]
pub struct PluginsArgs {
    /// A plugin library (`.so`) to load and list as well (repeatable). Libraries carry no
    /// parameter table across the ABI; their authors document it.
    #[arg(long)]
    pub library: Vec<PathBuf>,
}

/// Runs `socnav plugins`.
pub fn run(a: PluginsArgs) -> anyhow::Result<ExitCode> {
    let mut libraries = Vec::new();
    for path in &a.library {
        let loaded = socnav_plugin_host::load_declaration(path).map_err(anyhow::Error::msg)?;
        let kind = socnav_core::abi::kind_from_code(loaded.declaration.stage_kind)
            .ok_or_else(|| anyhow::anyhow!("{}: unknown stage kind", path.display()))?;
        libraries.push((kind, loaded.name, path));
    }
    let registry = socnav_cli::builtin_registry();
    for kind in StageKind::ALL {
        println!("[{}]", kind.table_name());
        for info in registry.infos(kind) {
            println!("  plugin = \"{}\"    # {}", info.name, info.summary);
            for line in info.defaults_toml.lines() {
                println!("    {line}");
            }
        }
        for (_, name, path) in libraries.iter().filter(|(k, _, _)| *k == kind) {
            println!(
                "  library = {:?}    # plugin \"{name}\" (loaded; ABI and layout match)",
                path.display().to_string()
            );
        }
        println!();
    }
    Ok(ExitCode::SUCCESS)
}
