//! `lidar` perception: what a robot without an oracle sees. From each 360° [`LaserScan`] and
//! the robot's pose it
//! 1. segments the scan with an adaptive breakpoint detector ([`segmentation`]),
//! 2. sets apart static structure — returns on the known map when the observation carries one
//!    (`static_map`) — from the rest,
//! 3. detects people as non-static clusters of person width (a torso or a pair of legs at
//!    sensor height), corrected from the visible arc to the body's centre,
//! 4. tracks them with constant-velocity Kalman filters and global-nearest-neighbour
//!    association, with track birth, confirmation and death ([`tracker`]); a track whose
//!    place is hidden from the scan ([`occlusion`]) coasts on, its σ growing,
//!
//! and writes `Tracks` with covariances plus an ego-centred occupancy image for the planners:
//! the known map's window and every return not on a person (mapped or not). NaN, ±inf and zero beams, empty scans and dropped beams are skipped, never fatal.
//!
//! [`LaserScan`]: socnav_core::LaserScan
#![warn(missing_docs)]

pub mod circle_fit;
pub mod occlusion;
pub mod params;
pub mod segmentation;
pub mod tracker;

pub use params::LidarParams;

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::kind;
use socnav_core::{
    ConfigError, Observation, OccupancyImage, Perceived, Perception, PluginInfo, Registry, StageConfig,
    StageError, Vec2,
};

use segmentation::{Detection, Segmenter};
use tracker::Tracker;

/// The lidar perception stage.
pub struct LidarPerception {
    params: LidarParams,
    segmenter: Segmenter,
    tracker: Tracker,
    known_map: Box<DistanceField>,
    detections: Vec<Detection>,
}

impl std::fmt::Debug for LidarPerception {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LidarPerception").field("params", &self.params).finish_non_exhaustive()
    }
}

impl LidarPerception {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            params: LidarParams::from_config(cfg)?,
            segmenter: Segmenter::default(),
            tracker: Tracker::default(),
            known_map: Box::default(),
            detections: Vec::with_capacity(socnav_core::MAX_BEAMS),
        })
    }

    /// The detections of the last scan (for evaluation).
    pub fn detections(&self) -> &[Detection] {
        &self.detections
    }

    /// The planners' picture of what must not be driven into: the known map's window (when
    /// the observation carries one) and every return of this scan that is not on a person —
    /// walls and door jambs, mapped or not, and whatever the map lacks. Consecutive returns of
    /// a segment are joined, so a wall seen at a grazing angle has no gaps between beams.
    /// Returns on a person are left to the tracks (people are a cost, not a wall).
    fn draw_image(&self, static_map: &OccupancyImage, center: Vec2, time_s: f64, out: &mut OccupancyImage) {
        let p = &self.params;
        let has_map = static_map.width > 0 && static_map.height > 0 && static_map.resolution_m > 0.0;
        let shaped = if has_map {
            let (w, h) = (static_map.columns(), static_map.rows());
            out.reshape(w, h, static_map.resolution_m, static_map.origin)
                .map(|()| out.data_mut().copy_from_slice(static_map.data()))
        } else {
            let (n, res) = (p.image_cells, p.image_resolution_m);
            let half = n as f64 * res * 0.5;
            let origin =
                Vec2::new(((center.x - half) / res).floor() * res, ((center.y - half) / res).floor() * res);
            out.reshape(n, n, res, origin)
        };
        if shaped.is_err() {
            return;
        }
        out.time_s = time_s;
        let on_person =
            |q: Vec2| self.detections.iter().any(|d| d.position.distance(q) <= p.person_radius_m * 1.5);
        for segment in self.segmenter.segments() {
            let mut previous: Option<Vec2> = None;
            for r in segment {
                if on_person(r.point) {
                    previous = None;
                    continue;
                }
                match previous {
                    Some(a) => draw_line(out, a, r.point),
                    None => draw_line(out, r.point, r.point),
                }
                previous = Some(r.point);
            }
        }
    }
}

/// Marks every cell the segment `a`–`b` passes through as occupied (cells outside the image
/// are skipped).
fn draw_line(out: &mut OccupancyImage, a: Vec2, b: Vec2) {
    let step_m = out.resolution_m * 0.5;
    let n = ((a.distance(b) / step_m).ceil() as usize).max(1);
    let (w, h) = (out.width as i64, out.height as i64);
    for k in 0..=n {
        let q = a + (b - a) * (k as f64 / n as f64);
        let (ix, iy) = out.cell_of(q);
        if ix >= 0 && iy >= 0 && ix < w && iy < h {
            out.cells[(iy * w + ix) as usize] = OccupancyImage::OCCUPIED;
        }
    }
}

impl Perception for LidarPerception {
    fn reset(&mut self) {
        self.tracker.reset();
    }

    fn perceive(&mut self, obs: &Observation, out: &mut Perceived) -> Result<(), StageError> {
        let pose = obs.robot.pose;
        self.known_map.update(&obs.static_map, 128);
        self.segmenter.detect(&self.params, &obs.scan, pose, &self.known_map, &mut self.detections);
        let time_s = if obs.scan.time_s.is_finite() { obs.scan.time_s } else { obs.robot.time_s };
        let (p, scan) = (&self.params, &obs.scan);
        let hidden = |q: Vec2| occlusion::hidden(scan, pose, q, p.person_radius_m, p.max_range_m);
        self.tracker.step(p, time_s, &self.detections, hidden, &mut out.tracks);
        self.draw_image(&obs.static_map, pose.position, time_s, &mut out.image);
        Ok(())
    }
}

/// Registers `lidar`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Perception>(
        PluginInfo::new::<LidarParams>(
            "lidar",
            "360° lidar: segmentation, person detection, Kalman tracking, local image",
        ),
        |cfg| Ok(Box::new(LidarPerception::from_config(cfg)?)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::config::PipelineInfo;
    use socnav_core::StageKind;

    fn stage() -> LidarPerception {
        let info = PipelineInfo { name: "t".into(), rate_hz: 10.0 };
        let cfg = StageConfig::from_toml_str(StageKind::Perception, "plugin = \"lidar\"", info).unwrap();
        LidarPerception::from_config(&cfg).unwrap()
    }

    /// 720 beams from the origin onto a wall `x = 2` (|y| ≤ 1.5) and a person of radius 0.3
    /// at (0, −3); everything else reads `+inf`.
    fn observation() -> Box<Observation> {
        let mut obs = Box::<Observation>::default();
        let s = &mut obs.scan;
        s.set_count(720).unwrap();
        s.angle_min_rad = -std::f64::consts::PI;
        s.angle_increment_rad = std::f64::consts::TAU / 720.0;
        s.range_min_m = 0.05;
        s.range_max_m = 10.0;
        for i in 0..720 {
            let d = Vec2::from_angle(s.beam_angle_rad(i));
            let wall = (d.x > 0.0).then(|| 2.0 / d.x).filter(|t| (d.y * t).abs() <= 1.5);
            let c = Vec2::new(0.0, -3.0);
            let b = d.dot(c);
            let disc = b * b - (c.norm_squared() - 0.09);
            let person = (disc >= 0.0 && b > 0.0).then(|| b - disc.sqrt());
            s.ranges_m[i] = wall.or(person).map_or(f32::INFINITY, |t| t as f32);
        }
        obs
    }

    fn occupied(img: &OccupancyImage, q: Vec2) -> bool {
        img.at(q) == Some(OccupancyImage::OCCUPIED)
    }

    #[test]
    fn without_a_map_the_image_holds_the_walls_the_scan_sees_but_not_people() {
        let (mut st, obs, mut out) = (stage(), observation(), Box::<Perceived>::default());
        st.perceive(&obs, &mut out).unwrap();
        for y in [-1.4, -0.7, 0.0, 0.7, 1.4] {
            // Joined between beams: no gap a robot could be planned through.
            assert!(
                occupied(&out.image, Vec2::new(2.0, y)) || occupied(&out.image, Vec2::new(2.05, y)),
                "y = {y}"
            );
        }
        assert!(!occupied(&out.image, Vec2::new(0.0, -2.75)), "a person is a track, not a wall");
    }

    #[test]
    fn with_a_map_an_unmapped_wall_in_the_scan_is_still_drawn() {
        // The map knows a wall at y = 3 only; the scan's wall at x = 2 is not on it. Before,
        // every return off the map was dropped from the image and the planner drove into it.
        let (mut st, mut obs, mut out) = (stage(), observation(), Box::<Perceived>::default());
        let map = &mut obs.static_map;
        map.reshape(80, 80, 0.1, Vec2::new(-4.0, -4.0)).unwrap();
        for ix in 0..80 {
            let (_, iy) = map.cell_of(Vec2::new(0.0, 3.0));
            map.cells[(iy * 80 + ix) as usize] = OccupancyImage::OCCUPIED;
        }
        st.perceive(&obs, &mut out).unwrap();
        assert!(occupied(&out.image, Vec2::new(-3.0, 3.0)), "the map's wall, unseen by this scan");
        assert!(occupied(&out.image, Vec2::new(2.0, 0.0)) || occupied(&out.image, Vec2::new(2.05, 0.0)));
        assert!(!occupied(&out.image, Vec2::new(0.0, -2.75)));
        assert_eq!(out.tracks.len(), 0, "tentative until confirmed");
    }
}
