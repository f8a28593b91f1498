//! [`beyond_reach`]: a length compared with a reach, decided from its square where rounding
//! cannot matter (the shortcut TEB's pedestrian terms and the simulator's contact test take).

/// Whether a distance whose square is `distance_sq` is certainly more than `reach_m`: the
/// square beyond the reach's by more than rounding (of the square, or of the `hypot` that
/// [`super::Vec2::norm`] would take) could blur. So a length compared with a reach can skip its
/// root where this holds, and give the comparison's answer bit for bit. A negative reach, or
/// one whose square overflows, is never certainly exceeded.
pub fn beyond_reach(distance_sq: f64, reach_m: f64) -> bool {
    reach_m >= 0.0 && distance_sq > reach_m * reach_m * (1.0 + 1e-9) + f64::MIN_POSITIVE
}
