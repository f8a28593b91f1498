//! Parameters of the lidar perception, validated once.

use serde::{Deserialize, Serialize};
use socnav_core::{ConfigError, StageConfig, MAX_IMAGE_SIDE};

/// Parameters of [`LidarPerception`](crate::LidarPerception).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LidarParams {
    /// Adaptive breakpoint: the incidence angle λ below which a range jump splits a segment,
    /// degrees (Borges & Aldon 2004).
    pub breakpoint_lambda_deg: f64,
    /// Range noise assumed by the breakpoint test (3σ is added), m.
    pub range_sigma_m: f64,
    /// Returns within this distance of an occupied cell of the known map are static, m.
    pub static_margin_m: f64,
    /// Fewest returns a person cluster has.
    pub min_points: usize,
    /// Narrowest and widest cluster taken for a person (legs or torso at sensor height), m.
    pub min_width_m: f64,
    /// Widest cluster taken for one person, m.
    pub max_width_m: f64,
    /// Widest cluster taken for people side by side (a group, or two people in contact, whose
    /// returns run together): a cluster wider than `max_width_m` and up to this is split into
    /// `round(width / (2·person_radius_m))` people along its length (0: never; wider clusters
    /// are dropped), m. Where unmapped furniture is, it too would be read as people.
    pub max_group_width_m: f64,
    /// Radius of a person: the circle fitted to a body's returns to find its centre, m.
    pub person_radius_m: f64,
    /// Detections farther than this from a track's prediction are not associated, m.
    pub gate_m: f64,
    /// Hits that confirm a new track.
    pub confirm_hits: u32,
    /// Consecutive misses after which a track is deleted (it coasts on its prediction until).
    pub max_missed: u32,
    /// Consecutive misses a track may coast while its predicted place is hidden from the
    /// lidar (behind someone or something nearer); ≥ `max_missed`.
    pub max_missed_hidden: u32,
    /// Widest association gate, m: a coasting track's gate grows to 3σ of its predicted
    /// position, up to this.
    pub max_gate_m: f64,
    /// Measurement noise of a detection's position, m.
    pub measurement_std_m: f64,
    /// Process noise: unmodelled acceleration, m/s².
    pub accel_std_mps2: f64,
    /// Ignore returns farther than this, m.
    pub max_range_m: f64,
    /// Side of the ego-centred image, cells.
    pub image_cells: usize,
    /// Cell side of the ego-centred image, m.
    pub image_resolution_m: f64,
}

impl Default for LidarParams {
    fn default() -> Self {
        Self {
            breakpoint_lambda_deg: 10.0,
            range_sigma_m: 0.01,
            static_margin_m: 0.15,
            min_points: 2,
            min_width_m: 0.05,
            max_width_m: 1.0,
            max_group_width_m: 2.5,
            person_radius_m: 0.3,
            gate_m: 1.0,
            confirm_hits: 3,
            max_missed: 5,
            max_missed_hidden: 30,
            max_gate_m: 2.0,
            measurement_std_m: 0.1,
            accel_std_mps2: 1.0,
            max_range_m: 10.0,
            image_cells: 128,
            image_resolution_m: 0.1,
        }
    }
}

impl LidarParams {
    /// Parses and validates the stage table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: LidarParams = cfg.parse()?;
        let positive = [
            ("breakpoint_lambda_deg", p.breakpoint_lambda_deg),
            ("max_width_m", p.max_width_m),
            ("person_radius_m", p.person_radius_m),
            ("gate_m", p.gate_m),
            ("max_gate_m", p.max_gate_m),
            ("measurement_std_m", p.measurement_std_m),
            ("accel_std_mps2", p.accel_std_mps2),
            ("max_range_m", p.max_range_m),
            ("image_resolution_m", p.image_resolution_m),
        ];
        cfg.require_positive(&positive)?;
        cfg.require_non_negative(&[
            ("range_sigma_m", p.range_sigma_m),
            ("static_margin_m", p.static_margin_m),
            ("min_width_m", p.min_width_m),
            ("max_group_width_m", p.max_group_width_m),
        ])?;
        if p.breakpoint_lambda_deg >= 90.0 {
            return Err(cfg.invalid("breakpoint_lambda_deg", "must be < 90"));
        }
        if p.min_width_m > p.max_width_m {
            return Err(cfg.invalid("min_width_m", "must be ≤ max_width_m"));
        }
        if p.max_group_width_m > 0.0 && p.max_group_width_m < p.max_width_m {
            return Err(cfg.invalid("max_group_width_m", "must be 0 (no groups) or ≥ max_width_m"));
        }
        if p.min_points == 0 {
            return Err(cfg.invalid("min_points", "must be ≥ 1"));
        }
        if p.max_missed_hidden < p.max_missed {
            return Err(cfg.invalid("max_missed_hidden", format!("must be ≥ max_missed ({})", p.max_missed)));
        }
        if p.confirm_hits == 0 {
            return Err(cfg.invalid("confirm_hits", "must be ≥ 1"));
        }
        if p.image_cells == 0 || p.image_cells > MAX_IMAGE_SIDE {
            return Err(cfg.invalid("image_cells", format!("must be in 1..={MAX_IMAGE_SIDE}")));
        }
        Ok(p)
    }
}
