//! `eˣ` in four lanes at once, for the social force's potentials.
//!
//! libm's `exp` takes one number a call, and it was a tenth of a social-force crowd step.
//! This one is the classic reduction `eˣ = 2ᵏ·eʳ`, `k = round(x/ln 2)`, `r = x − k·ln 2`
//! (ln 2 split in two, Cody and Waite, so `k·ln 2_hi` is exact), then the Taylor polynomial of
//! `eʳ` to degree 13 on `|r| ≤ ln 2 / 2`, as Agner Fog's vector class library has it, evaluated
//! by Estrin's scheme (a short chain of dependent operations, so that several lanes' and
//! batches' work overlaps). It is written in plain IEEE operations only (no fused multiply-add, which
//! Rust never introduces on its own), so its bits are the same on every platform and in every
//! build, whichever instructions the target has; within 1 ulp of the true value (tested
//! against libm below).
//!
//! Outside `[−708, 709]` the answer is 0 below (the true value is a subnormal under 10⁻³⁰⁷)
//! and `∞` above; NaN stays NaN.

use wide::{f64x4, CmpEq, CmpGt, CmpLt};

/// Below this the answer is 0.
const LOWEST: f64 = -708.0;
/// Above this the answer is `∞`.
const HIGHEST: f64 = 709.0;
/// `ln 2`'s leading bits (few enough that `k·LN2_HI` is exact for every `k` used here).
const LN2_HI: f64 = 0.693_145_751_953_125;
/// `ln 2 − LN2_HI`.
const LN2_LO: f64 = 1.428_606_820_309_417_3e-6;
/// `1.5·2⁵²`: adding and subtracting it rounds a number below 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `eˣ` in every lane.
#[inline]
pub(super) fn exp(x: f64x4) -> f64x4 {
    // Clamped so that `k` stays a normal exponent; the lanes outside are replaced at the end.
    let inside = x.max(f64x4::splat(LOWEST)).min(f64x4::splat(HIGHEST));
    let k = (inside * f64x4::splat(std::f64::consts::LOG2_E) + f64x4::splat(ROUNDER)) - f64x4::splat(ROUNDER);
    let r = (inside - k * f64x4::splat(LN2_HI)) - k * f64x4::splat(LN2_LO);
    // eʳ = 1 + r + r²·p(r), p's coefficients 1/(n + 2)!, by Estrin's scheme: pairs
    // `c₂ᵢ + c₂ᵢ₊₁·r`, then pairs of those with r², then r⁴, then r⁸ — a chain a third as
    // long as Horner's rule.
    let c = |n: f64| f64x4::splat(1.0 / n);
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let pair = |even: f64, odd: f64| c(even) + c(odd) * r;
    let low = (pair(2.0, 6.0) + pair(24.0, 120.0) * r2)
        + (pair(720.0, 5_040.0) + pair(40_320.0, 362_880.0) * r2) * r4;
    let high = (pair(3_628_800.0, 39_916_800.0) + pair(479_001_600.0, 6_227_020_800.0) * r2) * r8;
    let e_r = f64x4::ONE + (r + r2 * (low + high));
    let k = k.to_array();
    let two_k = f64x4::new(std::array::from_fn(|i| f64::from_bits(((k[i] as i64 + 1023) as u64) << 52)));
    let value = e_r * two_k;
    let value = x.cmp_lt(f64x4::splat(LOWEST)).blend(f64x4::ZERO, value);
    let value = x.cmp_gt(f64x4::splat(HIGHEST)).blend(f64x4::splat(f64::INFINITY), value);
    // NaN fails both comparisons and the clamp drops it: put it back.
    x.cmp_eq(x).blend(value, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two positive finite numbers.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    fn one(x: f64) -> f64 {
        exp(f64x4::splat(x)).to_array()[0]
    }

    #[test]
    fn within_one_ulp_of_libm_across_the_range() {
        let mut worst = 0;
        for i in 0..=200_000 {
            let x = LOWEST + (HIGHEST - LOWEST) * (i as f64 / 200_000.0);
            worst = worst.max(ulps(one(x), x.exp()));
        }
        // The social force's range, densely.
        for i in 0..=200_000 {
            let x = -40.0 * (i as f64 / 200_000.0);
            worst = worst.max(ulps(one(x), x.exp()));
        }
        assert!(worst <= 1, "{worst} ulps");
    }

    #[test]
    fn exact_where_the_answer_is_exact_and_the_edges() {
        assert_eq!(one(0.0), 1.0);
        assert_eq!(one(-0.0), 1.0);
        assert_eq!(one(-1000.0), 0.0);
        assert_eq!(one(f64::NEG_INFINITY), 0.0);
        assert_eq!(one(1000.0), f64::INFINITY);
        assert_eq!(one(f64::INFINITY), f64::INFINITY);
        assert!(one(f64::NAN).is_nan());
    }

    #[test]
    fn each_lane_is_its_own_number() {
        let x = [-0.3, -7.25, 2.0, f64::NAN];
        let got = exp(f64x4::new(x)).to_array();
        for (g, x) in got.iter().zip(x) {
            assert!(g.to_bits() == one(x).to_bits() || (g.is_nan() && x.is_nan()));
        }
    }
}
