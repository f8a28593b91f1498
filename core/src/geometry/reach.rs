//! [`beyond_reach`] and [`within_reach`]: a length compared with a reach, decided from its
//! square where rounding cannot matter (the shortcut TEB's pedestrian terms, the simulator's
//! contact test and ground truth's range take), and [`farther_than`] and [`closer_than`], the
//! comparisons themselves.

use super::Vec2;

/// Whether a distance whose square is `distance_sq` is certainly more than `reach_m`: the
/// square beyond the reach's by more than rounding (of the square, or of the `hypot` that
/// [`super::Vec2::norm`] would take) could blur. So a length compared with a reach can skip its
/// root where this holds, and give the comparison's answer bit for bit. A negative reach, or
/// one whose square overflows, is never certainly exceeded.
pub fn beyond_reach(distance_sq: f64, reach_m: f64) -> bool {
    reach_m >= 0.0 && distance_sq > reach_m * reach_m * (1.0 + 1e-9) + f64::MIN_POSITIVE
}

/// Whether a distance whose square is `distance_sq` is certainly at most `reach_m`: the square
/// short of the reach's by more than rounding could blur ([`beyond_reach`]'s other side). A
/// negative reach is never certainly within, nor is a square near underflow.
pub fn within_reach(distance_sq: f64, reach_m: f64) -> bool {
    reach_m >= 0.0 && distance_sq < reach_m * reach_m * (1.0 - 1e-9) - f64::MIN_POSITIVE
}

/// `offset.norm() > reach_m`, bit for bit, with the root taken only where the square leaves
/// the answer in doubt.
pub fn farther_than(offset: Vec2, reach_m: f64) -> bool {
    let distance_sq = offset.norm_squared();
    if within_reach(distance_sq, reach_m) {
        false
    } else {
        beyond_reach(distance_sq, reach_m) || offset.norm() > reach_m
    }
}

/// `offset.norm() < reach_m`, bit for bit, without the root for an offset whose square lies
/// beyond the reach's by more than rounding could blur (the simulator's contact test: most
/// people, most steps; the length is `hypot`, which costs tens of nanoseconds).
pub fn closer_than(offset: Vec2, reach_m: f64) -> bool {
    !beyond_reach(offset.norm_squared(), reach_m) && offset.norm() < reach_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn farther_than_is_the_length_compared(
            x in -1.0f64..1.0,
            y in -1.0f64..1.0,
            scale in -300i32..300,
            // Reaches from far off the length to within a few ulps of it.
            relative in prop_oneof![-1.0f64..1.0, -1e-12f64..1e-12, -1e-15f64..1e-15],
            sign in prop_oneof![Just(1.0f64), Just(-1.0)],
        ) {
            let s = 2f64.powi(scale);
            let offset = Vec2::new(x * s, y * s);
            let length = offset.norm();
            let reach_m = sign * length * (1.0 + relative);
            prop_assert_eq!(farther_than(offset, reach_m), length > reach_m);
            let exact = length.next_up();
            prop_assert_eq!(farther_than(offset, exact), false);
            prop_assert_eq!(farther_than(offset, length), false);
            prop_assert_eq!(farther_than(offset, length.next_down()), length > length.next_down());
        }
    }

    #[test]
    fn reaches_within_ulps_of_the_length_are_compared_as_lengths() {
        // Where the square and the root round apart: a reach a few ulps from the length.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut unit = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200_000 {
            let offset = Vec2::new(unit() * 20.0, unit() * 20.0);
            let length = offset.norm();
            let mut reach_m = length.next_down().next_down();
            for _ in 0..5 {
                assert_eq!(farther_than(offset, reach_m), length > reach_m, "{offset:?} against {reach_m:e}");
                reach_m = reach_m.next_up();
            }
        }
    }

    #[test]
    fn edge_reaches_are_compared_as_lengths() {
        let v = Vec2::new(3.0, 4.0);
        for reach_m in [0.0, -1.0, 5.0, 5.0f64.next_down(), f64::INFINITY, f64::NAN, f64::MIN_POSITIVE] {
            assert_eq!(farther_than(v, reach_m), v.norm() > reach_m, "reach {reach_m}");
        }
        let tiny = Vec2::new(1e-170, 1e-170);
        assert_eq!(farther_than(tiny, 1e-170), tiny.norm() > 1e-170);
        assert!(within_reach(0.0, f64::INFINITY) && !within_reach(f64::NAN, 1.0));
    }

    proptest! {
        /// The shortcut answers as the length compared, near the reach (within rounding of
        /// it), far from it, and for lengths that under- or overflow when squared.
        #[test]
        fn closer_than_is_the_length_compared_bit_for_bit(
            angle in -4.0..4.0f64,
            reach_m in proptest::prop_oneof![0.0..2.0f64, Just(0.0), Just(1e-170), Just(1e170)],
            ratio in proptest::prop_oneof![0.0..3.0f64, (-4.0..4.0f64).prop_map(|u| 1.0 + u * 1e-10), (-4i32..4).prop_map(|k| 1.0 + k as f64 * f64::EPSILON)],
        ) {
            let offset = Vec2::from_angle(angle) * (reach_m * ratio);
            proptest::prop_assert_eq!(closer_than(offset, reach_m), offset.norm() < reach_m);
        }
    }
}
