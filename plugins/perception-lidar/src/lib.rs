//! `lidar` perception: what a robot without an oracle sees. From each 360° [`LaserScan`] and
//! the robot's pose it
//! 1. segments the scan with an adaptive breakpoint detector ([`segmentation`]),
//! 2. sets apart static structure — returns on the known map when the observation carries one
//!    (`static_map`) — from the rest,
//! 3. detects people as non-static clusters of person width (a torso or a pair of legs at
//!    sensor height), corrected from the visible arc to the body's centre,
//! 4. tracks them with constant-velocity Kalman filters and global-nearest-neighbour
//!    association, with track birth, confirmation and death ([`tracker`]),
//!
//! and writes `Tracks` with covariances plus an ego-centred occupancy image of the static
//! returns. NaN, ±inf and zero beams, empty scans and dropped beams are skipped, never fatal.
//!
//! [`LaserScan`]: socnav_core::LaserScan
#![warn(missing_docs)]

pub mod params;
pub mod segmentation;
pub mod tracker;

pub use params::LidarParams;

use socnav_core::distance_field::DistanceField;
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

    fn draw_image(&self, center: Vec2, time_s: f64, out: &mut OccupancyImage) {
        let p = &self.params;
        let n = p.image_cells;
        let res = p.image_resolution_m;
        let half = n as f64 * res * 0.5;
        let origin =
            Vec2::new(((center.x - half) / res).floor() * res, ((center.y - half) / res).floor() * res);
        if out.reshape(n, n, res, origin).is_err() {
            return;
        }
        out.time_s = time_s;
        let known = self.known_map.has_obstacles();
        let w = out.width as i64;
        for r in self.segmenter.returns() {
            // With a known map, only what lies on it is static structure; without one, every
            // return outside a person cluster is drawn.
            let on_person =
                self.detections.iter().any(|d| d.position.distance(r.point) <= p.person_radius_m * 1.5);
            if (known && !r.is_static) || (!known && on_person) {
                continue;
            }
            let (ix, iy) = out.cell_of(r.point);
            if ix >= 0 && iy >= 0 && ix < w && iy < out.height as i64 {
                out.cells[(iy * w + ix) as usize] = OccupancyImage::OCCUPIED;
            }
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
        self.tracker.step(&self.params, time_s, &self.detections, &mut out.tracks);
        self.draw_image(pose.position, time_s, &mut out.image);
        Ok(())
    }
}

/// Registers `lidar`.
pub fn register(r: &mut Registry) {
    r.add_perception(
        PluginInfo::new::<LidarParams>(
            "lidar",
            "360° lidar: segmentation, person detection, Kalman tracking, local image",
        ),
        |cfg| Ok(Box::new(LidarPerception::from_config(cfg)?)),
    );
}
