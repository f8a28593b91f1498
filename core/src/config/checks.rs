//! The value checks every configuration makes — of a pipeline's stage tables
//! ([`StageConfig::require_positive`](super::StageConfig::require_positive), …) and of a
//! scenario's tables (`socnav-sim`'s `scenario::checks`) — written once: each returns what
//! was expected and what was found (`must be > 0, got -1`), and the caller names the key.

use super::show_value;

/// Why `v` is not finite and > 0, if it is not.
pub fn not_positive(v: f64) -> Option<String> {
    (!(v.is_finite() && v > 0.0)).then(|| format!("must be > 0, got {}", show_value(v)))
}

/// Why `v` is not finite and ≥ 0, if it is not.
pub fn not_non_negative(v: f64) -> Option<String> {
    (!(v.is_finite() && v >= 0.0)).then(|| format!("must be ≥ 0, got {}", show_value(v)))
}

/// Why `v` is not a planner's limit that narrows the base's: > 0, or `+∞` (left out: the
/// base's limit, `RobotState::limits`), if it is not.
pub fn not_a_limit(v: f64) -> Option<String> {
    (v.is_nan() || v <= 0.0)
        .then(|| format!("must be > 0 (or left out: the base's limit), got {}", show_value(v)))
}

/// Why `v` is not a probability in [0, 1], if it is not.
pub fn not_probability(v: f64) -> Option<String> {
    (!(0.0..=1.0).contains(&v)).then(|| "must be in [0, 1]".to_owned())
}

/// Why the distance `v` exceeds `max_m`, if it does.
pub fn beyond_m(v: f64, max_m: f64) -> Option<String> {
    (v > max_m).then(|| format!("must be ≤ {max_m} m, got {v:e}"))
}

/// Why `p` is not a finite position within `max_m` of the origin, if it is not.
pub fn not_a_position(p: &[f64; 2], max_m: f64) -> Option<String> {
    (!p.iter().all(|v| v.is_finite() && v.abs() <= max_m)).then(|| {
        format!("must be a finite position within {max_m} m of the origin, got [{:e}, {:e}]", p[0], p[1])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_says_what_was_expected_and_what_was_found() {
        assert_eq!(not_positive(-1.0).as_deref(), Some("must be > 0, got -1"));
        assert_eq!(not_positive(f64::INFINITY).as_deref(), Some("must be > 0, got inf"));
        assert_eq!(not_positive(0.5), None);
        assert_eq!(not_non_negative(0.0), None);
        assert!(not_non_negative(f64::NAN).is_some());
        assert_eq!(not_probability(1.5).as_deref(), Some("must be in [0, 1]"));
        assert_eq!(not_a_limit(f64::INFINITY), None);
        assert_eq!(not_a_limit(-1.0).as_deref(), Some("must be > 0 (or left out: the base's limit), got -1"));
        assert_eq!(beyond_m(2e5, 1e5).as_deref(), Some("must be ≤ 100000 m, got 2e5"));
        assert!(not_a_position(&[0.0, f64::NAN], 1e5).is_some());
        assert_eq!(not_a_position(&[3.0, -4.0], 1e5), None);
    }
}
