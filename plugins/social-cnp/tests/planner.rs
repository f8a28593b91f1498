//! The `cnn-cnp` stage: a plan from the robot towards its goal that bends away from a person
//! walking at it, and clear errors for a missing model, a model of the wrong kind and a model
//! that breaks the contract.

use std::path::{Path, PathBuf};

use socnav_core::config::PipelineInfo;
use socnav_core::{
    AgentForecast, Forecast, ForecastPoint, LocalPlan, OccupancyImage, Pose2, RobotState, SocialInput,
    SocialPlanner, StageConfig, StageKind, TrackedAgent, Tracks, Vec2,
};
use socnav_social_cnp::CnpPlanner;

fn here(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn build(model: &Path) -> Result<CnpPlanner, socnav_core::ConfigError> {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let body = format!("plugin = \"cnn-cnp\"\nmodel = \"{}\"", model.display());
    CnpPlanner::from_config(&StageConfig::from_toml_str(StageKind::Social, &body, info)?)
}

/// Driving +x at 1 m/s towards a goal 10 m ahead.
fn robot() -> RobotState {
    RobotState {
        pose: Pose2::new(0.0, 0.0, 0.0),
        velocity: Vec2::new(1.0, 0.0),
        goal: Vec2::new(10.0, 0.0),
        radius_m: 0.3,
        ..Default::default()
    }
}

fn plan(planner: &mut CnpPlanner, tracks: &Tracks, forecast: &Forecast) -> LocalPlan {
    let robot = robot();
    let image = OccupancyImage::EMPTY;
    let mut out = LocalPlan::default();
    planner.plan(&SocialInput::new(&robot, tracks, forecast, &image), &mut out).unwrap();
    out
}

/// A person 3 m ahead walking at the robot, slightly to its left.
fn oncoming_person() -> (TrackedAgent, Tracks) {
    let mut tracks = Tracks::EMPTY;
    let person = TrackedAgent {
        id: 1,
        position: Vec2::new(3.0, 0.2),
        velocity: Vec2::new(-1.2, 0.0),
        radius_m: 0.3,
        ..Default::default()
    };
    tracks.push(person).unwrap();
    (person, tracks)
}

#[test]
fn plans_towards_the_goal_and_around_an_oncoming_person() {
    let mut planner = build(&here("../../models/cnp/eth_ucy_forecast.onnx")).unwrap();
    let empty = plan(&mut planner, &Tracks::EMPTY, &Forecast::EMPTY);
    assert_eq!(empty.count, 12);
    let last = empty.as_slice()[11];
    // Alone, it keeps walking towards the goal at about its pace: 3–7 m in 4.8 s.
    assert!(last.position.x > 3.0 && last.position.x < 7.0 && last.position.y.abs() < 0.5, "{last:?}");
    assert!((last.t_s - 4.8).abs() < 1e-6);
    assert!(empty.as_slice().iter().all(|p| p.sigma_m > 0.0 && p.sigma_m <= 1.0));
    let (person, tracks) = oncoming_person();
    let mut forecast = Forecast::EMPTY;
    forecast.dt_s = 0.4;
    let f: &mut AgentForecast = forecast.push_agent(1, person.position, 0.3).unwrap();
    for k in 1..=12 {
        f.push(ForecastPoint {
            position: person.position + person.velocity * (0.4 * k as f64),
            sigma_m: 0.2,
        })
        .unwrap();
    }
    let around = plan(&mut planner, &tracks, &forecast);
    // It bends off the straight line for the person (ETH/UCY swerves are modest: centimetres
    // to decimetres at this range).
    let sideways = |p: &LocalPlan| p.as_slice()[..8].iter().map(|q| q.position.y.abs()).fold(0.0, f64::max);
    assert!(
        sideways(&around) > sideways(&empty) + 0.05,
        "no swerve: {} vs {}",
        sideways(&around),
        sideways(&empty)
    );
}

#[test]
fn the_nearest_people_variant_plans_too() {
    let mut planner = build(&here("../../models/cnp/eth_ucy_people.onnx")).unwrap();
    let (_, tracks) = oncoming_person();
    let plan = plan(&mut planner, &tracks, &Forecast::EMPTY);
    assert_eq!(plan.count, 12);
    let last = plan.as_slice()[11];
    assert!(last.position.x > 2.0 && last.position.is_finite(), "{last:?}");
}

fn error_of(model: &Path) -> String {
    build(model).err().map(|e| e.to_string()).unwrap_or_else(|| panic!("{} accepted", model.display()))
}

#[test]
fn a_missing_model_is_a_clear_error() {
    let msg = error_of(Path::new("/no/model.onnx"));
    assert!(msg.contains("social.model") && msg.contains("/no/model.onnx does not exist"), "{msg}");
}

#[test]
fn the_bars_model_is_refused_as_not_social() {
    let msg = error_of(&here("../../models/cnp/bars.onnx"));
    assert!(msg.contains("1-channel images") || msg.contains("not a social model"), "{msg}");
}

#[test]
fn a_forecaster_model_breaks_the_cnp_contract() {
    let msg = error_of(&here("../../models/lstm/zara1.onnx"));
    assert!(msg.contains("socnav-cnp/1") && msg.contains("obs_xy"), "{msg}");
}
