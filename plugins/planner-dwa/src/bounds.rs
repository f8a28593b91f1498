//! [`Beat`], what a sample must do to be chosen, and the lower bound of the goal term by which
//! DWA rules a sample out before its roll-out or part way along it (`Scene::score`; the path
//! term's is `Scene::path_lower_bound_m`, from `plan_deviation::plan_deviation_at_least`).
//!
//! Each bound is below the term it bounds *as computed* (with micrometres to spare for the
//! roll-out's rounding), and the total adds non-negative terms in a fixed order, so a sample
//! ruled out could never have been chosen (`choice::tests` hold them to it).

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
