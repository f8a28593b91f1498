//! [`Beat`], what a sample must do to be chosen, and the lower bounds of the goal term by which
//! DWA rules a sample out before its roll-out or part way along it (`Scene::score`; the path
//! term's is `Scene::path_lower_bound_m`, from `plan_deviation::plan_deviation_at_least`).
//!
//! Each bound is below the term it bounds *as computed* (with micrometres to spare for the
//! roll-out's rounding), and the total adds non-negative terms in a fixed order, so a sample
//! ruled out could never have been chosen (`choice::tests` hold them to it).

use socnav_core::geometry::{closest_point_on_segment, BodyStep};
use socnav_core::{Pose2, Vec2};

/// What a trajectory must do to be chosen: cost less than the best so far (`total`), or as
/// much when it comes before that one in the samples' order (`ties_win`), so that the choice
/// is the first least total in that order whatever order the samples are scored in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beat {
    /// The best total so far.
    pub total: f64,
    /// Whether a trajectory costing exactly `total` would be chosen over it.
    pub ties_win: bool,
}

impl Beat {
    /// Nothing scored yet: any finite total is chosen.
    pub const NOTHING: Beat = Beat { total: f64::INFINITY, ties_win: false };

    /// Whether a trajectory whose total is at least `lower_bound` cannot be chosen.
    pub fn ruled_out(self, lower_bound: f64) -> bool {
        if self.ties_win {
            lower_bound > self.total
        } else {
            lower_bound >= self.total
        }
    }
}

/// A lower bound, m, of how close a trajectory can come to a point `from_start_m` from its
/// start when it drives at most `reach_m`: each step's chord is no longer than its arc, so
/// the closest approach is at least `from_start_m − reach_m`. The micrometre (and a relative
/// 10⁻⁹) to spare is far more than the roll-out's rounding, so the bound stays below the
/// distance as computed.
pub fn goal_distance_lower_bound_m(from_start_m: f64, reach_m: f64) -> f64 {
    (from_start_m - reach_m * (1.0 + 1e-9) - 1e-6 - 1e-9 * from_start_m).max(0.0)
}

/// A lower bound, m, of how close a roll-out from `start` at forward speed `vx` (no lateral
/// speed) and turn rate `w` for `duration_s` comes to `point`: the distance from `point` to the
/// arc it follows, less `slack_m` (the roll-out's points lie on that arc to rounding).
///
/// On a circle of radius `|vx / w|` the nearest point is along the ray from the centre through
/// `point`, when the swept angle reaches it, else an end; a nearly straight arc (turning less
/// than 0.01 rad) is its chord, which it leaves by at most its sagitta, `length · turn / 8`
/// (a quarter taken off).
pub fn arc_distance_lower_bound_m(
    start: Pose2,
    vx: f64,
    w: f64,
    duration_s: f64,
    point: Vec2,
    slack_m: f64,
) -> f64 {
    let turn = w * duration_s;
    let end = BodyStep::new(Vec2::new(vx, 0.0), w, duration_s).apply(start).position;
    let distance = if turn.abs() < 1e-2 {
        let (to_chord, _) = closest_point_on_segment(point, start.position, end);
        to_chord - vx.abs() * duration_s * turn.abs() / 4.0
    } else {
        let signed_radius = vx / w;
        let centre =
            start.position + Vec2::new(-start.theta_rad.sin(), start.theta_rad.cos()) * signed_radius;
        let from_centre = point - centre;
        let swept = turn.abs();
        let start_angle = (start.position - centre).angle();
        let point_angle = from_centre.angle();
        let ahead = if w > 0.0 { point_angle - start_angle } else { start_angle - point_angle };
        if swept >= std::f64::consts::TAU || ahead.rem_euclid(std::f64::consts::TAU) <= swept {
            (from_centre.norm() - signed_radius.abs()).abs()
        } else {
            point.distance(start.position).min(point.distance(end))
        }
    };
    (distance - slack_m).max(0.0)
}
