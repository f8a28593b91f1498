//! The `teb` planner built as a shared library:
//! `cargo build --release -p socnav-planner-teb --examples`.

socnav_core::export_plugin!(kinematic, "teb", socnav_planner_teb::TebPlanner::from_config);
