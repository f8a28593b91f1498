//! The `groundtruth` plugin built as a shared library, loadable with
//! `library = "…/libperception_groundtruth_library.so"`: `cargo build --release -p socnav-perception-groundtruth --examples`.
//! The conformance tests compare it with the compiled-in plugin.

socnav_core::export_plugin!(
    perception,
    "groundtruth",
    socnav_perception_groundtruth::GroundTruthPerception::from_config
);
