//! The cost curves DWA scores a trajectory's clearances by: ROS's costmap inflation for walls,
//! and its intrusion and comfort costs for people.

/// ROS costmap value inside an obstacle.
pub const LETHAL: f64 = 254.0;
/// ROS costmap value within the robot's inscribed radius of an obstacle.
pub const INSCRIBED: f64 = 253.0;

/// The ROS inflation curve: cost of a clearance `d` (centre to obstacle) for a robot of
/// radius `r`.
pub fn inflation_cost(d: f64, r: f64, scaling: f64, inflation_radius: f64) -> f64 {
    if d <= 0.0 {
        LETHAL
    } else if d < r {
        INSCRIBED
    } else if d <= inflation_radius.max(r) {
        252.0 * (-scaling * (d - r)).exp()
    } else {
        0.0
    }
}

/// Cost of a predicted intrusion into a pedestrian's space (gap ≤ 0, the gap already
/// counting radii, margin and σ): 253, growing linearly with the depth of the intrusion
/// (+253 per 0.3 m, capped at 1 m) so that shallower or later intrusions are preferred.
pub fn intrusion_cost(gap_m: f64) -> f64 {
    if gap_m <= 0.0 {
        INSCRIBED * (1.0 + (-gap_m).min(1.0) / 0.3)
    } else {
        0.0
    }
}

/// Comfort cost of a positive gap to a pedestrian: the inflation curve `252·exp(−k·gap)` out
/// to `inflation_radius`.
pub fn comfort_cost(gap_m: f64, scaling: f64, inflation_radius: f64) -> f64 {
    if gap_m <= 0.0 {
        252.0
    } else if gap_m < inflation_radius {
        252.0 * (-scaling * gap_m).exp()
    } else {
        0.0
    }
}
