//! `[map]` and `[[obstacles]]`: how the static map is rasterised for stages, and the checks
//! on each obstacle (the [`ObstacleSpec`] type lives with the map that builds shapes from it).

use serde::{Deserialize, Serialize};
use socnav_core::ConfigError;

use super::checks::Checks;
use crate::map::ObstacleSpec;

/// `[map]`: how the static map is rasterised for stages.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// Cell side of the ego-centred image, m.
    #[serde(default = "d_image_res")]
    pub image_resolution_m: f64,
    /// Side of the ego-centred image in cells (≤ 128); 0 gives the robot no image at all (a
    /// 0 × 0 one), as CrowdNav gives its policies none: a scenario without walls then spends
    /// nothing on rasterising, copying and searching cells that are all free.
    #[serde(default = "d_image_cells")]
    pub image_cells: usize,
}

impl Default for MapSpec {
    fn default() -> Self {
        Self { image_resolution_m: d_image_res(), image_cells: d_image_cells() }
    }
}

impl MapSpec {
    pub(crate) fn validate(&self, c: &Checks) -> Result<(), ConfigError> {
        c.positive("map.image_resolution_m", self.image_resolution_m)?;
        if self.image_cells > socnav_core::MAX_IMAGE_SIDE {
            return Err(c.error("map.image_cells", format!("must be in 0..={}", socnav_core::MAX_IMAGE_SIDE)));
        }
        Ok(())
    }
}

/// Checks obstacle `i` of the file: finite positions, convex polygons, discs with a radius,
/// segments of some length.
pub(crate) fn validate_obstacle(o: &ObstacleSpec, i: usize, c: &Checks) -> Result<(), ConfigError> {
    let key = format!("obstacles.{i}");
    match o {
        ObstacleSpec::Polygon { points } => {
            if points.len() < 3 || crate::map::convex_polygon(points).is_none() {
                return Err(c.error(
                    &key,
                    "polygon must have ≥ 3 vertices and be convex (split concave shapes into several polygons)",
                ));
            }
            for q in points {
                c.point(&format!("{key}.points"), q)?;
            }
        }
        ObstacleSpec::Circle { center, radius_m } => {
            c.positive_length(&format!("{key}.radius_m"), *radius_m)?;
            c.point(&format!("{key}.center"), center)?;
        }
        ObstacleSpec::Segment { a, b } => {
            if a == b {
                return Err(c.error(&key, "segment ends must differ"));
            }
            c.point(&format!("{key}.a"), a)?;
            c.point(&format!("{key}.b"), b)?;
        }
    }
    Ok(())
}

fn d_image_res() -> f64 {
    0.1
}
fn d_image_cells() -> usize {
    128
}
