//! The social forces on one agent, several at once: from up to [`BATCH`] neighbours, or from
//! up to [`BATCH`] obstacle points, every quantity one `wide::f64x4`, so that the square roots
//! and divisions run two or four lanes at a time (SSE2, AVX) and `exp` four
//! ([`super::exp_lanes`]). The one-at-a-time forces ([`SfmParams::pedestrian_force`],
//! [`SfmParams::obstacle_force`]) are these with one lane used, so the two can never disagree.
//!
//! Lengths are `√(x² + y²)`, not `hypot`: the force's lengths are metres, far from where
//! squaring overflows or underflows, and the root is IEEE's, so the bits are the same on every
//! platform. Every division but three per neighbour (the two unit vectors and `a/b`) is a
//! product with a reciprocal taken once. A batch's unused lanes hold a harmless stand-in and
//! are never read.

use socnav_core::Vec2;
use wide::{f64x4, CmpGe, CmpGt, CmpLe, CmpLt};

use super::exp_lanes::exp;
use super::SfmParams;
use crate::Neighbour;

/// Items per batch: the lanes of an `f64x4`.
pub(super) const BATCH: usize = 4;

/// Lengths below this have no direction: their unit vector is zero.
const NO_DIRECTION_M: f64 = 1e-12;

/// `of` each of `items` (at most [`BATCH`]) in its lane, `stand_in`'s in the lanes left over.
#[inline]
fn lanes<T>(items: &[T], stand_in: &T, of: impl Fn(&T) -> f64) -> f64x4 {
    f64x4::new(std::array::from_fn(|k| of(items.get(k).unwrap_or(stand_in))))
}

/// `√(x² + y²)` in each lane.
#[inline]
fn lengths(x: f64x4, y: f64x4) -> f64x4 {
    (x * x + y * y).sqrt()
}

/// `1/d`, or zero where `d` is (almost) zero.
#[inline]
fn reciprocal_or_zero(d: f64x4, below: f64) -> f64x4 {
    d.cmp_gt(f64x4::splat(below)).blend(f64x4::ONE / d, f64x4::ZERO)
}

/// The first lane of `(x, y)`: a force computed alone.
#[inline]
pub(super) fn first_lane((x, y): (f64x4, f64x4)) -> Vec2 {
    Vec2::new(x.to_array()[0], y.to_array()[0])
}

/// Lanes `x`, `y` into `out[..len]`.
#[cfg(test)]
fn write(x: f64x4, y: f64x4, out: &mut [Vec2]) {
    let (x, y) = (x.to_array(), y.to_array());
    for (k, f) in out.iter_mut().enumerate() {
        *f = Vec2::new(x[k], y[k]);
    }
}

impl SfmParams {
    /// The force on an agent at `r_a` from each of `neighbours` (at most [`BATCH`]) into
    /// `out[..neighbours.len()]`.
    #[cfg(test)]
    pub(super) fn pedestrian_forces(&self, r_a: Vec2, neighbours: &[Neighbour], out: &mut [Vec2]) {
        let (x, y) = self.pedestrian_force_lanes(r_a, neighbours);
        write(x, y, &mut out[..neighbours.len()]);
    }

    /// The force on an agent at `r_a` from each of `neighbours` (at most [`BATCH`]), as lanes
    /// `(x, y)`: `−∇V = (V/σ)·a/(4b)·(r̂_ab + (r_ab − s_b)^)` with `a = |r_ab| + |r_ab − s_b|`,
    /// `b = ½√(a² − s²)`, zero where the ellipse degenerates (`b = 0`).
    #[inline]
    pub(super) fn pedestrian_force_lanes(&self, r_a: Vec2, neighbours: &[Neighbour]) -> (f64x4, f64x4) {
        debug_assert!(neighbours.len() <= BATCH);
        // Unused lanes: a neighbour standing a metre and a half away.
        let stand_in = Neighbour { position: r_a + Vec2::new(1.0, 1.0), velocity: Vec2::ZERO, radius_m: 0.0 };
        let rx = f64x4::splat(r_a.x) - lanes(neighbours, &stand_in, |n| n.position.x);
        let ry = f64x4::splat(r_a.y) - lanes(neighbours, &stand_in, |n| n.position.y);
        let step_time = f64x4::splat(self.step_time_s);
        let sx = lanes(neighbours, &stand_in, |n| n.velocity.x) * step_time;
        let sy = lanes(neighbours, &stand_in, |n| n.velocity.y) * step_time;
        let (ahead_x, ahead_y) = (rx - sx, ry - sy);
        let d_now = lengths(rx, ry);
        let d_ahead = lengths(ahead_x, ahead_y);
        let a = d_now + d_ahead;
        // `(a² − s²).max(0)`: a non-positive or NaN square is the degenerate ellipse either way.
        let q = a * a - (sx * sx + sy * sy);
        let b = f64x4::HALF * q.cmp_gt(f64x4::ZERO).blend(q, f64x4::ZERO).sqrt();
        let (to_now, to_ahead) =
            (reciprocal_or_zero(d_now, NO_DIRECTION_M), reciprocal_or_zero(d_ahead, NO_DIRECTION_M));
        let grad_x = rx * to_now + ahead_x * to_ahead;
        let grad_y = ry * to_now + ahead_y * to_ahead;
        let potential = exp(-b * f64x4::splat(1.0 / self.sigma_m));
        let scale = f64x4::splat(self.v0_m2_s2 / (4.0 * self.sigma_m)) * potential * a / b;
        let degenerate = b.cmp_lt(f64x4::splat(NO_DIRECTION_M));
        (degenerate.blend(f64x4::ZERO, grad_x * scale), degenerate.blend(f64x4::ZERO, grad_y * scale))
    }

    /// The force on an agent at `r_a` from each obstacle's closest point in `points` (at most
    /// [`BATCH`]) into `out[..points.len()]`.
    #[cfg(test)]
    pub(super) fn obstacle_forces(&self, r_a: Vec2, points: &[Vec2], out: &mut [Vec2]) {
        let (x, y) = self.obstacle_force_lanes(r_a, points);
        write(x, y, &mut out[..points.len()]);
    }

    /// The force on an agent at `r_a` from each obstacle's closest point in `points` (at most
    /// [`BATCH`]), as lanes `(x, y)`: `(U0/R)·exp(−|r_aB|/R)·r̂_aB`, zero on the point.
    #[inline]
    pub(super) fn obstacle_force_lanes(&self, r_a: Vec2, points: &[Vec2]) -> (f64x4, f64x4) {
        debug_assert!(points.len() <= BATCH);
        let stand_in = r_a + Vec2::new(1.0, 1.0);
        let rx = f64x4::splat(r_a.x) - lanes(points, &stand_in, |c| c.x);
        let ry = f64x4::splat(r_a.y) - lanes(points, &stand_in, |c| c.y);
        let d = lengths(rx, ry);
        let range = self.obstacle_range_m;
        let magnitude = f64x4::splat(self.u0_m2_s2 / range) * exp(-d * f64x4::splat(1.0 / range));
        let per_metre = reciprocal_or_zero(d, 1e-9) * magnitude;
        (rx * per_metre, ry * per_metre)
    }

    /// Adds the first `len` forces of lanes `(x, y)` to `total`, in lane order, each weighted
    /// by whether its source lies within the field of view around `heading` (a unit vector or
    /// zero; `cos_half_view` is cos φ): 1 inside, `outside_view_weight` outside. The source of
    /// a repulsion lies along `−f`.
    #[inline]
    pub(super) fn add_weighted(
        &self,
        total: &mut Vec2,
        (x, y): (f64x4, f64x4),
        len: usize,
        heading: Vec2,
        cos_half_view: f64,
    ) {
        let along = f64x4::splat(heading.x) * -x + f64x4::splat(heading.y) * -y;
        // `along ≥ |f|·cos φ` without the root: by the squares, on the side of zero that
        // `along` and cos φ are on.
        let ahead = along.cmp_ge(f64x4::ZERO);
        let (along_sq, reach_sq) =
            (along * along, (x * x + y * y) * f64x4::splat(cos_half_view * cos_half_view));
        let seen = if cos_half_view < 0.0 {
            ahead | along_sq.cmp_le(reach_sq)
        } else {
            ahead & along_sq.cmp_ge(reach_sq)
        };
        let weight = seen.blend(f64x4::ONE, f64x4::splat(self.outside_view_weight));
        let (x, y) = ((x * weight).to_array(), (y * weight).to_array());
        for k in 0..len {
            *total += Vec2::new(x[k], y[k]);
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
        /// Each force in a batch of any size is the force computed alone, bit for bit, near
        /// and far, on a neighbour's next step (the degenerate ellipse) and exactly on the
        /// agent: no lane reads another.
        #[test]
        fn a_batch_is_each_force_alone_bit_for_bit(
            r_a in (-20.0..20.0f64, -20.0..20.0f64),
            others in proptest::collection::vec(
                ((-20.0..20.0f64, -20.0..20.0f64), (-2.0..2.0f64, -2.0..2.0f64), 0..3u8), 0..=BATCH),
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
                    _ => neighbour(pos, vel),
                })
                .collect();
            let mut got = [Vec2::ZERO; BATCH];
            p.pedestrian_forces(r_a, &neighbours, &mut got);
            for (n, f) in neighbours.iter().zip(got) {
                let want = p.pedestrian_force(r_a, n);
                proptest::prop_assert_eq!((f.x.to_bits(), f.y.to_bits()), (want.x.to_bits(), want.y.to_bits()));
            }
            let points: Vec<Vec2> = neighbours.iter().map(|n| n.position).collect();
            p.obstacle_forces(r_a, &points, &mut got);
            for (c, f) in points.iter().zip(got) {
                let want = p.obstacle_force(r_a, *c);
                proptest::prop_assert_eq!((f.x.to_bits(), f.y.to_bits()), (want.x.to_bits(), want.y.to_bits()));
            }
        }

        /// The lanes weigh each force as the field of view has it (`SfmParams::in_view` of the
        /// force's source, along `−f`) and add them in order.
        #[test]
        fn forces_are_weighed_by_the_field_of_view_and_added_in_order(
            heading_rad in -4.0..4.0f64,
            view in 0.0..360.0f64,
            forces in proptest::collection::vec((-5.0..5.0f64, -5.0..5.0f64), 0..=BATCH),
        ) {
            let p = SfmParams { field_of_view_deg: view, ..SfmParams::default() };
            let heading = Vec2::from_angle(heading_rad);
            let cos_half_view = (view.to_radians() * 0.5).cos();
            let lane = |of: fn(&(f64, f64)) -> f64| f64x4::new(std::array::from_fn(|k| forces.get(k).map_or(0.0, of)));
            let mut got = Vec2::new(0.25, -0.5);
            p.add_weighted(&mut got, (lane(|f| f.0), lane(|f| f.1)), forces.len(), heading, cos_half_view);
            let mut want = Vec2::new(0.25, -0.5);
            for &(x, y) in &forces {
                let f = Vec2::new(x, y);
                want += f * if p.in_view(heading, -f) { 1.0 } else { p.outside_view_weight };
            }
            proptest::prop_assert_eq!((got.x.to_bits(), got.y.to_bits()), (want.x.to_bits(), want.y.to_bits()));
        }
    }
}
