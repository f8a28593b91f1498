//! One module per subcommand.

pub mod bench;
pub mod demo;
pub mod plugins;
pub mod run;
