//! The social force from several neighbours at once: [`SfmParams::pedestrian_force`] for a
//! batch of [`BATCH`], every quantity one `wide::f64x4`, so that the square roots and
//! divisions run two or four lanes at a time (SSE2, AVX) instead of each in turn. Only `exp`
//! and the rare length outside [`hypot_kernel`]'s range are taken one by one.
//!
//! Every lane does the scalar force's operations in the scalar force's order, so each force
//! has its bits (a proptest holds the two together); a batch's unused lanes hold a harmless
//! stand-in neighbour and are never read.

use socnav_core::geometry::hypot_kernel;
use socnav_core::Vec2;
use wide::{f64x4, CmpGt, CmpLt};

use super::SfmParams;
use crate::Neighbour;

/// Neighbours per batch: the lanes of an `f64x4`.
pub(super) const BATCH: usize = 4;

/// The first `len` lanes' lengths `√(x² + y²)`, [`socnav_core::geometry::hypot`]'s bits: the
/// kernel in every lane, then libm for a used lane the kernel cannot answer.
#[inline]
fn lengths(x: f64x4, y: f64x4, len: usize) -> f64x4 {
    let (h, in_range) = hypot_kernel(x, y);
    let outside = !in_range.move_mask() & ((1 << len) - 1);
    if outside == 0 {
        return h;
    }
    let (mut h, x, y) = (h.to_array(), x.to_array(), y.to_array());
    for k in (0..len).filter(|k| outside & (1 << k) != 0) {
        h[k] = x[k].hypot(y[k]);
    }
    f64x4::new(h)
}

/// `v / d`, or zero where `d` is (almost) zero: the scalar force's `unit`, a component at a
/// time.
#[inline]
fn unit_component(v: f64x4, d: f64x4) -> f64x4 {
    d.cmp_gt(f64x4::splat(1e-12)).blend(v / d, f64x4::ZERO)
}

impl SfmParams {
    /// The force on an agent at `r_a` from each of `neighbours` (at most [`BATCH`]) into
    /// `out[..neighbours.len()]`, bit for bit [`Self::pedestrian_force`]'s.
    pub(super) fn pedestrian_forces(&self, r_a: Vec2, neighbours: &[Neighbour], out: &mut [Vec2]) {
        let len = neighbours.len();
        debug_assert!(len <= BATCH && out.len() >= len);
        // Unused lanes: a neighbour standing a metre and a half away, in the kernel's range.
        let stand_in = Neighbour { position: r_a + Vec2::new(1.0, 1.0), velocity: Vec2::ZERO, radius_m: 0.0 };
        let lane = |of: fn(&Neighbour) -> f64| {
            f64x4::new(std::array::from_fn(|k| of(neighbours.get(k).unwrap_or(&stand_in))))
        };
        let rx = f64x4::splat(r_a.x) - lane(|n| n.position.x);
        let ry = f64x4::splat(r_a.y) - lane(|n| n.position.y);
        let step_time = f64x4::splat(self.step_time_s);
        let (sx, sy) = (lane(|n| n.velocity.x) * step_time, lane(|n| n.velocity.y) * step_time);
        let (ahead_x, ahead_y) = (rx - sx, ry - sy);
        let d_now = lengths(rx, ry, len);
        let d_ahead = lengths(ahead_x, ahead_y, len);
        let a = d_now + d_ahead;
        let s2 = sx * sx + sy * sy;
        // `(a² − s²).max(0)`: a non-positive or NaN square is the degenerate ellipse either way.
        let q = a * a - s2;
        let b = f64x4::HALF * q.cmp_gt(f64x4::ZERO).blend(q, f64x4::ZERO).sqrt();
        let sigma = f64x4::splat(self.sigma_m);
        let exponent = (-b / sigma).to_array();
        let potential = f64x4::new(std::array::from_fn(|k| if k < len { exponent[k].exp() } else { 0.0 }))
            * f64x4::splat(self.v0_m2_s2);
        let grad_x = unit_component(rx, d_now) + unit_component(ahead_x, d_ahead);
        let grad_y = unit_component(ry, d_now) + unit_component(ahead_y, d_ahead);
        let scale = potential / sigma * a / (f64x4::splat(4.0) * b);
        let degenerate = b.cmp_lt(f64x4::splat(1e-12));
        let fx = degenerate.blend(f64x4::ZERO, grad_x * scale).to_array();
        let fy = degenerate.blend(f64x4::ZERO, grad_y * scale).to_array();
        for (k, f) in out[..len].iter_mut().enumerate() {
            *f = Vec2::new(fx[k], fy[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn neighbour(p: (f64, f64), v: (f64, f64)) -> Neighbour {
        Neighbour { position: Vec2::new(p.0, p.1), velocity: Vec2::new(v.0, v.1), radius_m: 0.3 }
    }

    proptest::proptest! {
        /// Each force in a batch of any size has the scalar force's bits, near and far, on a
        /// neighbour's next step (the degenerate ellipse) and exactly on the agent.
        #[test]
        fn a_batch_is_the_scalar_force_bit_for_bit(
            r_a in (-20.0..20.0f64, -20.0..20.0f64),
            others in proptest::collection::vec(
                ((-20.0..20.0f64, -20.0..20.0f64), (-2.0..2.0f64, -2.0..2.0f64), 0..4u8), 0..=BATCH),
        ) {
            let p = SfmParams::default();
            let r_a = Vec2::new(r_a.0, r_a.1);
            let neighbours: Vec<Neighbour> = others
                .iter()
                .map(|&(pos, vel, kind)| match kind {
                    // On the agent, standing: both lengths zero.
                    0 => neighbour((r_a.x, r_a.y), (0.0, 0.0)),
                    // The agent on the neighbour's next step: b = 0.
                    1 => neighbour((r_a.x - vel.0 * p.step_time_s, r_a.y - vel.1 * p.step_time_s), vel),
                    // Straight along x: a zero component, which the kernel hands to libm.
                    2 => neighbour((r_a.x + pos.0, r_a.y), (vel.0, 0.0)),
                    _ => neighbour(pos, vel),
                })
                .collect();
            let mut got = [Vec2::ZERO; BATCH];
            p.pedestrian_forces(r_a, &neighbours, &mut got);
            for (n, f) in neighbours.iter().zip(got) {
                let want = p.pedestrian_force(r_a, n);
                proptest::prop_assert_eq!((f.x.to_bits(), f.y.to_bits()), (want.x.to_bits(), want.y.to_bits()));
            }
        }
    }
}
