//! [`choose`] against scoring every sample in full, in the window's order, on random scenes:
//! the same command and score, bit for bit, ties included.

use super::*;
use proptest::prelude::*;
use socnav_algorithms::distance_field::DistanceField;
use socnav_core::geometry::BodyStep;
use socnav_core::{Forecast, ForecastPoint, LocalPlan, OccupancyImage, PlanPoint, Pose2, Vec2};

use crate::bounds::{arc_distance_lower_bound_m, goal_distance_lower_bound_m};
use crate::params::DwaParams;
use crate::scoring::relevant_agents;

/// Every sample of `window` in its order, as `(vx, vy, ω)`.
fn in_order(window: &SampleWindow) -> Vec<(f64, f64, f64)> {
    let mut all = Vec::new();
    for vx in samples(window.vx.lo, window.vx.hi, window.vx.n) {
        for vy in samples(window.vy.lo, window.vy.hi, window.vy.n) {
            for w in samples(window.omega.lo, window.omega.hi, window.omega.n) {
                all.push((vx, vy, w));
            }
            if window.straight_too() {
                all.push((vx, vy, 0.0));
            }
        }
    }
    all
}

/// The choice as the planner made it before the scoring order and the goal bound: every
/// sample scored in full (`score` with nothing to beat), in order, the first strictly least
/// total kept.
fn choose_scoring_every_sample(
    window: &SampleWindow,
    mut score: impl FnMut(Beat, f64, f64, f64) -> Option<Score>,
) -> Option<(Score, VelocityCmd)> {
    let mut best: Option<(Score, VelocityCmd)> = None;
    for (vx, vy, w) in in_order(window) {
        if let Some(s) = score(Beat::NOTHING, vx, vy, w) {
            if best.as_ref().is_none_or(|(b, _)| s.total < b.total) {
                best = Some((s, VelocityCmd { vx_mps: vx, vy_mps: vy, omega_rad_s: w }));
            }
        }
    }
    best
}

/// One random scene: a robot at the origin (heading `heading_rad`, moving at `speed_mps`
/// along it), the local goal at `goal`, people walking straight, and a wall row at `wall_y`.
struct Case {
    heading_rad: f64,
    speed_mps: f64,
    goal: Vec2,
    people: Vec<(Vec2, Vec2)>,
    wall_y: Option<f64>,
    /// Turn-rate samples.
    vth_samples: usize,
    /// The plan's sideways bend (m at its middle) and each point's σ.
    bend_m: f64,
    sigmas_m: [f64; 12],
    /// Whether the navigation goal is the plan's end (else three times as far).
    goal_at_plan_end: bool,
    /// The last command, whose nearest sample is scored first.
    hint: Option<VelocityCmd>,
}

/// Both choices on `case`: `choose`'s and scoring every sample's.
fn both_choices(case: &Case) -> [Option<(Score, VelocityCmd)>; 2] {
    let p = DwaParams {
        max_vel_x: 1.0,
        max_vel_theta: 1.0,
        acc_lim_x: 2.5,
        acc_lim_theta: 3.2,
        vx_samples: 6,
        vth_samples: case.vth_samples,
        sim_granularity: 0.05,
        path_distance_bias: 32.0,
        goal_distance_bias: 24.0,
        occdist_scale: 0.01,
        ped_horizon_s: 3.0,
        ped_sigma_scale: 1.5,
        ..DwaParams::default()
    };
    let mut forecast = Forecast::EMPTY;
    forecast.dt_s = 0.4;
    for (i, (at, v)) in case.people.iter().enumerate() {
        let a = forecast.push_agent(i as u32, *at, 0.3).unwrap();
        for k in 1..=12 {
            let t = k as f64 * 0.4;
            a.push(ForecastPoint { position: *at + *v * t, sigma_m: 0.05 * t }).unwrap();
        }
    }
    let mut field = DistanceField::default();
    if let Some(y) = case.wall_y {
        let mut image = OccupancyImage::EMPTY;
        image.reshape(100, 100, 0.1, Vec2::new(-5.0, -5.0)).unwrap();
        let row = ((y + 5.0) / 0.1) as usize;
        for ix in 0..100 {
            image.cells[row * 100 + ix] = OccupancyImage::OCCUPIED;
        }
        field.update(&image, OccupancyImage::OCCUPIED);
    }
    let mut plan = LocalPlan::EMPTY;
    let side = Vec2::new(-case.goal.y, case.goal.x).normalized_or_zero();
    for k in 1..=12 {
        let s = k as f64 / 12.0;
        let position = case.goal * s + side * (case.bend_m * 4.0 * s * (1.0 - s));
        plan.push(PlanPoint { position, sigma_m: case.sigmas_m[k - 1], ..PlanPoint::default() }).unwrap();
    }
    let start = Pose2::new(0.0, 0.0, case.heading_rad);
    let mut relevant = [0u8; socnav_core::MAX_AGENTS];
    let n = relevant_agents(&p, start.position, 0.3, &forecast, &mut relevant);
    let scene = Scene {
        p: &p,
        start,
        radius_m: 0.3,
        field: &field,
        start_clearance_m: field.distance_m(start.position),
        start_clearance_interpolated_m: field.interpolated_distance_m(start.position),
        forecast: &forecast,
        relevant: &relevant[..n],
        plan: &plan,
        local_goal: case.goal,
        goal: if case.goal_at_plan_end { case.goal } else { case.goal * 3.0 },
    };
    let (vx_lo, vx_hi) = window(case.speed_mps, p.acc_lim_x, 0.1, 0.0, p.max_vel_x);
    let (w_lo, w_hi) = window(0.0, p.acc_lim_theta, 0.1, -p.max_vel_theta, p.max_vel_theta);
    let sampled = SampleWindow {
        vx: Axis { lo: vx_lo, hi: vx_hi, n: p.vx_samples },
        vy: Axis { lo: 0.0, hi: 0.0, n: 1 },
        omega: Axis { lo: w_lo, hi: w_hi, n: p.vth_samples },
    };
    let mut people = PeopleSamples::default();
    people.begin_tick(start.position, 0.0, vx_hi * (1.0 + 1e-9));
    let chosen = choose(&scene, &mut people, &sampled, case.hint.as_ref());
    people.begin_tick(start.position, 0.0, vx_hi * (1.0 + 1e-9));
    let expected =
        choose_scoring_every_sample(&sampled, |beat, vx, vy, w| scene.score(&mut people, beat, vx, vy, w));
    // The bounds the scoring rules samples out by, against each sample's terms in full.
    for (vx, vy, w) in in_order(&sampled) {
        if let Some(s) = scene.score(&mut people, Beat::NOTHING, vx, vy, w) {
            let speed = socnav_core::geometry::hypot(vx, vy);
            let reach_m = speed * p.sim_time;
            let slack_m = scene.arc_slack_m(reach_m);
            // As `score` takes them: only for a trajectory that ends where its arc does.
            let (path_bound, probed) = if scene.ends_on_arc((vx, vy, w), reach_m, slack_m) {
                let near_local_goal = case.goal.norm() <= p.forward_point_distance * 2.0;
                let grid = people.grid(&p, &forecast, &relevant[..n], 0.3, scene.steps(speed, w));
                let end = BodyStep::new(Vec2::new(vx, vy), w, p.sim_time).apply(start);
                (
                    scene.path_lower_bound_m(end, near_local_goal, slack_m),
                    scene.intrusion_lower_bound(&people, grid, (Vec2::new(vx, vy), w), end, slack_m, |_| {
                        false
                    }),
                )
            } else {
                (0.0, 0.0)
            };
            assert!(path_bound <= s.path_m, "({vx}, {w}): path bound {path_bound} > {}", s.path_m);
            assert!(probed <= s.intrusion, "({vx}, {w}): intrusion bound {probed} > {}", s.intrusion);
            let arc_bound = arc_distance_lower_bound_m(start, vx, w, p.sim_time, case.goal, slack_m);
            assert!(arc_bound <= s.goal_m, "({vx}, {w}): arc bound {arc_bound} > {}", s.goal_m);
            let goal_bound = goal_distance_lower_bound_m(case.goal.norm(), reach_m);
            assert!(goal_bound <= s.goal_m, "({vx}, {w}): goal bound {goal_bound} > {}", s.goal_m);
        }
    }
    [chosen, expected]
}

fn bits(choice: &Option<(Score, VelocityCmd)>) -> Option<[u64; 4]> {
    choice
        .as_ref()
        .map(|(s, c)| [s.total.to_bits(), c.vx_mps.to_bits(), c.vy_mps.to_bits(), c.omega_rad_s.to_bits()])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn the_choice_is_scoring_every_sample_in_full_in_order(
        heading_rad in -3.1..3.1f64,
        speed_mps in 0.0..1.0f64,
        goal in (0.3..5.0f64, -2.0..2.0f64),
        people in proptest::collection::vec(((-2.0..6.0f64, -4.0..4.0f64), (-1.3..1.3f64, -1.3..1.3f64)), 0..12),
        wall_y in proptest::option::of(-2.0..-0.5f64),
        vth_samples in prop_oneof![Just(2usize), Just(5), Just(21)],
        bend_m in -1.5..1.5f64,
        sigmas_m in proptest::array::uniform12(prop_oneof![Just(0.0f64), 0.0..0.6f64]),
        goal_at_plan_end in any::<bool>(),
        hint in proptest::option::of((-0.2..1.2f64, prop_oneof![Just(0.0f64), -1.2..1.2f64])),
    ) {
        let case = Case {
            heading_rad,
            speed_mps,
            goal: Vec2::new(goal.0, goal.1),
            people: people.iter().map(|((x, y), (vx, vy))| (Vec2::new(*x, *y), Vec2::new(*vx, *vy))).collect(),
            wall_y,
            vth_samples,
            bend_m,
            sigmas_m,
            goal_at_plan_end,
            hint: hint.map(|(vx, w)| VelocityCmd { vx_mps: vx, vy_mps: 0.0, omega_rad_s: w }),
        };
        let [chosen, expected] = both_choices(&case);
        prop_assert_eq!(bits(&chosen), bits(&expected));
    }
}

/// Scores with many exact ties between different samples (the scene's totals are too rare
/// in them to test the ties rule): each sample's total is drawn from a few values, and the
/// scoring answers `None` when the total cannot win, as `Scene::score`'s bound does.
#[test]
fn a_tie_goes_to_the_first_sample_in_order() {
    let window = SampleWindow {
        vx: Axis { lo: 0.1, hi: 0.6, n: 6 },
        vy: Axis { lo: 0.0, hi: 0.0, n: 1 },
        omega: Axis { lo: -0.5, hi: 0.5, n: 7 },
    };
    let mut ties_seen = 0;
    for seed in 0u64..500 {
        // A small deterministic hash of the sample and the seed: totals in {0, 1, 2, 3}, or a wall.
        let total_of = |vx: f64, w: f64| {
            let h = (vx.to_bits() ^ w.to_bits().rotate_left(17) ^ seed.wrapping_mul(0x9e37_79b9_7f4a_7c15))
                .wrapping_mul(0xff51_afd7_ed55_8ccd);
            let v = (h >> 59) % 5;
            (v < 4).then_some(v as f64)
        };
        let score = |beat: Beat, vx: f64, _vy: f64, w: f64| {
            total_of(vx, w).filter(|t| !beat.ruled_out(*t)).map(|total| Score { total, ..Score::default() })
        };
        // Half the draws score a hinted sample first, as after a tick.
        let hint = VelocityCmd {
            vx_mps: 0.1 * (seed % 7) as f64,
            vy_mps: 0.0,
            omega_rad_s: 0.2 * (seed % 5) as f64 - 0.4,
        };
        let chosen = choose_by(&window, (seed % 2 == 0).then_some(&hint), score);
        let expected = choose_scoring_every_sample(&window, score);
        assert_eq!(bits(&chosen), bits(&expected), "seed {seed}");
        let least = expected.map(|(s, _)| s.total);
        let samples_at_least =
            in_order(&window).iter().filter(|(vx, _, w)| total_of(*vx, *w) == least).count();
        ties_seen += usize::from(samples_at_least > 1);
    }
    assert!(ties_seen > 100, "the draws are meant to tie often: {ties_seen}");
}

/// The bound on the closest approach to the goal is below what a roll-out reaches, on straight
/// lines and arcs that end nearest to the goal.
#[test]
fn the_goal_bound_is_below_every_reached_distance() {
    for (from_start_m, reach_m) in [(3.0, 1.7), (0.5, 1.7), (10.0, 0.0), (1.7, 1.7)] {
        let bound = crate::bounds::goal_distance_lower_bound_m(from_start_m, reach_m);
        assert!(bound <= (from_start_m - reach_m).max(0.0), "{bound}");
        assert!(bound >= 0.0);
    }
}

#[test]
fn window_is_never_empty() {
    assert_eq!(window(0.0, 2.5, 0.1, 0.0, 1.0), (0.0, 0.25));
    let (lo, hi) = window(2.0, 1.0, 0.1, 0.0, 1.0);
    assert!(lo <= hi && hi <= 1.0);
}

#[test]
fn each_place_in_the_order_is_its_sample_and_a_sample_is_nearest_to_itself() {
    for straddles in [true, false] {
        let window = SampleWindow {
            vx: Axis { lo: 0.1, hi: 0.6, n: 6 },
            vy: Axis { lo: -0.1, hi: 0.1, n: 3 },
            omega: if straddles { Axis { lo: -0.5, hi: 0.5, n: 4 } } else { Axis { lo: 0.1, hi: 0.5, n: 4 } },
        };
        for (order, (vx, vy, w)) in in_order(&window).into_iter().enumerate() {
            assert_eq!(window.at(order), (vx, vy, w), "{order}");
            let cmd = VelocityCmd { vx_mps: vx, vy_mps: vy, omega_rad_s: w };
            assert_eq!(window.at(window.nearest_order(&cmd)), (vx, vy, w), "{order}");
        }
    }
}

proptest! {
    /// The arc bound against the arc sampled densely: never above its closest approach, and
    /// within a millimetre of it beyond the sagitta allowed a nearly straight arc (so that it
    /// is a bound worth having, not 0).
    #[test]
    fn the_arc_bound_is_the_arcs_closest_approach(
        start in (-5.0..5.0f64, -5.0..5.0f64, -3.2..3.2f64),
        vx in -0.5..1.5f64,
        w in prop_oneof![Just(0.0f64), -1e-3..1e-3f64, -2.0..2.0f64],
        point in (-6.0..6.0f64, -6.0..6.0f64),
    ) {
        let start = Pose2::new(start.0, start.1, start.2);
        let point = Vec2::new(point.0, point.1);
        let duration_s = 1.7;
        let bound = arc_distance_lower_bound_m(start, vx, w, duration_s, point, 1e-6);
        let n = 20_000;
        let closest = (0..=n)
            .map(|i| {
                let t = duration_s * i as f64 / n as f64;
                socnav_core::geometry::integrate_body_velocity(start, Vec2::new(vx, 0.0), w, t).position.distance(point)
            })
            .fold(f64::INFINITY, f64::min);
        prop_assert!(bound <= closest, "bound {} above the arc's closest approach {}", bound, closest);
        // Tight to a millimetre, beyond the sagitta a nearly straight arc is allowed.
        let allowance_m = 1e-3 + vx.abs() * duration_s * (w * duration_s).abs() / 4.0;
        prop_assert!(bound >= closest - allowance_m, "bound {} far below the arc's closest approach {}", bound, closest);
    }
}
