//! The `lidar` perception plugin built as a shared library:
//! `cargo build --release -p socnav-perception-lidar --examples`.

socnav_core::export_plugin!(perception, "lidar", socnav_perception_lidar::LidarPerception::from_config);
