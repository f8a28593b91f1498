//! The route the candidates are built around: a polyline from the robot to its goal (around
//! walls), parameterised by arc length, and the candidate paths offset sideways from it.

use socnav_core::Vec2;

/// A polyline with cumulative arc lengths.
#[derive(Debug, Default)]
pub struct Route {
    points: Vec<Vec2>,
    arc_m: Vec<f64>,
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl Route {
    /// Rebuilds the route `start → waypoints…` in place (the buffers are reused).
    pub fn rebuild(&mut self, start: Vec2, waypoints: &[Vec2]) {
        self.points.clear();
        self.arc_m.clear();
        self.points.push(start);
        self.arc_m.push(0.0);
        for &w in waypoints {
            let last = *self.points.last().unwrap_or(&start);
            let d = last.distance(w);
            if d > 1e-6 {
                self.points.push(w);
                self.arc_m.push(self.length_m() + d);
            }
        }
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.arc_m.last().copied().unwrap_or(0.0)
    }

    /// The point at arc length `s` (clamped to the route) and the unit direction there.
    pub fn at(&self, s: f64) -> (Vec2, Vec2) {
        let n = self.points.len();
        if n < 2 {
            let p = self.points.first().copied().unwrap_or(Vec2::ZERO);
            return (p, Vec2::new(1.0, 0.0));
        }
        let s = s.clamp(0.0, self.length_m());
        let i = self.arc_m.partition_point(|&a| a <= s).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let seg = self.arc_m[i] - self.arc_m[i - 1];
        let frac = if seg > 0.0 { (s - self.arc_m[i - 1]) / seg } else { 0.0 };
        (a.lerp(b, frac), (b - a).normalized_or_zero())
    }

    /// The point of a candidate path at arc length `s`: the route shifted `offset_m` to its
    /// left (negative: right), eased in over `ramp_m` from the start and out over the last
    /// `ramp_m` before the goal, so every candidate starts at the robot and ends at the goal.
    pub fn offset_point(&self, s: f64, offset_m: f64, ramp_m: f64) -> Vec2 {
        let (p, dir) = self.at(s);
        let ease = smoothstep(s / ramp_m) * smoothstep((self.length_m() - s) / ramp_m);
        p + dir.perp() * (offset_m * ease)
    }

    /// The route point nearest to `p`: its arc length and its distance from `p`, m.
    pub fn nearest(&self, p: Vec2) -> (f64, f64) {
        if self.points.len() < 2 {
            return (0.0, self.points.first().map_or(0.0, |&q| p.distance(q)));
        }
        let mut best = (0.0, f64::INFINITY);
        for i in 1..self.points.len() {
            let (a, b) = (self.points[i - 1], self.points[i]);
            let ab = b - a;
            let len2 = ab.norm_squared();
            let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let d = p.distance(a + ab * t);
            if d < best.1 {
                best = (self.arc_m[i - 1] + t * (self.arc_m[i] - self.arc_m[i - 1]), d);
            }
        }
        best
    }

    /// Route length still to go from a point `lateral_m` from the route at arc length `arc_m`
    /// ([`Self::nearest`]): the route after it, plus `lateral_weight` times the distance to it,
    /// m. (A robot 1 m beside the route has far less than 1 m more to drive: the way back is a
    /// gentle diagonal.)
    pub fn remaining_from(&self, (arc_m, lateral_m): (f64, f64), lateral_weight: f64) -> f64 {
        if self.points.len() < 2 {
            return lateral_m;
        }
        lateral_weight * lateral_m + self.length_m() - arc_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_shaped_route_by_hand() {
        let mut r = Route::default();
        r.rebuild(Vec2::ZERO, &[Vec2::new(3.0, 0.0), Vec2::new(3.0, 4.0)]);
        assert_eq!(r.length_m(), 7.0);
        assert_eq!(r.at(1.5).0, Vec2::new(1.5, 0.0));
        assert_eq!(r.at(5.0), (Vec2::new(3.0, 2.0), Vec2::new(0.0, 1.0)));
        assert!((r.nearest(Vec2::new(3.5, 2.0)).0 - 5.0).abs() < 1e-12);
        assert!((r.nearest(Vec2::new(1.0, -0.4)).0 - 1.0).abs() < 1e-12);
        assert_eq!(r.at(99.0).0, Vec2::new(3.0, 4.0));
        // 1 m left of the first leg, past the ramp: (x, 1).
        assert!((r.offset_point(2.0, 1.0, 1.0) - Vec2::new(2.0, 1.0)).norm() < 1e-12);
        // Every candidate starts at the robot and ends at the goal.
        assert_eq!(r.offset_point(0.0, 1.0, 1.0), Vec2::ZERO);
        assert_eq!(r.offset_point(7.0, -1.0, 1.0), Vec2::new(3.0, 4.0));
        // From (1, 1): 1 m to the route at (1, 0), then 6 m along it.
        assert!((r.remaining_from(r.nearest(Vec2::new(1.0, 1.0)), 1.0) - 7.0).abs() < 1e-12);
        assert!((r.remaining_from(r.nearest(Vec2::new(1.0, 1.0)), 0.25) - 6.25).abs() < 1e-12);
        assert!(r.remaining_from(r.nearest(Vec2::new(3.0, 4.0)), 1.0).abs() < 1e-12);
    }
}
