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
mod tests;
