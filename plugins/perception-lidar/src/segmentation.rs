//! Scan → world points → segments (adaptive breakpoint detector, Borges & Aldon 2004) →
//! person detections.
//!
//! Two consecutive returns `r_{n-1}`, `r_n` (Δφ apart) belong to the same segment when their
//! distance is below `D_max = r_{n-1}·sin(Δφ)/sin(λ − Δφ) + 3σ_r`. A beam that saw through
//! between them (no return: `+inf`, or beyond the maximum range) ends a segment: there is
//! free space there, so two people a hand apart are two segments, however far away. Beams
//! that say nothing (dropped: NaN, zero, below the minimum range) are bridged, Δφ growing
//! with them. The first and last segments are merged when they meet across the scan's seam.
//! A non-static segment of one person's width is one detection; a wider one, up to
//! `max_group_width_m`, is people side by side (in contact, their returns run together) and is
//! cut into as many detections as person widths fit along it ([`people_in`]) when it bulges
//! towards the lidar as bodies do (by a third of a person's radius; a flat one is a wall).
//! Each body's centre is the centre of a circle of `person_radius_m` fitted to its returns
//! ([`fit_centre`]).

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::geometry::closest_point_on_segment;
use socnav_core::{LaserScan, Pose2, Vec2, MAX_BEAMS};

use crate::circle_fit::fit_centre;
use crate::params::LidarParams;

/// One valid return.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Return {
    /// Beam index.
    pub beam: usize,
    /// Range, m.
    pub range_m: f64,
    /// World position.
    pub point: Vec2,
    /// Near the known static map.
    pub is_static: bool,
    /// A beam between the previous valid return and this one saw through (free space).
    pub after_free_beam: bool,
}

/// A person detection: estimated body centre and the number of returns on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Estimated centre, world frame.
    pub position: Vec2,
    /// Returns in the cluster.
    pub points: usize,
}

/// Most people one cluster is split into (`max_group_width_m`).
pub const MAX_GROUP: usize = 8;

/// How many people a non-static cluster `width_m` wide is taken for (0: none, not a person).
pub fn people_in(p: &LidarParams, width_m: f64) -> usize {
    if width_m < p.min_width_m {
        0
    } else if width_m <= p.max_width_m {
        1
    } else if width_m <= p.max_group_width_m {
        ((width_m / (2.0 * p.person_radius_m)).round() as usize).clamp(2, MAX_GROUP)
    } else {
        0
    }
}

/// Scratch for one scan, sized once.
pub struct Segmenter {
    returns: Vec<Return>,
    /// Segment boundaries into `returns`: `[start, end)`.
    segments: Vec<(usize, usize)>,
    /// One person's returns, for the circle fit.
    person_points: Vec<Vec2>,
}

impl Default for Segmenter {
    fn default() -> Self {
        Self {
            returns: Vec::with_capacity(MAX_BEAMS),
            segments: Vec::with_capacity(MAX_BEAMS),
            person_points: Vec::with_capacity(MAX_BEAMS),
        }
    }
}

impl Segmenter {
    /// The valid returns of the last scan.
    pub fn returns(&self) -> &[Return] {
        &self.returns
    }

    /// The last scan's segments, each as its returns in scan order (one merged across the
    /// seam runs from the end of the scan into its start).
    pub fn segments(&self) -> impl Iterator<Item = impl Iterator<Item = &Return> + '_> + '_ {
        let n = self.returns.len();
        self.segments
            .iter()
            .map(move |&(s, e)| (s..e).map(move |k| &self.returns[if k >= n { k - n } else { k }]))
    }

    /// Segments the scan and writes person detections into `out`.
    pub fn detect(
        &mut self,
        p: &LidarParams,
        scan: &LaserScan,
        pose: Pose2,
        known_map: &DistanceField,
        out: &mut Vec<Detection>,
    ) {
        out.clear();
        self.returns.clear();
        self.segments.clear();
        let max_range =
            p.max_range_m.min(if scan.range_max_m > 0.0 { scan.range_max_m } else { f64::INFINITY });
        let mut free_since_last = false;
        for (i, &r) in scan.ranges().iter().enumerate() {
            let r = r as f64;
            if r == f64::INFINITY || (r.is_finite() && r > max_range) {
                free_since_last = true;
                continue;
            }
            if !r.is_finite() || r <= 0.0 || r < scan.range_min_m {
                continue;
            }
            let angle = pose.theta_rad + scan.beam_angle_rad(i);
            let point = pose.position + Vec2::from_angle(angle) * r;
            let is_static = known_map.distance_m(point) <= p.static_margin_m;
            self.returns.push(Return {
                beam: i,
                range_m: r,
                point,
                is_static,
                after_free_beam: free_since_last,
            });
            free_since_last = false;
        }
        // Beams after the last return see through to the seam as well.
        let free_across_seam = free_since_last || self.returns.first().is_some_and(|r| r.after_free_beam);
        if self.returns.is_empty() {
            return;
        }
        let dphi = scan.angle_increment_rad.abs();
        let lambda = p.breakpoint_lambda_deg.to_radians();
        let same = |a: &Return, b: &Return, beams: usize| {
            if beams == 0 || dphi <= 0.0 {
                return false;
            }
            let gap = dphi * beams as f64;
            if gap >= lambda {
                return false;
            }
            let d_max = a.range_m * gap.sin() / (lambda - gap).sin() + 3.0 * p.range_sigma_m;
            a.point.distance(b.point) <= d_max
        };
        let mut start = 0;
        for i in 1..self.returns.len() {
            let (a, b) = (&self.returns[i - 1], &self.returns[i]);
            if b.after_free_beam || !same(a, b, b.beam - a.beam) || a.is_static != b.is_static {
                self.segments.push((start, i));
                start = i;
            }
        }
        self.segments.push((start, self.returns.len()));
        // Merge across the seam (last beam → first beam).
        let count = scan.count as usize;
        if self.segments.len() > 1 {
            let (first, last) = (self.returns[0], self.returns[self.returns.len() - 1]);
            let seam_beams = count - last.beam + first.beam;
            if !free_across_seam && first.is_static == last.is_static && same(&last, &first, seam_beams) {
                let (ls, _) = self.segments.pop().expect("more than one");
                // The merged segment starts in the last one and wraps into the first.
                let (_, fe) = self.segments[0];
                self.segments[0] = (ls, fe + self.returns.len());
            }
        }
        let n = self.returns.len();
        for &(s, e) in &self.segments {
            let idx = |k: usize| if k >= n { k - n } else { k };
            let len = e - s; // a seam-merged segment runs past `n` and wraps
            let first = self.returns[idx(s)];
            if first.is_static || len < p.min_points {
                continue;
            }
            let last = self.returns[idx(s + len - 1)];
            let width = first.point.distance(last.point);
            let mut people = people_in(p, width);
            if people > 1 {
                // People bulge towards the lidar, each a torso's depth; a flat cluster (an
                // unmapped wall or board) is not a group.
                let bulge = (s..s + len)
                    .map(|k| closest_point_on_segment(self.returns[idx(k)].point, first.point, last.point).0)
                    .fold(0.0, f64::max);
                if bulge < p.person_radius_m / 3.0 {
                    people = 0;
                }
            }
            if people == 0 {
                continue;
            }
            // People side by side: the cluster cut into `people` equal lengths along its returns.
            let mut length = 0.0;
            for k in s + 1..s + len {
                length += self.returns[idx(k - 1)].point.distance(self.returns[idx(k)].point);
            }
            // Each person's returns are a run of the cluster's; `ends[i]` is where person i's ends.
            let mut ends = [s; MAX_GROUP];
            let mut along = 0.0;
            for k in s..s + len {
                if k > s {
                    along += self.returns[idx(k - 1)].point.distance(self.returns[idx(k)].point);
                }
                let person = if length > 0.0 {
                    ((along / length * people as f64) as usize).min(people - 1)
                } else {
                    0
                };
                ends[person] = k + 1;
            }
            let mut from = s;
            for &to in ends.iter().take(people) {
                let to = to.max(from);
                let points = to - from;
                if points >= p.min_points {
                    self.person_points.clear();
                    self.person_points.extend((from..to).map(|k| self.returns[idx(k)].point));
                    let position = fit_centre(&self.person_points, pose.position, p.person_radius_m);
                    out.push(Detection { position, points });
                }
                from = to;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_of(ranges: &[(usize, f32)], beams: usize) -> LaserScan {
        let mut s = LaserScan::EMPTY;
        s.set_count(beams).unwrap();
        s.angle_min_rad = -std::f64::consts::PI;
        s.angle_increment_rad = std::f64::consts::TAU / beams as f64;
        s.range_min_m = 0.05;
        s.range_max_m = 10.0;
        for r in s.ranges_m.iter_mut().take(beams) {
            *r = f32::INFINITY;
        }
        for &(i, r) in ranges {
            s.ranges_m[i] = r;
        }
        s
    }

    #[test]
    fn a_person_sized_cluster_is_detected_at_its_centre() {
        // A 0.3 m circle centred 3 m ahead (beam 180 of 360 points along +x).
        let mut pts = Vec::new();
        for i in 170..=190 {
            let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / 360.0;
            let dir = Vec2::from_angle(a);
            if let Some(t) = ray_circle(dir, Vec2::new(3.0, 0.0), 0.3) {
                pts.push((i, t as f32));
            }
        }
        let scan = scan_of(&pts, 360);
        let mut seg = Segmenter::default();
        let mut out = Vec::new();
        seg.detect(
            &LidarParams::default(),
            &scan,
            Pose2::new(0.0, 0.0, 0.0),
            &DistanceField::default(),
            &mut out,
        );
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(out[0].position.distance(Vec2::new(3.0, 0.0)) < 0.01, "{:?}", out[0]);
    }

    #[test]
    fn a_body_is_found_at_its_centre_near_and_far_not_in_front_of_it() {
        // A fixed offset from the returns' centroid put bodies 4–9 cm nearer than they are
        // (nearest at arm's length, where less than half the body is in sight).
        for centre in [Vec2::new(0.8, 0.2), Vec2::new(-1.5, 1.0), Vec2::new(4.0, -2.5), Vec2::new(7.0, 0.0)] {
            let out = detect(&people_scan(&[centre]));
            assert_eq!(out.len(), 1, "{centre:?}: {out:?}");
            assert!(out[0].position.distance(centre) < 0.01, "{centre:?}: {:?}", out[0]);
        }
    }

    #[test]
    fn nan_inf_zero_and_empty_scans_are_harmless() {
        let scan = scan_of(&[(3, f32::NAN), (4, 0.0), (5, f32::NEG_INFINITY), (6, 1e9)], 360);
        let mut seg = Segmenter::default();
        let mut out = Vec::new();
        seg.detect(
            &LidarParams::default(),
            &scan,
            Pose2::new(0.0, 0.0, 0.0),
            &DistanceField::default(),
            &mut out,
        );
        assert!(out.is_empty());
        seg.detect(
            &LidarParams::default(),
            &LaserScan::EMPTY,
            Pose2::new(0.0, 0.0, 0.0),
            &DistanceField::default(),
            &mut out,
        );
        assert!(out.is_empty());
    }

    #[test]
    fn a_wall_is_not_a_person() {
        // A straight wall at x = 2 across many beams.
        let mut pts = Vec::new();
        for i in 150..=210 {
            let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / 360.0;
            pts.push((i, (2.0 / a.cos()).abs() as f32));
        }
        let scan = scan_of(&pts, 360);
        let mut seg = Segmenter::default();
        let mut out = Vec::new();
        seg.detect(
            &LidarParams::default(),
            &scan,
            Pose2::new(0.0, 0.0, 0.0),
            &DistanceField::default(),
            &mut out,
        );
        assert!(out.is_empty(), "{out:?}");
    }

    /// Ranges of 720 beams from the origin onto circles of radius 0.3 at `centres` (nearest
    /// hit per beam); beams that hit nothing read `+inf`.
    fn people_scan(centres: &[Vec2]) -> LaserScan {
        let beams = 720;
        let mut pts = Vec::new();
        for i in 0..beams {
            let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / beams as f64;
            let hit =
                centres.iter().filter_map(|c| ray_circle(Vec2::from_angle(a), *c, 0.3)).reduce(f64::min);
            if let Some(t) = hit {
                pts.push((i, t as f32));
            }
        }
        scan_of(&pts, beams)
    }

    fn detect(scan: &LaserScan) -> Vec<Detection> {
        let (mut seg, mut out) = (Segmenter::default(), Vec::new());
        let origin = Pose2::new(0.0, 0.0, 0.0);
        seg.detect(&LidarParams::default(), scan, origin, &DistanceField::default(), &mut out);
        out
    }

    #[test]
    fn people_abreast_far_away_are_one_detection_each() {
        // A group walking abreast 0.9 m apart, 6.5 m ahead: the beams between them see
        // through, so they are four people, not one 3 m cluster (which no person model takes).
        let centres: Vec<Vec2> = [1.2, 0.3, -0.6, -1.5].iter().map(|&y| Vec2::new(6.5, y)).collect();
        let out = detect(&people_scan(&centres));
        assert_eq!(out.len(), 4, "{out:?}");
        for c in &centres {
            assert!(out.iter().any(|d| d.position.distance(*c) < 0.15), "{c:?} in {out:?}");
        }
    }

    #[test]
    fn people_in_contact_are_split_into_one_detection_each_and_a_wider_cluster_is_none() {
        // Two people shoulder to shoulder (centres 0.6 m apart) 3 m ahead: one 1.2 m cluster.
        for pair in [[Vec2::new(3.0, 0.3), Vec2::new(3.0, -0.3)], [Vec2::new(2.0, 2.3), Vec2::new(2.4, 1.85)]]
        {
            let out = detect(&people_scan(&pair));
            assert_eq!(out.len(), 2, "{pair:?}: {out:?}");
            for c in &pair {
                assert!(out.iter().any(|d| d.position.distance(*c) < 0.2), "{c:?} in {out:?}");
            }
        }
        // Three in a row, touching.
        let row: Vec<Vec2> = [0.6, 0.0, -0.6].iter().map(|&y| Vec2::new(3.5, y)).collect();
        assert_eq!(detect(&people_scan(&row)).len(), 3);
        // Without groups the pair is dropped (wider than one person); a 4 m wall-like cluster
        // is never people.
        let no_groups = LidarParams { max_group_width_m: 0.0, ..LidarParams::default() };
        assert_eq!(people_in(&no_groups, 1.2), 0);
        assert_eq!(people_in(&LidarParams::default(), 4.0), 0);
        assert_eq!(people_in(&LidarParams::default(), 0.5), 1);
    }

    #[test]
    fn a_dropped_beam_inside_a_person_does_not_split_it() {
        let mut scan = people_scan(&[Vec2::new(4.0, 0.0)]);
        let hits: Vec<usize> = (0..scan.count as usize).filter(|&i| scan.ranges_m[i].is_finite()).collect();
        scan.ranges_m[hits[hits.len() / 2]] = f32::NAN;
        let out = detect(&scan);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(out[0].position.distance(Vec2::new(4.0, 0.0)) < 0.1, "{out:?}");
    }

    fn ray_circle(d: Vec2, c: Vec2, r: f64) -> Option<f64> {
        let b = d.dot(c);
        let disc = b * b - (c.norm_squared() - r * r);
        (disc >= 0.0 && b > 0.0).then(|| b - disc.sqrt())
    }
}
