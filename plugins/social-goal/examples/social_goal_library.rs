//! The `goal` plugin built as a shared library, loadable with
//! `library = "…/libsocial_goal_library.so"`: `cargo build --release -p socnav-social-goal --examples`.
//! The conformance tests compare it with the compiled-in plugin.

socnav_core::export_plugin!(social, "goal", socnav_social_goal::GoalPlanner::from_config);
