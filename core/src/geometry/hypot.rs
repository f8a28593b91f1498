//! The Euclidean length of `(x, y)` without a libm call on the common path.
//!
//! [`hypot`] gives `f64::hypot`'s bits where socnav's lengths live (metres to kilometres,
//! nothing tiny or huge), so every episode is the one it was. It inlines Borges' corrected
//! square root ("An improved algorithm for hypot(a, b)", C. F. Borges, arXiv:1904.09481,
//! MyHypot3): `h = √(x² + y²)`, then one Newton-like correction computed without
//! cancellation. That is the algorithm glibc's `hypot` has used since 2.35 on targets without a
//! fused multiply-add in the build, as x86-64's generic libm; the test below holds the two to
//! the same bits there. Anything outside the kernel's range — an operand that is zero,
//! negligible against the other, subnormal, huge, infinite or NaN — goes to `f64::hypot`
//! itself, so those answers are libm's by construction.
//!
//! Why: `hypot` was a third of a crowd step under the social force model, and libm's call
//! takes one length at a time. [`hypot_kernel`] takes four (`wide::f64x4`) for code that
//! batches its lengths, with each lane [`hypot`]'s bits. (The social force itself has since
//! moved to `√(x² + y²)` in its own batches, `socnav-crowd`'s `sfm::pedestrian_batch`.) The
//! scalar and the batched code must agree on every platform, not only where libm's `hypot` is
//! this algorithm, so [`super::Vec2::norm`] uses it too; alone, in scalar code, it costs about
//! what the library's call does (docs/PROFILE.md).

use std::ops::{Add, BitAnd, Div, Mul, Sub};

use wide::{f64x4, CmpLe, CmpLt};

/// `ay` below this, or `ax` above [`LARGE`], leaves the kernel's range: squaring stays clear of
/// underflow and overflow between them with room to spare (2⁻⁹⁰⁰ and 2¹⁰⁰⁰).
const TINY: f64 = power_of_two(-450);
/// See [`TINY`].
const LARGE: f64 = power_of_two(500);
/// `ay ≤ ax·EPS`: `ay` cannot move `ax`'s last bit; libm answers `ax + ay`.
const EPS: f64 = power_of_two(-54);

/// 2ⁿ for a normal `n` (−1022 ≤ n ≤ 1023).
const fn power_of_two(n: i64) -> f64 {
    f64::from_bits(((1023 + n) as u64) << 52)
}

/// `√(x² + y²)`, the bits of `x.hypot(y)` on glibc ≥ 2.35 (x86-64), within one unit in the
/// last place of the true length everywhere.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    let (h, in_range) = hypot_kernel(x, y);
    if in_range {
        h
    } else {
        x.hypot(y)
    }
}

/// [`hypot`]'s kernel without its fallback, for code that takes many lengths in a batch: the
/// corrected root and whether it is the answer (`false`: the operands are outside the kernel's
/// range and the root is meaningless; `f64::hypot` answers). On one `f64` or on four lanes at
/// once (`wide::f64x4`), with no branch; [`hypot`] is this and the fallback, so every lane
/// has [`hypot`]'s bits.
#[inline]
pub fn hypot_kernel<L: HypotLanes>(x: L, y: L) -> (L, L::Mask) {
    let (x_abs, y_abs) = (x.abs(), y.abs());
    let swap = x_abs.lt(y_abs);
    let ax = L::select(swap, y_abs, x_abs);
    let ay = L::select(swap, x_abs, y_abs);
    // NaN fails every comparison and so leaves with the rest.
    let in_range = ax.le(L::splat(LARGE)) & L::splat(TINY).le(ay) & (ax * L::splat(EPS)).lt(ay);
    (corrected_root(ax, ay), in_range)
}

/// Borges' MyHypot3 for `ax ≥ ay > 0` in range: the rounded root, less its error estimated
/// from the exact residual `h² − ax² − ay²`, split one of two ways so that no term cancels.
/// Both splits are computed and one is kept, rather than branching, so that lanes can take
/// different ones; each split's operations are the paper's, so the bits are too.
#[inline]
fn corrected_root<L: HypotLanes>(ax: L, ay: L) -> L {
    let (two, four) = (L::splat(2.0), L::splat(4.0));
    let h = (ax * ax + ay * ay).sqrt();
    let near_ay = h - ay;
    let near = (ax * (two * near_ay - ax), (near_ay - two * (ax - ay)) * near_ay);
    let near_ax = h - ax;
    let far = (two * near_ax * (ax - two * ay), (four * near_ax - ay) * ay + near_ax * near_ax);
    let near_side = h.le(two * ay);
    let (t1, t2) = (L::select(near_side, near.0, far.0), L::select(near_side, near.1, far.1));
    h - (t1 + t2) / (two * h)
}

/// What [`hypot_kernel`] computes with: IEEE arithmetic, square root, comparisons and a
/// lane-wise choice, on one number or several.
pub trait HypotLanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Per-lane truth.
    type Mask: Copy + BitAnd<Output = Self::Mask>;
    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// `self < other`, false where either is NaN.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self ≤ other`, false where either is NaN.
    fn le(self, other: Self) -> Self::Mask;
    /// `if_true` where `mask` holds, else `if_false`.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;
}

impl HypotLanes for f64 {
    type Mask = bool;
    #[inline]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask {
            if_true
        } else {
            if_false
        }
    }
}

impl HypotLanes for f64x4 {
    type Mask = f64x4;
    #[inline]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
    #[inline]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline]
    fn lt(self, other: Self) -> f64x4 {
        self.cmp_lt(other)
    }
    #[inline]
    fn le(self, other: Self) -> f64x4 {
        self.cmp_le(other)
    }
    #[inline]
    fn select(mask: f64x4, if_true: Self, if_false: Self) -> Self {
        mask.blend(if_true, if_false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x` as an unbiased exponent and mantissa bits, over the whole finite range.
    fn spread(exponent: i32, mantissa: u64, negative: bool) -> f64 {
        let v = f64::from_bits(((exponent + 1023) as u64) << 52 | (mantissa & ((1 << 52) - 1)));
        if negative {
            -v
        } else {
            v
        }
    }

    /// The true length's error in units of the last place of `h`, from a double-double sum of
    /// squares (exact to far below one unit for operands in the kernel's range).
    fn error_ulps(x: f64, y: f64, h: f64) -> f64 {
        let (ax, ay) = (x.abs(), y.abs());
        let (xx, xx_lo) = (ax * ax, ax.mul_add(ax, -(ax * ax)));
        let (yy, yy_lo) = (ay * ay, ay.mul_add(ay, -(ay * ay)));
        let (hh, hh_lo) = (h * h, h.mul_add(h, -(h * h)));
        // h² − (x² + y²), exactly enough: each product's rounding error is carried.
        let residual = ((hh - xx - yy) + (hh_lo - xx_lo - yy_lo)) / (2.0 * h);
        let ulp = f64::from_bits(h.to_bits() + 1) - h;
        residual.abs() / ulp
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]

        /// Within one unit in the last place wherever the kernel answers, on any platform.
        #[test]
        fn within_one_ulp_of_the_true_length(
            ex in -440..490i32, mx: u64, dy in 0..60i32, my: u64, sx: bool, sy: bool,
        ) {
            let (x, y) = (spread(ex, mx, sx), spread(ex - dy, my, sy));
            let h = hypot(x, y);
            proptest::prop_assert!(error_ulps(x, y, h) < 1.0, "hypot({x:e}, {y:e}) = {h:e}");
        }

        /// The same bits as the platform's `hypot` for lengths as socnav meets them
        /// (micrometres to kilometres) and across the whole range. glibc ≥ 2.35 only: other
        /// libms round their last bit their own way.
        #[test]
        #[cfg(all(target_os = "linux", target_env = "gnu", target_arch = "x86_64"))]
        fn the_bits_of_glibc_hypot(
            ex in proptest::prop_oneof![-20..12i32, -1022..1024i32],
            mx: u64, dy in proptest::prop_oneof![0..8i32, 0..80i32], my: u64, sx: bool, sy: bool,
        ) {
            let (x, y) = (spread(ex, mx, sx), spread((ex - dy).max(-1022), my, sy));
            for (a, b) in [(x, y), (y, x)] {
                proptest::prop_assert_eq!(hypot(a, b).to_bits(), a.hypot(b).to_bits(), "hypot({:e}, {:e})", a, b);
            }
        }
    }

    proptest::proptest! {
        /// Four lanes at once give each lane the one-number kernel's answer, bit for bit, in
        /// range or not.
        #[test]
        fn four_lanes_are_four_single_kernels(
            lanes in proptest::array::uniform4((-30..30i32, proptest::prelude::any::<u64>(), 0..70i32, proptest::prelude::any::<u64>(), proptest::prelude::any::<bool>())),
        ) {
            let x: [f64; 4] = std::array::from_fn(|k| spread(lanes[k].0, lanes[k].1, lanes[k].4));
            let y: [f64; 4] = std::array::from_fn(|k| spread(lanes[k].0 - lanes[k].2, lanes[k].3, false));
            let (h, ok) = hypot_kernel(f64x4::new(x), f64x4::new(y));
            let ok = ok.move_mask();
            for k in 0..4 {
                let (h1, ok1) = hypot_kernel(x[k], y[k]);
                proptest::prop_assert_eq!(ok & (1 << k) != 0, ok1);
                if ok1 {
                    proptest::prop_assert_eq!(h.to_array()[k].to_bits(), h1.to_bits());
                }
            }
        }
    }

    #[test]
    fn the_range_bounds_are_the_powers_of_two_they_name() {
        assert_eq!((TINY, LARGE, EPS), (2f64.powi(-450), 2f64.powi(500), 2f64.powi(-54)));
    }

    #[test]
    fn edges_are_libms() {
        let cases = [
            (0.0, 0.0),
            (-0.0, 3.0),
            (3.0, 4.0),
            (1.0, 1e-300),
            (5e-324, 5e-324),
            (1e308, 1e308),
            (f64::INFINITY, f64::NAN),
            (f64::NAN, 1.0),
            (f64::NEG_INFINITY, 2.0),
        ];
        for (x, y) in cases {
            let (ours, libm) = (hypot(x, y), x.hypot(y));
            assert!(ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan()), "{x:e}, {y:e}");
        }
        assert_eq!(hypot(3.0, 4.0), 5.0);
    }
}
