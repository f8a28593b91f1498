//! The `lstm` plugin built as a shared library, loadable with
//! `library = "…/libforecast_lstm_library.so"`: `cargo build --release -p socnav-forecast-lstm --examples`.

socnav_core::export_plugin!(forecaster, "lstm", socnav_forecast_lstm::LstmForecaster::from_config);
