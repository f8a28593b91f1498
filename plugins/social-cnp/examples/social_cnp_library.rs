//! The `cnn-cnp` plugin built as a shared library, loadable with
//! `library = "…/libsocial_cnp_library.so"`: `cargo build --release -p socnav-social-cnp --examples`.

socnav_core::export_plugin!(social, "cnn-cnp", socnav_social_cnp::CnpPlanner::from_config);
