//! Plain-data 2-D geometry in SI units: metres, radians, right-handed world frame
//! (x forward/east, y left/north, angles counter-clockwise from +x).
//!
//! [`Vec2`] and [`Pose2`] are `#[repr(C)]` so they can live inside messages; they convert to
//! and from nalgebra for any real linear algebra.

use nalgebra::{Isometry2, Point2, Vector2};
use serde::{Deserialize, Serialize};

mod body_step;
mod hypot;
mod reach;
mod swept;
pub use body_step::{integrate_body_velocity, BodyStep};
pub use hypot::{hypot, hypot_kernel, HypotLanes};
pub use reach::{beyond_reach, closer_than, farther_than, within_reach};
pub use swept::closest_offset_over_step;

/// A point or vector in the plane, in metres (or m/s for velocities).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec2 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
}

impl Vec2 {
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// Builds a vector from its components.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Unit vector at `angle_rad` from +x.
    pub fn from_angle(angle_rad: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        Self::new(c, s)
    }

    /// Euclidean length ([`hypot`]: `f64::hypot`'s bits, inlined). A plain `√(x² + y²)` is
    /// faster, but it differs in the last bit, and that alone turned TEB's seed-1 doorway
    /// episode into a collision (a robot standing in the door, dithering, walked into); it
    /// stays out until TEB is robust to it.
    #[inline]
    pub fn norm(self) -> f64 {
        hypot(self.x, self.y)
    }

    /// Squared length.
    pub fn norm_squared(self) -> f64 {
        self.x * self.x + self.y * self.y
    }

    /// Dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }

    /// 2-D cross product (z of the 3-D cross product), `self.x * other.y - self.y * other.x`.
    pub fn cross(self, other: Vec2) -> f64 {
        self.x * other.y - self.y * other.x
    }

    /// Distance to another point.
    #[inline]
    pub fn distance(self, other: Vec2) -> f64 {
        (self - other).norm()
    }

    /// The vector scaled to unit length, or zero when it is (almost) zero.
    #[inline]
    pub fn normalized_or_zero(self) -> Vec2 {
        self.unit_given_norm(self.norm())
    }

    /// [`Self::normalized_or_zero`] where the length `norm` (`self.norm()`) is already known,
    /// so as not to take the root twice.
    #[inline]
    pub fn unit_given_norm(self, norm: f64) -> Vec2 {
        if norm > 1e-12 {
            self / norm
        } else {
            Vec2::ZERO
        }
    }

    /// The vector shortened to length `max` if it is longer.
    #[inline]
    pub fn clamp_norm(self, max: f64) -> Vec2 {
        let n = self.norm();
        if n > max && n > 0.0 {
            self * (max / n)
        } else {
            self
        }
    }

    /// Rotated by `angle_rad` counter-clockwise.
    pub fn rotated(self, angle_rad: f64) -> Vec2 {
        let (s, c) = angle_rad.sin_cos();
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }

    /// The vector rotated by +90°.
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }

    /// Angle from +x in radians, in (-π, π].
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }

    /// Both components finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// Linear interpolation `self + (other - self) * t`.
    pub fn lerp(self, other: Vec2, t: f64) -> Vec2 {
        self + (other - self) * t
    }

    /// As a nalgebra vector.
    pub fn to_vector(self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// As a nalgebra point.
    pub fn to_point(self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }
}

impl From<Vector2<f64>> for Vec2 {
    fn from(v: Vector2<f64>) -> Self {
        Vec2::new(v.x, v.y)
    }
}

impl From<Point2<f64>> for Vec2 {
    fn from(p: Point2<f64>) -> Self {
        Vec2::new(p.x, p.y)
    }
}

impl From<[f64; 2]> for Vec2 {
    fn from(a: [f64; 2]) -> Self {
        Vec2::new(a[0], a[1])
    }
}

impl std::ops::Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl std::ops::AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl std::ops::Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl std::ops::Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }
}

impl std::ops::Div<f64> for Vec2 {
    type Output = Vec2;
    fn div(self, s: f64) -> Vec2 {
        Vec2::new(self.x / s, self.y / s)
    }
}

impl std::ops::Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// A planar pose: position in metres and heading `theta_rad` from +x.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// Position of the frame origin in the world frame.
    pub position: Vec2,
    /// Heading in radians, counter-clockwise from the world +x axis, in (-π, π].
    pub theta_rad: f64,
}

impl Pose2 {
    /// Builds a pose; the heading is normalised to (-π, π].
    pub fn new(x: f64, y: f64, theta_rad: f64) -> Self {
        Self { position: Vec2::new(x, y), theta_rad: normalize_angle(theta_rad) }
    }

    /// Unit vector along the heading.
    pub fn heading(&self) -> Vec2 {
        Vec2::from_angle(self.theta_rad)
    }

    /// A point given in this pose's body frame, expressed in the world frame.
    pub fn transform_point(&self, body: Vec2) -> Vec2 {
        self.position + body.rotated(self.theta_rad)
    }

    /// A world point expressed in this pose's body frame.
    pub fn inverse_transform_point(&self, world: Vec2) -> Vec2 {
        (world - self.position).rotated(-self.theta_rad)
    }

    /// All components finite.
    pub fn is_finite(&self) -> bool {
        self.position.is_finite() && self.theta_rad.is_finite()
    }

    /// As a nalgebra isometry.
    pub fn to_isometry(&self) -> Isometry2<f64> {
        Isometry2::new(self.position.to_vector(), self.theta_rad)
    }
}

/// Wraps an angle to (-π, π].
pub fn normalize_angle(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    // `angle_rad.rem_euclid(TAU)` written out, so that an angle within one turn (nearly every
    // one: a heading plus a step's turn) skips the floating-point remainder, a library call:
    // there `angle_rad % TAU` is `angle_rad` exactly, so the result is bit for bit the same.
    let r = if angle_rad.abs() < TAU { angle_rad } else { angle_rad % TAU };
    let mut a = if r < 0.0 { r + TAU } else { r };
    if a > PI {
        a -= TAU;
    }
    a
}

/// Distance from point `p` to the segment `a`–`b`, and the closest point on it.
pub fn closest_point_on_segment(p: Vec2, a: Vec2, b: Vec2) -> (f64, Vec2) {
    let c = nearest_point_on_segment(p, a, b);
    (p.distance(c), c)
}

/// The point of the segment `a`–`b` closest to `p` (the point [`closest_point_on_segment`]
/// gives, without the distance's square root).
pub fn nearest_point_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 { ((p - a).dot(ab) / len_sq).clamp(0.0, 1.0) } else { 0.0 };
    a + ab * t
}

/// Time until two discs at relative position `dp` closing at relative velocity `dv` touch,
/// given the sum of their radii, s: 0 when they already overlap, `None` when at these
/// velocities they never do. (The time to collision of social-navigation metrics and planners.)
pub fn time_to_collision(dp: Vec2, dv: Vec2, radii: f64) -> Option<f64> {
    let c = dp.norm_squared() - radii * radii;
    if c <= 0.0 {
        return Some(0.0);
    }
    let a = dv.norm_squared();
    let b = dp.dot(dv);
    if a < 1e-12 || b >= 0.0 {
        return None;
    }
    let disc = b * b - a * c;
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// The wrap as it was written before its fast path: `rem_euclid`.
    fn normalize_angle_by_rem_euclid(angle_rad: f64) -> f64 {
        use std::f64::consts::TAU;
        if !angle_rad.is_finite() {
            return angle_rad;
        }
        let mut a = angle_rad.rem_euclid(TAU);
        if a > PI {
            a -= TAU;
        }
        a
    }

    proptest! {
        /// The fast path changes no bit: any finite angle (small ones, ones of many turns, any bit
        /// pattern) wraps exactly as `rem_euclid` wraps it.
        #[test]
        fn normalize_angle_is_bit_for_bit_the_rem_euclid_wrap(
            small in -7.0..7.0f64,
            turns in -1e6..1e6f64,
            bits in any::<u64>(),
        ) {
            for a in [small, turns, f64::from_bits(bits), -0.0, PI, -PI, 2.0 * PI, -2.0 * PI] {
                prop_assert_eq!(normalize_angle(a).to_bits(), normalize_angle_by_rem_euclid(a).to_bits(), "{}", a);
            }
        }
    }

    #[test]
    fn normalize_angle_wraps_into_half_open_interval() {
        assert!((normalize_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((normalize_angle(-PI) - PI).abs() < 1e-12);
        assert!((normalize_angle(0.5)).abs() - 0.5 < 1e-12);
    }

    #[test]
    fn segment_distance_hand_computed() {
        let (d, c) = closest_point_on_segment(Vec2::new(1.0, 1.0), Vec2::ZERO, Vec2::new(2.0, 0.0));
        assert!((d - 1.0).abs() < 1e-12);
        assert_eq!(c, Vec2::new(1.0, 0.0));
        let (d, _) = closest_point_on_segment(Vec2::new(-3.0, 4.0), Vec2::ZERO, Vec2::new(2.0, 0.0));
        assert!((d - 5.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn normalized_angle_is_in_range_and_equivalent(a in -1e4f64..1e4) {
            let n = normalize_angle(a);
            prop_assert!(n > -PI - 1e-12 && n <= PI + 1e-12);
            prop_assert!(((a - n) / (2.0 * PI) - ((a - n) / (2.0 * PI)).round()).abs() < 1e-6);
        }

        #[test]
        fn transform_round_trips(x in -50.0f64..50.0, y in -50.0f64..50.0, th in -10.0f64..10.0,
                                 px in -50.0f64..50.0, py in -50.0f64..50.0) {
            let pose = Pose2::new(x, y, th);
            let p = Vec2::new(px, py);
            let back = pose.transform_point(pose.inverse_transform_point(p));
            prop_assert!(back.distance(p) < 1e-9);
            let iso = pose.to_isometry();
            let na = iso.transform_point(&p.to_point());
            prop_assert!(Vec2::from(na).distance(pose.transform_point(p)) < 1e-9);
        }

        #[test]
        fn rotation_preserves_length(x in -50.0f64..50.0, y in -50.0f64..50.0, th in -10.0f64..10.0) {
            let v = Vec2::new(x, y);
            prop_assert!((v.rotated(th).norm() - v.norm()).abs() < 1e-9);
        }

        #[test]
        fn segment_distance_is_at_most_endpoint_distance(
            px in -10.0f64..10.0, py in -10.0f64..10.0, ax in -10.0f64..10.0,
            ay in -10.0f64..10.0, bx in -10.0f64..10.0, by in -10.0f64..10.0) {
            let (p, a, b) = (Vec2::new(px, py), Vec2::new(ax, ay), Vec2::new(bx, by));
            let (d, c) = closest_point_on_segment(p, a, b);
            prop_assert!(d <= p.distance(a) + 1e-9 && d <= p.distance(b) + 1e-9);
            prop_assert!((c.distance(p) - d).abs() < 1e-9);
        }
    }
}
