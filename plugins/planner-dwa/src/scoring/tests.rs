//! The scoring's costs against ROS's curves, and the plan deviation's shortcut against every
//! segment's distance.

use super::*;
use crate::bounds::Beat;
use crate::cost_curves::LETHAL;
use proptest::prelude::*;
use socnav_core::geometry::closest_point_on_segment;
use socnav_core::PlanPoint;

/// A scene for a robot of radius 0.3 m at the origin facing +x at time 0, clear of walls at
/// its start.
fn scene_at_origin<'a>(
    p: &'a DwaParams,
    field: &'a DistanceField,
    forecast: &'a Forecast,
    relevant: &'a [u8],
    plan: &'a LocalPlan,
    local_goal: Vec2,
    goal: Vec2,
) -> Scene<'a> {
    Scene {
        p,
        start: Pose2::new(0.0, 0.0, 0.0),
        radius_m: 0.3,
        field,
        start_clearance_m: f64::INFINITY,
        start_clearance_interpolated_m: f64::INFINITY,
        forecast,
        relevant,
        plan,
        local_goal,
        goal,
    }
}

/// [`Scene::plan_deviation`] as it was: every segment's distance.
fn plan_deviation_of_every_segment(start: Vec2, plan: &LocalPlan, q: Vec2) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let mut prev = start;
    for wp in plan.as_slice() {
        let (d, _) = closest_point_on_segment(q, prev, wp.position);
        if d < best.0 {
            best = (d, wp.sigma_m);
        }
        prev = wp.position;
    }
    (best.0 - best.1).max(0.0)
}

proptest! {
    /// Plans with repeated points, points on a coarse grid (ties between segments that
    /// share a vertex, or run parallel) and free ones; queries on and off them.
    #[test]
    fn plan_deviation_is_the_nearest_segments_bit_for_bit(
        points in proptest::collection::vec((-8i32..8, -8i32..8, 0.0..3.0f64, 0u8..3), 1..20),
        q in (-9.0..9.0f64, -9.0..9.0f64),
        on_grid in any::<bool>(),
    ) {
        let mut plan = LocalPlan::EMPTY;
        for (x, y, free, sigma) in &points {
            let jitter = if on_grid { 0.0 } else { *free };
            let position = Vec2::new(*x as f64 * 0.5 + jitter, *y as f64 * 0.5);
            plan.push(PlanPoint { position, sigma_m: *sigma as f64 * 0.1, ..PlanPoint::default() }).unwrap();
        }
        let q = if on_grid { Vec2::new((q.0 * 2.0).round() * 0.25, (q.1 * 2.0).round() * 0.25) } else { Vec2::new(q.0, q.1) };
        let p = DwaParams::default();
        let field = DistanceField::default();
        let scene = scene_at_origin(&p, &field, &Forecast::EMPTY, &[], &plan, Vec2::ZERO, Vec2::ZERO);
        let expected = plan_deviation_of_every_segment(Vec2::ZERO, &plan, q);
        prop_assert_eq!(scene.plan_deviation(q).to_bits(), expected.to_bits());
    }
}

#[test]
fn inflation_curve_matches_ros() {
    assert_eq!(inflation_cost(0.0, 0.3, 10.0, 0.55), LETHAL);
    assert_eq!(inflation_cost(0.2, 0.3, 10.0, 0.55), INSCRIBED);
    assert!((inflation_cost(0.4, 0.3, 10.0, 0.55) - 252.0 * (-1.0f64).exp()).abs() < 1e-9);
    assert_eq!(inflation_cost(0.6, 0.3, 10.0, 0.55), 0.0);
    assert!(intrusion_cost(-0.1) > intrusion_cost(0.0));
    assert_eq!(intrusion_cost(0.0), INSCRIBED);
    assert_eq!(intrusion_cost(0.1), 0.0);
    assert!((comfort_cost(0.1, 3.0, 1.2) - 252.0 * (-0.3f64).exp()).abs() < 1e-9);
    assert_eq!(comfort_cost(1.5, 3.0, 1.2), 0.0);
}

/// A person walking head-on along y = 0 from 4 m ahead at 1 m/s, the robot at the origin facing
/// them: scores `(vx, w)` with `ped_arc_escape` set to `arc_escape`, in open space or with a
/// wall (an occupied row) at `wall_y`.
fn head_on_intrusion(vx: f64, w: f64, arc_escape: bool, wall_y: Option<f64>) -> f64 {
    let p = DwaParams {
        max_vel_x: 1.0,
        max_vel_theta: 2.0,
        acc_lim_x: 1.5,
        acc_lim_theta: 4.0,
        ped_arc_escape: arc_escape,
        ..DwaParams::default()
    };
    let mut forecast = Forecast::EMPTY;
    forecast.dt_s = 0.4;
    let person = forecast.push_agent(1, Vec2::new(4.0, 0.0), 0.3).unwrap();
    for k in 1..=12 {
        let x = 4.0 - 0.4 * k as f64;
        person.push(socnav_core::ForecastPoint { position: Vec2::new(x, 0.0), sigma_m: 0.05 }).unwrap();
    }
    let mut field = DistanceField::default();
    if let Some(y) = wall_y {
        let mut image = socnav_core::OccupancyImage::EMPTY;
        image.width = 100;
        image.height = 100;
        image.resolution_m = 0.1;
        image.origin = Vec2::new(-5.0, -5.0);
        let row = ((y + 5.0) / 0.1) as usize;
        for ix in 0..100 {
            image.cells[row * 100 + ix] = socnav_core::OccupancyImage::OCCUPIED;
        }
        field.update(&image, socnav_core::OccupancyImage::OCCUPIED);
    }
    let mut plan = LocalPlan::EMPTY;
    plan.push(PlanPoint { position: Vec2::new(3.0, 0.0), ..PlanPoint::default() }).unwrap();
    let scene =
        scene_at_origin(&p, &field, &forecast, &[0], &plan, Vec2::new(3.0, 0.0), Vec2::new(12.0, 0.0));
    let mut people = crate::people::PeopleSamples::default();
    people.begin_tick(Vec2::ZERO, 0.0, 1.0);
    scene.score(&mut people, Beat::NOTHING, vx, 0.0, w).expect("no wall on the way").intrusion
}

#[test]
fn a_swerve_that_braking_would_leave_in_someones_path_is_admissible_when_keeping_its_arc_clears_them() {
    let (vx, w) = (0.8, 0.5);
    let braking_only = head_on_intrusion(vx, w, false, None);
    let either = head_on_intrusion(vx, w, true, None);
    assert!(braking_only > 10.0, "braking after the swerve meets them: {braking_only}");
    assert_eq!(either, 0.0, "keeping the arc is the way out");
    // Straight at them, neither way out helps: keeping on is worse than braking.
    assert_eq!(head_on_intrusion(0.8, 0.0, true, None), head_on_intrusion(0.8, 0.0, false, None));
}

#[test]
fn a_way_out_through_a_wall_is_no_way_out() {
    let (vx, w) = (0.8, 0.5);
    // The arc's continuation runs into a wall 1.3 m to the left; braking stays short of it.
    let braking_only = head_on_intrusion(vx, w, false, Some(1.3));
    assert_eq!(head_on_intrusion(vx, w, true, Some(1.3)), braking_only);
}
