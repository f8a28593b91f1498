//! The scoring's costs against ROS's curves, and the plan deviation's shortcut against every
//! segment's distance.

use super::*;
use proptest::prelude::*;
use socnav_core::geometry::closest_point_on_segment;
use socnav_core::PlanPoint;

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
        let start = Pose2::new(0.0, 0.0, 0.0);
        let scene = Scene {
            p: &p,
            start,
            now_s: 0.0,
            radius_m: 0.3,
            field: &field,
            start_clearance_m: f64::INFINITY,
            forecast: &Forecast::EMPTY,
            relevant: &[],
            plan: &plan,
            local_goal: Vec2::ZERO,
            goal: Vec2::ZERO,
        };
        let expected = plan_deviation_of_every_segment(start.position, &plan, q);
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
