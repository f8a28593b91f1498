//! One module per subcommand.

pub mod ablate;
pub mod bench;
pub mod convert;
pub mod demo;
pub mod demos;
pub mod eval;
pub mod forecast_eval;
pub mod launch;
pub mod merge;
pub mod node;
pub mod perception_eval;
pub mod plugins;
pub mod render;
pub mod run;
pub mod sim_node;
pub mod slurm;
