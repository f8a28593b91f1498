//! `socnav plugins`: every registered plugin, by stage, with its parameters and defaults.

use std::process::ExitCode;

use socnav_core::StageKind;

/// Runs `socnav plugins`.
pub fn run() -> anyhow::Result<ExitCode> {
    let registry = socnav_cli::builtin_registry();
    for kind in StageKind::ALL {
        println!("[{}]", kind.table_name());
        for info in registry.infos(kind) {
            println!("  plugin = \"{}\"    # {}", info.name, info.summary);
            for line in info.defaults_toml.lines() {
                println!("    {line}");
            }
        }
        println!();
    }
    Ok(ExitCode::SUCCESS)
}
