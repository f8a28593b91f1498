//! The executor's fault containment, tick by tick.

use super::*;
use crate::messages::{ForecastPoint, Tracks};
use crate::stage::{Forecaster, KinematicInput, KinematicPlanner, Perception, SocialInput, SocialPlanner};
use crate::{Pose2, RobotState, Vec2};

struct Copy;
impl Perception for Copy {
    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError> {
        out.tracks = obs.ground_truth_agents;
        Ok(())
    }
}

#[derive(Clone, Copy)]
enum Mode {
    Good,
    Panic,
    Error,
    NaN,
}

struct Fore(Mode);
impl Forecaster for Fore {
    fn forecast(&mut self, _r: &RobotState, t: &Tracks, out: &mut Forecast) -> Result<(), StageError> {
        match self.0 {
            Mode::Panic => panic!("forecaster exploded"),
            Mode::Error => Err(StageError::Failed("model file vanished".into())),
            Mode::NaN => {
                out.dt_s = 0.4;
                let a = out.push_agent(1, Vec2::ZERO, 0.3)?;
                a.push(ForecastPoint { position: Vec2::new(f64::NAN, 0.0), sigma_m: 0.1 })?;
                Ok(())
            }
            Mode::Good => {
                for a in t.as_slice() {
                    out.push_agent(a.id, a.position, a.radius_m)?;
                }
                Ok(())
            }
        }
    }
}

struct Straight;
impl SocialPlanner for Straight {
    fn plan(&mut self, _i: &SocialInput<'_>, _out: &mut LocalPlan) -> Result<(), StageError> {
        Ok(())
    }
}

struct Go;
impl KinematicPlanner for Go {
    fn command(&mut self, _i: &KinematicInput<'_>, out: &mut VelocityCmd) -> Result<(), StageError> {
        *out = VelocityCmd::unicycle(0.5, 0.1);
        Ok(())
    }
}

fn exec(mode: Mode) -> Executor {
    Executor::new(Pipeline {
        info: PipelineInfo { name: "t".into(), rate_hz: 10.0 },
        perception: Box::new(Copy),
        forecaster: Box::new(Fore(mode)),
        social: Box::new(Straight),
        kinematic: Box::new(Go),
    })
}

fn obs() -> Box<Observation> {
    let mut o = Box::<Observation>::default();
    o.robot = RobotState {
        pose: Pose2::new(0.0, 0.0, 0.0),
        goal: Vec2::new(1.0, 0.0),
        radius_m: 0.3,
        ..Default::default()
    };
    o
}

#[test]
fn healthy_pipeline_passes_the_command_through() {
    let mut e = exec(Mode::Good);
    let r = e.tick(&obs());
    assert_eq!(r.fault, None);
    assert_eq!(r.cmd, VelocityCmd::unicycle(0.5, 0.1));
    assert_eq!(e.timings()[StageKind::Kinematic.index()].calls, 1);
}

#[test]
fn stage_timing_off_reads_no_clock_and_changes_nothing_else() {
    let (mut timed, mut untimed) = (exec(Mode::Good), exec(Mode::Good));
    untimed.set_stage_timing(false);
    for _ in 0..3 {
        assert_eq!(timed.tick(&obs()), untimed.tick(&obs()));
    }
    assert!(timed.timings().iter().all(|t| t.calls == 3));
    assert_eq!(untimed.timings(), &[StageTiming::default(); 4]);
    // Faults are still contained and reported.
    let mut failing = exec(Mode::Panic);
    failing.set_stage_timing(false);
    assert!(failing.tick(&obs()).fault.is_some_and(|f| f.to_string().contains("forecaster exploded")));
    untimed.set_stage_timing(true);
    untimed.tick(&obs());
    assert_eq!(untimed.timings()[StageKind::Social.index()].calls, 1);
}

#[test]
fn panic_stops_the_robot_with_the_message() {
    let mut e = exec(Mode::Panic);
    let r = e.tick(&obs());
    assert_eq!(r.cmd, VelocityCmd::ZERO);
    let f = r.fault.unwrap();
    assert_eq!(f.stage, StageKind::Forecaster);
    assert_eq!(f.to_string(), "forecaster stage panicked: forecaster exploded");
    // The executor keeps working on the next tick.
    assert!(e.tick(&obs()).fault.is_some());
}

#[test]
fn error_and_nan_output_stop_the_robot() {
    let r = exec(Mode::Error).tick(&obs());
    assert_eq!(r.cmd, VelocityCmd::ZERO);
    assert!(r.fault.unwrap().to_string().contains("model file vanished"));
    let r = exec(Mode::NaN).tick(&obs());
    assert_eq!(r.cmd, VelocityCmd::ZERO);
    assert_eq!(
        r.fault.unwrap().to_string(),
        "forecaster stage produced a non-finite value in `forecast.position`"
    );
}

#[test]
fn non_finite_robot_state_is_refused_before_any_stage_runs() {
    let mut e = exec(Mode::Good);
    let mut o = obs();
    o.robot.pose.position.x = f64::INFINITY;
    let r = e.tick(&o);
    assert_eq!(r.cmd, VelocityCmd::ZERO);
    assert_eq!(r.fault.unwrap().to_string(), "perception stage was given a non-finite value in `robot.pose`");
    assert_eq!(e.timings()[StageKind::Perception.index()].calls, 0);
}

#[test]
fn a_panic_in_reset_is_a_fault_on_every_tick_until_a_reset_succeeds() {
    struct BadReset(bool);
    impl SocialPlanner for BadReset {
        fn reset(&mut self) {
            if self.0 {
                self.0 = false;
                panic!("reset exploded");
            }
        }
        fn plan(&mut self, _i: &SocialInput<'_>, _out: &mut LocalPlan) -> Result<(), StageError> {
            Ok(())
        }
    }
    let mut e = exec(Mode::Good);
    e.pipeline.social = Box::new(BadReset(true));
    e.reset();
    for _ in 0..2 {
        let r = e.tick(&obs());
        assert_eq!(r.cmd, VelocityCmd::ZERO);
        assert_eq!(r.fault.unwrap().to_string(), "social stage panicked: in reset: reset exploded");
    }
    e.reset();
    assert_eq!(e.tick(&obs()).fault, None);
}

#[test]
fn counts_past_capacity_are_stage_faults_not_crashes() {
    struct Overfull(&'static str);
    impl Forecaster for Overfull {
        fn forecast(&mut self, _r: &RobotState, _t: &Tracks, out: &mut Forecast) -> Result<(), StageError> {
            out.dt_s = 0.4;
            match self.0 {
                "forecast" => out.count = 1000,
                _ => {
                    out.push_agent(1, Vec2::ZERO, 0.3)?;
                    out.agents[0].count = 1000;
                }
            }
            Ok(())
        }
    }
    for which in ["forecast", "agent"] {
        let mut e = exec(Mode::Good);
        e.pipeline.forecaster = Box::new(Overfull(which));
        let r = e.tick(&obs());
        assert_eq!(r.cmd, VelocityCmd::ZERO);
        let text = r.fault.unwrap().to_string();
        assert!(text.contains("= 1000, past the message's capacity"), "{text}");
    }
    struct OverfullPlan;
    impl SocialPlanner for OverfullPlan {
        fn plan(&mut self, _i: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
            out.count = u32::MAX;
            Ok(())
        }
    }
    let mut e = exec(Mode::Good);
    e.pipeline.social = Box::new(OverfullPlan);
    assert!(e.tick(&obs()).fault.unwrap().to_string().contains("`plan.count`"));
    let mut o = obs();
    o.scan.count = 99_999;
    let r = exec(Mode::Good).tick(&o);
    assert!(r.fault.unwrap().to_string().contains("was given `scan.count` = 99999"));
}
