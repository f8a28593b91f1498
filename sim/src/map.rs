//! The static map: obstacles as parry2d shapes, with the queries the simulator needs
//! (distance, ray casts) and rasterisation into occupancy images. The crowd models' closest
//! points ([`StaticMap::nearby_points`], every person every step) come from the obstacles' own
//! outlines in `f64` instead (a segment's nearest point; the nearest over a polygon's edges;
//! the disc's rim), without parry's single precision and dynamic dispatch.

use parry2d::math::{Isometry, Point, Real, Vector};
use parry2d::query::Ray;
use parry2d::shape::SharedShape;
use serde::{Deserialize, Serialize};
use socnav_core::geometry::nearest_point_on_segment;
use socnav_core::{OccupancyImage, Vec2};

/// True when the vertices, in either winding, form a convex polygon.
pub fn is_convex(points: &[[f64; 2]]) -> bool {
    let n = points.len();
    if n < 3 {
        return false;
    }
    let mut sign = 0.0f64;
    for i in 0..n {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if cross.abs() < 1e-12 {
            continue;
        }
        if sign != 0.0 && cross.signum() != sign {
            return false;
        }
        sign = cross.signum();
    }
    sign != 0.0
}

/// A static obstacle.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A wall segment from `a` to `b`.
    Segment {
        /// One end, m.
        a: [f64; 2],
        /// Other end, m.
        b: [f64; 2],
    },
    /// A convex polygon (vertices in order, m).
    Polygon {
        /// Vertices.
        points: Vec<[f64; 2]>,
    },
    /// A disc.
    Circle {
        /// Centre, m.
        center: [f64; 2],
        /// Radius, m.
        radius_m: f64,
    },
}

/// A convex polygon shape from vertices, or `None` when they are not convex.
pub fn convex_polygon(points: &[[f64; 2]]) -> Option<SharedShape> {
    if !is_convex(points) {
        return None;
    }
    let pts: Vec<Point<Real>> = points.iter().map(|p| Point::new(p[0] as Real, p[1] as Real)).collect();
    // Accept either winding: try as given, then reversed.
    SharedShape::convex_polyline(pts.clone()).or_else(|| {
        let mut rev = pts;
        rev.reverse();
        SharedShape::convex_polyline(rev)
    })
}

/// An obstacle's outline in `f64`, for its nearest point.
#[derive(Clone, Debug)]
enum Outline {
    Segment(Vec2, Vec2),
    /// A closed polygon's vertices.
    Polygon(Vec<Vec2>),
    Circle(Vec2, f64),
}

impl Outline {
    fn of(spec: &ObstacleSpec) -> Self {
        let v = |p: &[f64; 2]| Vec2::new(p[0], p[1]);
        match spec {
            ObstacleSpec::Segment { a, b } => Outline::Segment(v(a), v(b)),
            ObstacleSpec::Polygon { points } => Outline::Polygon(points.iter().map(v).collect()),
            ObstacleSpec::Circle { center, radius_m } => Outline::Circle(v(center), *radius_m),
        }
    }

    /// The point of the outline nearest to `p` (on the boundary, from inside as well).
    fn nearest(&self, p: Vec2) -> Vec2 {
        match self {
            Outline::Segment(a, b) => nearest_point_on_segment(p, *a, *b),
            Outline::Polygon(points) => {
                let mut best = (f64::INFINITY, points[0]);
                for (k, &a) in points.iter().enumerate() {
                    let c = nearest_point_on_segment(p, a, points[(k + 1) % points.len()]);
                    let d_sq = (c - p).norm_squared();
                    if d_sq < best.0 {
                        best = (d_sq, c);
                    }
                }
                best.1
            }
            Outline::Circle(center, radius_m) => {
                let out = p - *center;
                let d = out.norm();
                let direction = if d > 1e-12 { out / d } else { Vec2::new(1.0, 0.0) };
                *center + direction * *radius_m
            }
        }
    }
}

/// Static obstacles of one scenario.
pub struct StaticMap {
    specs: Vec<ObstacleSpec>,
    shapes: Vec<(Isometry<Real>, SharedShape)>,
    /// Each shape's obstacle as an `f64` outline, in `shapes`' order.
    outlines: Vec<Outline>,
    /// Each shape's axis-aligned bounds `(min, max)`, for skipping the far ones cheaply.
    bounds: Vec<(Vec2, Vec2)>,
}

impl std::fmt::Debug for StaticMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StaticMap").field("obstacles", &self.specs).finish()
    }
}

impl StaticMap {
    /// Builds the shapes; the specs must have been validated (convex polygons).
    pub fn new(specs: &[ObstacleSpec]) -> Self {
        // Each obstacle with a shape, and its outline beside it (the two stay in one order).
        let (shapes, outlines): (Vec<_>, Vec<_>) = specs
            .iter()
            .filter_map(|o| {
                let shape = match o {
                    ObstacleSpec::Segment { a, b } => (
                        Isometry::identity(),
                        SharedShape::segment(
                            Point::new(a[0] as Real, a[1] as Real),
                            Point::new(b[0] as Real, b[1] as Real),
                        ),
                    ),
                    ObstacleSpec::Polygon { points } => (Isometry::identity(), convex_polygon(points)?),
                    ObstacleSpec::Circle { center, radius_m } => (
                        Isometry::translation(center[0] as Real, center[1] as Real),
                        SharedShape::ball(*radius_m as Real),
                    ),
                };
                Some((shape, Outline::of(o)))
            })
            .unzip();
        let bounds = shapes
            .iter()
            .map(|(iso, s)| {
                let aabb = s.compute_aabb(iso);
                (
                    Vec2::new(aabb.mins.x as f64, aabb.mins.y as f64),
                    Vec2::new(aabb.maxs.x as f64, aabb.maxs.y as f64),
                )
            })
            .collect();
        Self { specs: specs.to_vec(), shapes, outlines, bounds }
    }

    /// The obstacles as specified.
    pub fn specs(&self) -> &[ObstacleSpec] {
        &self.specs
    }

    /// True when there is no obstacle.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Distance from `p` to the nearest obstacle (0 inside one), m; `f64::INFINITY` if none.
    pub fn distance(&self, p: Vec2) -> f64 {
        let pt = Point::new(p.x as Real, p.y as Real);
        self.shapes
            .iter()
            .map(|(iso, s)| s.distance_to_point(iso, &pt, true) as f64)
            .fold(f64::INFINITY, f64::min)
    }

    /// The nearest point on any obstacle to `p` and its distance, if there is an obstacle.
    pub fn closest_point(&self, p: Vec2) -> Option<(f64, Vec2)> {
        let pt = Point::new(p.x as Real, p.y as Real);
        self.shapes
            .iter()
            .map(|(iso, s)| {
                let proj = s.project_point(iso, &pt, false);
                let c = Vec2::new(proj.point.x as f64, proj.point.y as f64);
                let d = if proj.is_inside { 0.0 } else { c.distance(p) };
                (d, c)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Closest points on every obstacle within `range_m` of `p`, written into `out`, from the
    /// obstacles' `f64` outlines (a point inside a polygon or disc gets its boundary's nearest
    /// point, as parry's non-solid projection has it). Obstacles whose bounds lie farther than
    /// `range_m` are skipped before projecting (the bounds are never farther than the shape, so
    /// the points are the same).
    pub fn nearby_points(&self, p: Vec2, range_m: f64, out: &mut Vec<Vec2>) {
        out.clear();
        // A millimetre to spare for the shapes' single-precision bounds.
        let reach_sq = (range_m + 1e-3) * (range_m + 1e-3);
        for (outline, (lo, hi)) in self.outlines.iter().zip(&self.bounds) {
            let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
            let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
            if dx * dx + dy * dy > reach_sq {
                continue;
            }
            let c = outline.nearest(p);
            if (c - p).norm_squared() <= range_m * range_m {
                out.push(c);
            }
        }
    }

    /// Distance along a ray from `origin` in direction `dir` (unit) to the first obstacle, if
    /// within `max_m`.
    pub fn cast_ray(&self, origin: Vec2, dir: Vec2, max_m: f64) -> Option<f64> {
        let ray = Ray::new(
            Point::new(origin.x as Real, origin.y as Real),
            Vector::new(dir.x as Real, dir.y as Real),
        );
        self.shapes
            .iter()
            .filter_map(|(iso, s)| s.cast_ray(iso, &ray, max_m as Real, true))
            .map(|t| t as f64)
            .min_by(f64::total_cmp)
    }

    /// Axis-aligned bounds of the obstacles, `(min, max)`, if any.
    pub fn bounds(&self) -> Option<(Vec2, Vec2)> {
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (a, b) in &self.bounds {
            lo = Vec2::new(lo.x.min(a.x), lo.y.min(a.y));
            hi = Vec2::new(hi.x.max(b.x), hi.y.max(b.y));
        }
        lo.x.is_finite().then_some((lo, hi))
    }
}

/// A world-aligned raster of the whole static map, computed once per episode; ego-centred
/// windows are copied out of it each tick.
#[derive(Clone, Debug)]
pub struct MapRaster {
    origin: Vec2,
    resolution_m: f64,
    width: usize,
    height: usize,
    cells: Vec<u8>,
}

impl MapRaster {
    /// Rasterises `map` over its bounds plus `margin_m`: a cell is occupied when an obstacle
    /// touches it (comes within the cell's circumscribed radius of its centre), so thin walls
    /// are never lost.
    pub fn new(map: &StaticMap, resolution_m: f64, margin_m: f64) -> Self {
        let Some((lo, hi)) = map.bounds() else {
            return Self { origin: Vec2::ZERO, resolution_m, width: 0, height: 0, cells: Vec::new() };
        };
        let origin = Vec2::new(lo.x - margin_m, lo.y - margin_m);
        let width = (((hi.x - lo.x) + 2.0 * margin_m) / resolution_m).ceil() as usize;
        let height = (((hi.y - lo.y) + 2.0 * margin_m) / resolution_m).ceil() as usize;
        let mut cells = vec![0u8; width * height];
        let reach = resolution_m * 0.5 * std::f64::consts::SQRT_2;
        for iy in 0..height {
            for ix in 0..width {
                let c = Vec2::new(
                    origin.x + (ix as f64 + 0.5) * resolution_m,
                    origin.y + (iy as f64 + 0.5) * resolution_m,
                );
                if map.distance(c) <= reach {
                    cells[iy * width + ix] = OccupancyImage::OCCUPIED;
                }
            }
        }
        Self { origin, resolution_m, width, height, cells }
    }

    /// Copies the `side × side` window centred on `center` (snapped to the raster's grid) into
    /// `out`; cells outside the raster are free.
    pub fn window(&self, center: Vec2, side: usize, out: &mut OccupancyImage) {
        let res = self.resolution_m;
        let half = side as f64 * res * 0.5;
        let ix0 = ((center.x - half - self.origin.x) / res).floor() as i64;
        let iy0 = ((center.y - half - self.origin.y) / res).floor() as i64;
        let origin = Vec2::new(self.origin.x + ix0 as f64 * res, self.origin.y + iy0 as f64 * res);
        if out.reshape(side, side, res, origin).is_err() {
            return;
        }
        let (w, h) = (self.width as i64, self.height as i64);
        let data = out.data_mut();
        for row in 0..side as i64 {
            let gy = iy0 + row;
            if gy < 0 || gy >= h {
                continue;
            }
            let gx_lo = ix0.max(0);
            let gx_hi = (ix0 + side as i64).min(w);
            if gx_lo >= gx_hi {
                continue;
            }
            let src = &self.cells[(gy * w + gx_lo) as usize..(gy * w + gx_hi) as usize];
            let dst_lo = (row * side as i64 + (gx_lo - ix0)) as usize;
            data[dst_lo..dst_lo + src.len()].copy_from_slice(src);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall_map() -> StaticMap {
        StaticMap::new(&[
            ObstacleSpec::Segment { a: [0.0, -1.0], b: [0.0, 1.0] },
            ObstacleSpec::Circle { center: [5.0, 0.0], radius_m: 1.0 },
            ObstacleSpec::Polygon { points: vec![[-3.0, -1.0], [-2.0, -1.0], [-2.0, 1.0], [-3.0, 1.0]] },
        ])
    }

    #[test]
    fn nearby_points_skipping_far_bounds_are_every_close_projection() {
        let m = wall_map();
        let mut got = Vec::new();
        for i in 0..400 {
            let k = i as f64;
            let p = Vec2::new((k * 0.37).sin() * 7.0, (k * 0.61).cos() * 4.0);
            let range_m = 0.5 + (k * 0.17).sin().abs() * 2.5;
            m.nearby_points(p, range_m, &mut got);
            let every: Vec<Vec2> = m
                .outlines
                .iter()
                .map(|o| o.nearest(p))
                .filter(|c| (*c - p).norm_squared() <= range_m * range_m)
                .collect();
            assert_eq!(got, every, "at {p:?}, range {range_m}");
            // The outlines' points are parry's projections (which are single precision).
            let pt = Point::new(p.x as Real, p.y as Real);
            for ((iso, s), o) in m.shapes.iter().zip(&m.outlines) {
                let c = s.project_point(iso, &pt, false).point;
                assert!(o.nearest(p).distance(Vec2::new(c.x as f64, c.y as f64)) < 1e-5, "at {p:?}");
            }
        }
    }

    #[test]
    fn distances_and_rays_match_hand_computation() {
        let m = wall_map();
        assert!((m.distance(Vec2::new(1.0, 0.0)) - 1.0).abs() < 1e-5);
        assert!((m.distance(Vec2::new(5.0, 3.0)) - 2.0).abs() < 1e-5);
        assert_eq!(m.distance(Vec2::new(-2.5, 0.0)), 0.0);
        let hit = m.cast_ray(Vec2::new(2.0, 0.0), Vec2::new(1.0, 0.0), 10.0).unwrap();
        assert!((hit - 2.0).abs() < 1e-5);
        let hit = m.cast_ray(Vec2::new(2.0, 0.0), Vec2::new(-1.0, 0.0), 10.0).unwrap();
        assert!((hit - 2.0).abs() < 1e-5);
        assert!(m.cast_ray(Vec2::new(2.0, 0.0), Vec2::new(0.0, 1.0), 10.0).is_none());
    }

    #[test]
    fn raster_window_marks_thin_walls() {
        let m = wall_map();
        let r = MapRaster::new(&m, 0.1, 2.0);
        let mut img = OccupancyImage::EMPTY;
        r.window(Vec2::new(0.0, 0.0), 40, &mut img);
        assert_eq!(img.at(Vec2::new(0.02, 0.0)), Some(OccupancyImage::OCCUPIED));
        assert_eq!(img.at(Vec2::new(0.5, 0.0)), Some(0));
        // Far away from the raster: all free, no panic.
        r.window(Vec2::new(100.0, 100.0), 40, &mut img);
        assert!(img.data().iter().all(|&c| c == 0));
    }
}
