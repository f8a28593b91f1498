//! socnav-builtins: [`builtin_registry`], every plugin compiled into socnav plus the loader
//! for `library = "…"` stages. A library crate of its own so that the gym, the tests and
//! embedding programs get the registry without the command-line tool (clap, plotters).
#![warn(missing_docs)]

use socnav_core::Registry;

/// Every plugin compiled into socnav, plus the loader for `library = "…"` stages.
pub fn builtin_registry() -> Registry {
    let mut r = Registry::new();
    socnav_plugin_host::install(&mut r);
    socnav_perception_groundtruth::register(&mut r);
    socnav_perception_lidar::register(&mut r);
    socnav_forecast_cv::register(&mut r);
    socnav_forecast_lstm::register(&mut r);
    socnav_social_goal::register(&mut r);
    socnav_social_cnp::register(&mut r);
    socnav_social_expert::register(&mut r);
    socnav_planner_dwa::register(&mut r);
    socnav_planner_crowd::register(&mut r);
    socnav_planner_teb::register(&mut r);
    r
}

#[cfg(test)]
mod tests {
    use socnav_core::StageKind;

    #[test]
    fn every_kind_has_its_built_in_plugins() {
        let r = super::builtin_registry();
        let names = |k| r.names(k);
        assert_eq!(names(StageKind::Perception), ["groundtruth", "lidar"]);
        assert!(names(StageKind::Forecaster).contains(&"constant-velocity".to_owned()));
        assert!(names(StageKind::Social).contains(&"goal".to_owned()));
        assert!(names(StageKind::Kinematic).contains(&"dwa".to_owned()));
    }
}
