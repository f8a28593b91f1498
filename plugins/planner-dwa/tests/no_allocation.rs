//! DWA allocates nothing per tick once warmed up: a counting allocator around the system one
//! counts this thread's allocations while `command` runs on a 20-person crowd that moves from
//! tick to tick (so the ticks use different trajectory step counts and people).

use socnav_core::config::PipelineInfo;
use socnav_core::{
    Forecast, ForecastPoint, KinematicInput, KinematicPlanner, LaserScan, LocalPlan, OccupancyImage,
    PlanPoint, Pose2, RobotState, StageConfig, StageKind, Tracks, Vec2, VelocityCmd,
};
use socnav_planner_dwa::DwaPlanner;

#[global_allocator]
static GLOBAL: socnav_alloc_count::Counting = socnav_alloc_count::Counting;

fn crowd(tick: usize) -> Box<Forecast> {
    let mut forecast = Box::new(Forecast::EMPTY);
    forecast.dt_s = 0.4;
    for i in 0..20 {
        let angle = i as f64 * std::f64::consts::TAU / 20.0 + tick as f64 * 0.05;
        let start = Vec2::new(3.0 * angle.cos() + 2.0, 3.0 * angle.sin());
        let velocity = Vec2::new(-angle.cos(), -angle.sin()) * 0.9;
        let a = forecast.push_agent(i, start, 0.3).unwrap();
        for k in 1..=12 {
            let t = k as f64 * 0.4;
            a.push(ForecastPoint { position: start + velocity * t, sigma_m: 0.05 * t }).unwrap();
        }
    }
    forecast
}

#[test]
fn dwa_allocates_nothing_per_tick_after_warm_up() {
    let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
    let cfg = StageConfig::from_toml_str(
        StageKind::Kinematic,
        "plugin = \"dwa\"\nmax_vel_x = 1.0\nvx_samples = 6\nvth_samples = 21\nsim_granularity = 0.05\nped_arc_escape = true\n",
        info,
    )
    .unwrap();
    let mut dwa = DwaPlanner::from_config(&cfg).unwrap();
    let mut plan = LocalPlan::EMPTY;
    for k in 1..=12 {
        let position = Vec2::new(k as f64 * 0.4, 0.0);
        plan.push(PlanPoint { t_s: k as f64 * 0.25, position, heading_rad: 0.0, sigma_m: 0.2 }).unwrap();
    }
    let (tracks, scan, image) = (Tracks::EMPTY, Box::new(LaserScan::EMPTY), Box::new(OccupancyImage::EMPTY));
    let forecasts: Vec<Box<Forecast>> = (0..30).map(crowd).collect();
    let mut allocations_per_tick = Vec::with_capacity(forecasts.len());
    for (tick, forecast) in forecasts.iter().enumerate() {
        let robot = RobotState {
            pose: Pose2::new(tick as f64 * 0.05, 0.0, 0.0),
            velocity: Vec2::new(0.2 + 0.02 * tick as f64, 0.0),
            goal: Vec2::new(6.0, 0.0),
            radius_m: 0.3,
            // The simulated base's limits: the planner narrows its own to them every tick.
            limits: socnav_core::BaseLimits {
                max_speed_mps: 1.0,
                max_reverse_mps: 0.0,
                max_omega_rad_s: 2.0,
                max_accel_mps2: 1.5,
                max_alpha_rad_s2: 4.0,
            },
            ..Default::default()
        };
        let input = KinematicInput {
            robot: &robot,
            plan: &plan,
            tracks: &tracks,
            forecast,
            image: &image,
            scan: &scan,
        };
        let mut out = VelocityCmd::ZERO;
        let (result, allocations) = socnav_alloc_count::counted(|| dwa.command(&input, &mut out));
        result.unwrap();
        allocations_per_tick.push(allocations);
    }
    // The sampler's buffers grow during the first ticks, then hold.
    assert!(
        allocations_per_tick[..3].iter().sum::<usize>() > 0,
        "the counter counts: {allocations_per_tick:?}"
    );
    assert!(
        allocations_per_tick[10..].iter().all(|n| *n == 0),
        "allocations per tick: {allocations_per_tick:?}"
    );
}
