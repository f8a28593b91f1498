//! TEB on canonical cases, degenerate inputs, and random obstacle sets.

use proptest::prelude::*;
use socnav_algorithms::distance_field::DistanceField;
use socnav_core::config::PipelineInfo;
use socnav_core::{
    Forecast, ForecastPoint, KinematicInput, KinematicPlanner, LaserScan, LocalPlan, OccupancyImage,
    PlanPoint, Pose2, RobotState, StageConfig, StageKind, Tracks, Vec2, VelocityCmd,
};

use crate::band::Band;
use crate::optimizer::Scene;
use crate::params::Derivatives;
use crate::{TebParams, TebPlanner};

/// Each way of differentiating the terms (`derivatives`), as `planner_with`'s extra line.
/// The optimiser's variants: each derivative, each with the pedestrian times moving with the
/// intervals (the default), fixed for an outer iteration, and by cumulative times (both
/// solved banded).
const OPTIMISER_VARIANTS: [&str; 6] = [
    "",
    "derivatives = \"analytic\"",
    "fix_pedestrian_times = true",
    "derivatives = \"analytic\"\nfix_pedestrian_times = true",
    "time_variables = \"cumulative\"",
    "derivatives = \"analytic\"\ntime_variables = \"cumulative\"",
];

pub(crate) fn planner() -> TebPlanner {
    planner_with("")
}

/// The test base's limits plus `extra` TOML lines.
pub(crate) fn planner_with(extra: &str) -> TebPlanner {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let body = format!(
        "plugin = \"teb\"\nmax_vel_x = 1.0\nmax_vel_theta = 2.0\nacc_lim_x = 1.5\nacc_lim_theta = 4.0\n{extra}"
    );
    TebPlanner::from_config(&StageConfig::from_toml_str(StageKind::Kinematic, &body, info).unwrap()).unwrap()
}

pub(crate) fn plan_to(from: Vec2, to: Vec2) -> LocalPlan {
    let mut plan = LocalPlan::EMPTY;
    for k in 1..=12 {
        plan.push(PlanPoint {
            t_s: 0.25 * k as f64,
            position: from.lerp(to, k as f64 / 12.0),
            heading_rad: 0.0,
            sigma_m: 0.5,
        })
        .unwrap();
    }
    plan
}

pub(crate) fn robot(x: f64, y: f64, goal: Vec2, v: f64) -> RobotState {
    RobotState {
        pose: Pose2::new(x, y, 0.0),
        velocity: Vec2::new(v, 0.0),
        goal,
        radius_m: 0.3,
        ..Default::default()
    }
}

pub(crate) fn command(
    t: &mut TebPlanner,
    r: &RobotState,
    plan: &LocalPlan,
    forecast: &Forecast,
    image: &OccupancyImage,
) -> VelocityCmd {
    let (tracks, scan) = (Tracks::EMPTY, LaserScan::EMPTY);
    let mut out = VelocityCmd::ZERO;
    t.command(&KinematicInput { robot: r, plan, tracks: &tracks, forecast, image, scan: &scan }, &mut out)
        .unwrap();
    out
}

/// Adds person `id` walking from `start` at `velocity` to `forecast` (0.4 s steps, 4.8 s), σ
/// growing from `sigma0_m` at `sigma_growth_mps`.
fn push_walker(
    forecast: &mut Forecast,
    id: u32,
    start: Vec2,
    velocity: Vec2,
    sigma0_m: f64,
    sigma_growth_mps: f64,
) {
    forecast.dt_s = 0.4;
    let a = forecast.push_agent(id, start, 0.3).unwrap();
    for k in 1..=12 {
        let t = 0.4 * k as f64;
        a.push(ForecastPoint { position: start + velocity * t, sigma_m: sigma0_m + sigma_growth_mps * t })
            .unwrap();
    }
}

/// One person walking from `start` at `velocity`, σ 0.
pub(crate) fn walker(start: Vec2, velocity: Vec2) -> Forecast {
    let mut forecast = Forecast::EMPTY;
    push_walker(&mut forecast, 1, start, velocity, 0.0, 0.0);
    forecast
}

/// The command towards a plan from the origin to `to`, with nobody and nothing around.
fn command_in_the_open(t: &mut TebPlanner, r: &RobotState, to: Vec2) -> VelocityCmd {
    command(t, r, &plan_to(Vec2::ZERO, to), &Forecast::EMPTY, &OccupancyImage::EMPTY)
}

fn wall_image() -> OccupancyImage {
    let mut img = OccupancyImage::EMPTY;
    img.reshape(60, 60, 0.1, Vec2::new(-1.0, -3.0)).unwrap();
    // A 0.4 m block on the straight line at x ∈ [1.4, 1.8], y ∈ [-0.2, 0.2].
    for iy in 28..32 {
        for ix in 24..28 {
            img.cells[iy * 60 + ix] = 255;
        }
    }
    img
}

#[test]
fn straight_line_drives_forward() {
    let mut t = planner();
    let r = robot(0.0, 0.0, Vec2::new(5.0, 0.0), 0.5);
    let cmd = command_in_the_open(&mut t, &r, Vec2::new(3.0, 0.0));
    assert!(cmd.vx_mps > 0.4 && cmd.omega_rad_s.abs() < 0.05, "{cmd:?}");
}

#[test]
fn band_goes_around_a_static_obstacle() {
    for derivatives in OPTIMISER_VARIANTS {
        let mut t = planner_with(derivatives);
        let img = wall_image();
        let r = robot(0.0, 0.0, Vec2::new(3.0, 0.0), 0.0);
        let _ = command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0)), &Forecast::EMPTY, &img);
        let band = t.band().expect("a band");
        let mut field = DistanceField::default();
        field.update(&img, 128);
        let worst = band.poses.iter().map(|p| field.distance_m(p.position)).fold(f64::INFINITY, f64::min);
        assert!(worst > 0.3, "the band passes {worst} m from the block");
    }
}

#[test]
fn band_keeps_clear_of_a_crossing_pedestrian_at_the_bands_time() {
    for derivatives in OPTIMISER_VARIANTS {
        let mut t = planner_with(derivatives);
        // Crossing from (1.5, -2) upwards at 1 m/s: at the line y = 0 after 2 s.
        let forecast = walker(Vec2::new(1.5, -2.0), Vec2::new(0.0, 1.0));
        let r = robot(0.0, 0.0, Vec2::new(3.0, 0.0), 0.8);
        let _ =
            command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0)), &forecast, &OccupancyImage::EMPTY);
        let worst = worst_gap_m(&t, &forecast);
        assert!(worst > 0.0, "the band meets the pedestrian: {worst}");
    }
}

/// The smallest gap between the chosen band and forecast agent 0, each at the band's time.
fn worst_gap_m(t: &TebPlanner, forecast: &Forecast) -> f64 {
    let band = t.band().expect("a band");
    let a = &forecast.as_slice()[0];
    (0..band.poses.len())
        .map(|i| band.poses[i].position.distance(a.at(band.time_of(i), forecast.dt_s).position) - 0.6)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn band_passes_an_oncoming_pedestrian_to_one_side() {
    for derivatives in OPTIMISER_VARIANTS {
        let mut t = planner_with(derivatives);
        // Walking head-on down the robot's line at 1 m/s, from 4 m ahead.
        let forecast = walker(Vec2::new(4.0, 0.0), Vec2::new(-1.0, 0.0));
        let r = robot(0.0, 0.0, Vec2::new(6.0, 0.0), 0.8);
        let plan = plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0));
        let cmd = command(&mut t, &r, &plan, &forecast, &OccupancyImage::EMPTY);
        assert!(worst_gap_m(&t, &forecast) > 0.0, "the band meets the pedestrian");
        let side_m = t.band().unwrap().poses.iter().map(|p| p.position.y.abs()).fold(0.0, f64::max);
        assert!(side_m > 0.5, "the band stays on the line: {side_m} m");
        assert!(cmd.omega_rad_s.abs() > 0.05, "the robot does not start turning: {cmd:?}");
    }
}

#[test]
fn a_robot_facing_away_from_its_plan_turns_on_the_spot() {
    let mut t = planner_with("max_vel_x_backwards = 0.0");
    // Facing −x at rest, the plan going +x: the band starts backwards, which the base may not.
    let r = RobotState { pose: Pose2::new(0.0, 0.0, 3.0), ..robot(0.0, 0.0, Vec2::new(5.0, 0.0), 0.0) };
    for _ in 0..3 {
        let cmd = command_in_the_open(&mut t, &r, Vec2::new(3.0, 0.0));
        assert!(cmd.vx_mps.abs() < 1e-9 && cmd.omega_rad_s.abs() > 1.0, "{cmd:?}");
    }
}

#[test]
fn a_holonomic_base_is_commanded_sideways_without_turning_first() {
    let mut t = planner();
    let r = RobotState {
        kinematics: socnav_core::Kinematics::Holonomic,
        ..robot(0.0, 0.0, Vec2::new(0.0, 3.0), 0.0)
    };
    let cmd = command_in_the_open(&mut t, &r, Vec2::new(0.0, 3.0));
    assert!(cmd.vy_mps > 0.1 && cmd.vx_mps.abs() < 0.05, "{cmd:?}");
    assert!(Vec2::new(cmd.vx_mps, cmd.vy_mps).norm() <= 1.5 * 0.1 + 1e-9, "acceleration window: {cmd:?}");
}

#[test]
fn a_person_about_to_walk_into_a_stopped_robot_is_escaped() {
    let mut t = planner();
    // Someone 1.2 m ahead walking straight at the robot, which stands on its plan's line.
    let forecast = walker(Vec2::new(1.5, 0.0), Vec2::new(-1.0, 0.0));
    let r = robot(0.0, 0.0, Vec2::new(6.0, 0.0), 0.0);
    let cmd =
        command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0)), &forecast, &OccupancyImage::EMPTY);
    // Not standing still: backing off or turning out of the way.
    assert!(cmd.vx_mps < 0.0 || cmd.omega_rad_s.abs() > 0.5, "{cmd:?}");
}

#[test]
fn optimisation_lowers_the_cost() {
    let p = TebParams::default();
    let field = DistanceField::default();
    let path = [Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(2.0, 0.0)];
    let mut band = Band::default();
    band.set_along(&path, 0.0, 0.0, 0.25, 0.4, 3, 40);
    let via: Vec<Vec2> = band.poses.iter().map(|p| p.position).collect();
    let scene = Scene {
        p: &p,
        field: &field,
        forecast: &Forecast::EMPTY,
        now_s: 0.0,
        relevant: &[],
        boxes: &[],
        radius_m: 0.3,
        start_velocity: (0.0, 0.0),
        via: &via,
        holonomic: false,
    };
    let before = scene.cost(&band);
    let after = scene.optimize(&mut band, 10, &mut crate::optimizer::Workspace::default());
    assert!(after < before, "{after} ≥ {before}");
}

#[test]
fn degenerate_inputs_give_finite_commands() {
    let mut t = planner();
    // At the goal.
    let at = robot(3.0, 0.0, Vec2::new(3.0, 0.0), 0.0);
    assert_eq!(
        command(&mut t, &at, &LocalPlan::EMPTY, &Forecast::EMPTY, &OccupancyImage::EMPTY),
        VelocityCmd::ZERO
    );
    // Empty plan: straight to the goal.
    let r = robot(0.0, 0.0, Vec2::new(2.0, 0.0), 0.0);
    let c = command(&mut t, &r, &LocalPlan::EMPTY, &Forecast::EMPTY, &OccupancyImage::EMPTY);
    assert!(c.vx_mps.is_finite() && c.omega_rad_s.is_finite());
    // A pedestrian standing on the goal.
    let mut forecast = Forecast::EMPTY;
    push_walker(&mut forecast, 1, Vec2::new(2.0, 0.0), Vec2::ZERO, 0.1, 0.0);
    let c = command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(2.0, 0.0)), &forecast, &OccupancyImage::EMPTY);
    assert!(c.vx_mps.is_finite() && c.omega_rad_s.is_finite());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn random_obstacles_never_break_the_limits(cells in proptest::collection::vec((0usize..60, 0usize..60), 0..40), v in 0.0f64..1.0) {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(60, 60, 0.1, Vec2::new(-1.0, -3.0)).unwrap();
        for (x, y) in cells {
            img.cells[y * 60 + x] = 255;
        }
        let mut t = planner();
        let r = robot(0.0, 0.0, Vec2::new(4.0, 0.5), v);
        let c = command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(3.0, 0.4)), &Forecast::EMPTY, &img);
        prop_assert!(c.vx_mps.is_finite() && c.omega_rad_s.is_finite());
        // max_vel_x 1.0 and teb's default max_vel_x_backwards 0.2 (an escape may reverse).
        prop_assert!(c.vx_mps <= 1.0 + 1e-9 && c.vx_mps >= -0.2 - 1e-9);
        prop_assert!(c.omega_rad_s.abs() <= 2.0 + 1e-9);
        prop_assert!((c.vx_mps - v).abs() <= 1.5 * 0.1 + 1e-9, "acceleration window");
    }

    #[test]
    fn random_crowds_never_break_the_limits(
        people in proptest::collection::vec((-1.0f64..5.0, -3.0f64..3.0, -1.5f64..1.5, -1.5f64..1.5), 0..12),
        v in 0.0f64..1.0,
    ) {
        let mut forecast = Forecast::EMPTY;
        for (id, (x, y, vx, vy)) in people.into_iter().enumerate() {
            push_walker(&mut forecast, id as u32, Vec2::new(x, y), Vec2::new(vx, vy), 0.0, 0.1);
        }
        let mut t = planner();
        let r = robot(0.0, 0.0, Vec2::new(4.0, 0.0), v);
        for _ in 0..3 {
            let c = command(&mut t, &r, &plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0)), &forecast, &wall_image());
            prop_assert!(c.vx_mps.is_finite() && c.omega_rad_s.is_finite());
            prop_assert!(c.vx_mps <= 1.0 + 1e-9 && c.vx_mps >= -0.2 - 1e-9);
            prop_assert!(c.omega_rad_s.abs() <= 2.0 + 1e-9);
            prop_assert!((c.vx_mps - v).abs() <= 1.5 * 0.1 + 1e-9, "acceleration window");
        }
    }
}

#[test]
fn iteration_counts_that_would_hang_are_refused() {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    for key in ["no_inner_iterations", "no_outer_iterations"] {
        let body = format!("plugin = \"teb\"\n{key} = 1000000000\n");
        let cfg = StageConfig::from_toml_str(StageKind::Kinematic, &body, info.clone()).unwrap();
        let Err(err) = TebPlanner::from_config(&cfg) else { panic!("{key} = 1e9 was accepted") };
        let err = err.to_string();
        assert!(err.contains(&format!("`kinematic.{key}`")) && err.contains("1..=100"), "{err}");
    }
}

#[test]
fn a_band_left_to_the_base_keeps_the_bases_speed_limit() {
    // No limit in the parameters: the base's 0.5 m/s holds in the optimised band itself (its
    // speed terms read the narrowed limits), not only in the command taken from it.
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let cfg = StageConfig::from_toml_str(StageKind::Kinematic, "plugin = \"teb\"", info).unwrap();
    let mut teb = TebPlanner::from_config(&cfg).unwrap();
    let goal = Vec2::new(6.0, 0.0);
    let mut r = robot(0.0, 0.0, goal, 0.5);
    r.limits = socnav_core::BaseLimits {
        max_speed_mps: 0.5,
        max_reverse_mps: 0.0,
        max_omega_rad_s: 2.0,
        max_accel_mps2: 1.5,
        max_alpha_rad_s2: 4.0,
    };
    let cmd =
        command(&mut teb, &r, &plan_to(r.pose.position, goal), &Forecast::EMPTY, &OccupancyImage::EMPTY);
    assert!(cmd.vx_mps <= 0.5 + 1e-9, "{cmd:?}");
    let band = teb.band().expect("a band was kept");
    let fastest = (0..band.dts.len())
        .map(|k| band.poses[k].position.distance(band.poses[k + 1].position) / band.dts[k])
        .fold(0.0, f64::max);
    assert!(fastest < 0.55, "the band plans {fastest} m/s on a 0.5 m/s base");
}

/// `TebParams` from a `[kinematic]` table's body.
fn parse_params(body: &str) -> Result<TebParams, socnav_core::ConfigError> {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    TebParams::from_config(&StageConfig::from_toml_str(StageKind::Kinematic, body, info).unwrap())
}

/// The planner's error for a table it refuses.
fn refusal(body: &str) -> String {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let cfg = StageConfig::from_toml_str(StageKind::Kinematic, body, info).unwrap();
    let Err(err) = TebPlanner::from_config(&cfg) else { panic!("accepted: {body}") };
    err.to_string()
}

#[test]
fn the_derivatives_are_chosen_by_name_and_an_unknown_one_is_refused() {
    let analytic = parse_params("plugin = \"teb\"\nderivatives = \"analytic\"\n").unwrap();
    assert_eq!(analytic.derivatives, Derivatives::Analytic);
    assert_eq!(parse_params("plugin = \"teb\"\n").unwrap().derivatives, Derivatives::CentralDifferences);
    let err = refusal("plugin = \"teb\"\nderivatives = \"symbolic\"\n");
    assert!(err.contains("derivatives") && err.contains("analytic"), "{err}");
}

#[test]
fn the_time_variables_are_chosen_by_name_and_an_unknown_one_is_refused() {
    use crate::params::TimeVariables;
    let cumulative = parse_params("plugin = \"teb\"\ntime_variables = \"cumulative\"\n").unwrap();
    assert_eq!(cumulative.time_variables, TimeVariables::Cumulative);
    assert_eq!(parse_params("plugin = \"teb\"\n").unwrap().time_variables, TimeVariables::Intervals);
    let err = refusal("plugin = \"teb\"\ntime_variables = \"absolute\"\n");
    assert!(err.contains("time_variables") && err.contains("cumulative"), "{err}");
}
