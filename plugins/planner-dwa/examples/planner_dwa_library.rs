//! The `dwa` plugin built as a shared library, loadable with
//! `library = "…/libplanner_dwa_library.so"`: `cargo build --release -p socnav-planner-dwa --examples`.
//! The conformance tests compare it with the compiled-in plugin.

socnav_core::export_plugin!(kinematic, "dwa", socnav_planner_dwa::DwaPlanner::from_config);
