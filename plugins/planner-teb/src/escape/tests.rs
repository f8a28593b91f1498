//! An escape kept up: the same way out while it stays free, the other ways not optimised.

use socnav_core::{OccupancyImage, Vec2};

use crate::candidates::ESCAPE_DIRECTIONS;
use crate::tests::{command, plan_to, planner, robot, walker};

#[test]
fn an_escape_that_stays_free_is_kept_without_optimising_the_other_ways_out() {
    let mut t = planner();
    // Someone 1 m ahead walking straight at the robot, which stands on its plan's line.
    let forecast = walker(Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0));
    let r = robot(0.0, 0.0, Vec2::new(6.0, 0.0), 0.0);
    let plan = plan_to(Vec2::ZERO, Vec2::new(3.0, 0.0));
    let escape_bands_ranked = |t: &crate::TebPlanner, escape_bands: usize| {
        let first_escape_band = t.pool.as_slice().len() - escape_bands;
        t.ranked.iter().filter(|&&(_, i)| i >= first_escape_band).count()
    };

    let first = command(&mut t, &r, &plan, &forecast, &OccupancyImage::EMPTY);
    let way = t.escape_heading_rad.expect("the first cycle escapes");
    assert!(t.first_contact_s.contains(&f64::INFINITY), "a way out stays free");
    // Nothing to continue: every direction is optimised.
    assert!(escape_bands_ranked(&t, ESCAPE_DIRECTIONS) > 1);

    // The same cycle again: last cycle's way comes first, stays free, and is taken alone.
    let second = command(&mut t, &r, &plan, &forecast, &OccupancyImage::EMPTY);
    assert_eq!(t.escape_heading_rad, Some(way));
    assert_eq!(second, first, "the same way out, the same command");
    assert_eq!(escape_bands_ranked(&t, ESCAPE_DIRECTIONS + 1), 1, "{:?}", t.ranked);
}
