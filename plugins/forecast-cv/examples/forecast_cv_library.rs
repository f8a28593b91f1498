//! The `constant-velocity` plugin built as a shared library, loadable with
//! `library = "…/libforecast_cv_library.so"`: `cargo build --release -p socnav-forecast-cv --examples`.
//! The conformance tests compare it with the compiled-in plugin.

socnav_core::export_plugin!(
    forecaster,
    "constant-velocity",
    socnav_forecast_cv::ConstantVelocityForecaster::from_config
);
