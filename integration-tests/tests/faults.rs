//! A stage that fails, panics or emits NaN stops the robot with a reported error; the episode
//! (and the process) carry on.

mod common;

use common::config;
use socnav_core::kind;
use socnav_core::{
    Executor, Forecast, Forecaster, KinematicInput, KinematicPlanner, PipelineConfig, PluginInfo, RobotState,
    StageError, Tracks, VelocityCmd,
};
use socnav_sim::episode::{run_episode, EpisodeOptions};

/// Panics on its third call.
struct PanicsOnThirdTick(u32);

impl Forecaster for PanicsOnThirdTick {
    fn forecast(&mut self, _r: &RobotState, _t: &Tracks, _out: &mut Forecast) -> Result<(), StageError> {
        self.0 += 1;
        if self.0 == 3 {
            panic!("tick three is cursed");
        }
        Ok(())
    }
}

/// Drives forward, but answers NaN on every tick from the fifth on.
struct NanFromFifthTick(u32);

impl KinematicPlanner for NanFromFifthTick {
    fn command(&mut self, _i: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        self.0 += 1;
        *out =
            if self.0 >= 5 { VelocityCmd::unicycle(f64::NAN, 0.0) } else { VelocityCmd::unicycle(0.8, 0.0) };
        Ok(())
    }
}

#[derive(serde::Serialize, Default)]
struct NoParams {}

fn executor_with(edit: &str) -> Executor {
    let mut registry = socnav_cli::builtin_registry();
    registry.add::<kind::Forecaster>(PluginInfo::new::<NoParams>("test-panics", "test"), |_| {
        Ok(Box::new(PanicsOnThirdTick(0)))
    });
    registry.add::<kind::Kinematic>(PluginInfo::new::<NoParams>("test-nan", "test"), |_| {
        Ok(Box::new(NanFromFifthTick(0)))
    });
    let text = std::fs::read_to_string(config("pipelines/default.toml")).unwrap();
    let text = match edit {
        "panic" => text.replace(
            "plugin = \"constant-velocity\"\nhorizon_s = 4.8\ndt_s = 0.4",
            "plugin = \"test-panics\"",
        ),
        "nan" => {
            let start = text.find("[kinematic]").unwrap();
            format!("{}[kinematic]\nplugin = \"test-nan\"\n", &text[..start])
        }
        _ => unreachable!(),
    };
    let cfg = PipelineConfig::parse(std::path::Path::new("faulty.toml"), &text).unwrap();
    Executor::from_config(&cfg, &registry).unwrap()
}

#[test]
fn panicking_stage_stops_the_robot_and_is_reported() {
    let scenario = socnav_sim::Scenario::load(&config("scenarios/frontal_approach.toml")).unwrap();
    let mut exec = executor_with("panic");
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert_eq!(o.faults.len(), 1, "{:?}", o.faults);
    assert!(
        o.faults[0].message.contains("forecaster stage panicked: tick three is cursed"),
        "{:?}",
        o.faults
    );
    let faulty = o.recording.frames.iter().find(|f| f.fault.is_some()).unwrap();
    assert_eq!(faulty.cmd, [0.0, 0.0, 0.0], "zero velocity on the faulty tick");
    assert!(o.metrics.success, "the pipeline recovers on the next tick: {:?}", o.metrics);
}

#[test]
fn nan_command_stops_the_robot_and_is_reported() {
    let scenario = socnav_sim::Scenario::load(&config("scenarios/frontal_approach.toml")).unwrap();
    let mut exec = executor_with("nan");
    let o = run_episode(&scenario, &mut exec, EpisodeOptions { seed: 1 }).unwrap();
    assert!(!o.faults.is_empty());
    assert!(
        o.faults[0].message.contains("kinematic stage produced a non-finite value in `cmd`"),
        "{:?}",
        o.faults[0]
    );
    // After the faults begin the robot decelerates to a stop and stays put.
    let last = o.recording.frames.last().unwrap();
    assert_eq!(last.cmd, [0.0, 0.0, 0.0]);
    assert!(last.robot.vx.abs() < 1e-9 && last.robot.vy.abs() < 1e-9);
    assert!(o.metrics.timeout && !o.metrics.success);
    assert!(o.recording.frames.iter().all(|f| f.robot.x.is_finite() && f.robot.y.is_finite()));
}
