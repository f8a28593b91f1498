//! Expert parameters: the candidate set, the roll-out, and the weight of every cost term.
//! Each parameter has a documented range; [`ExpertParams::validate`] enforces it.

use serde::{Deserialize, Serialize};
use socnav_core::{ConfigError, StageConfig, MAX_PLAN_POINTS};

/// Parameters of [`ExpertPlanner`](crate::ExpertPlanner).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExpertParams {
    /// How far each candidate is rolled forward in the copied world, s (0.5–10).
    pub horizon_s: f64,
    /// Time between the written plan's waypoints, s (0.05–1; the simulation step makes the
    /// executed plan match the roll-out exactly).
    pub plan_dt_s: f64,
    /// Length of the written plan, s (≤ `horizon_s`, at most 64 waypoints).
    pub plan_horizon_s: f64,
    /// Lateral offsets from the route the candidates move to, m (1–32 values, each |d| ≤ 5).
    pub offsets_m: Vec<f64>,
    /// Cruise speeds of the candidates as fractions of `max_speed_mps` (1–16 values in 0–1).
    pub speed_fractions: Vec<f64>,
    /// Desired (and largest) speed, m/s (0–5); each tick narrowed to the base's
    /// (`RobotState::limits`), as are the two below.
    pub max_speed_mps: f64,
    /// Acceleration of the candidates' speed profiles, m/s² (0–10).
    pub max_accel_mps2: f64,
    /// Largest turn rate of the roll-out's tracking controller, rad/s (0–10).
    pub max_omega_rad_s: f64,
    /// How far ahead on the candidate the roll-out's tracker aims, s (0.1–3).
    pub lookahead_s: f64,
    /// Route clearance kept from walls beyond the robot's radius, m (0–1).
    pub route_margin_m: f64,
    /// Cost per metre of route still to go at the end of the roll-out.
    pub w_progress: f64,
    /// How much a metre beside the route counts as route still to go (0–1).
    pub lateral_progress_weight: f64,
    /// Cost per second per m/s by which a person within 3 m walks differently than they would
    /// if they could not see the robot (a robot that makes people dodge is not polite, even
    /// without contact).
    pub w_disturbance: f64,
    /// Cost of a collision (with a person or a wall) during the roll-out.
    pub w_collision: f64,
    /// Cost per second of a person at edge distance 0, falling quadratically to 0 at Hall's
    /// intimate radius (0.45 m).
    pub w_intimate: f64,
    /// The same up to Hall's personal radius (1.2 m).
    pub w_personal: f64,
    /// Cost per second of a time to collision of 0, falling quadratically to 0 at
    /// `ttc_threshold_s`: a conflict resolved early costs less than one resolved late.
    pub w_ttc: f64,
    /// Time to collision below which a person counts as a threat, s (0.5–20).
    pub ttc_threshold_s: f64,
    /// Cost per second of being at a wall, falling quadratically to 0 at `wall_margin_m`.
    pub w_wall: f64,
    /// Clearance from walls beyond the robot's radius that costs nothing, m (0–2).
    pub wall_margin_m: f64,
    /// Cost per second of an oncoming person ahead on the robot's right (the robot keeps right,
    /// passing people on its left).
    pub w_side: f64,
    /// Cost per metre of mean distance from last tick's plan (consistency, legibility).
    pub w_consistency: f64,
    /// Cost per metre of lateral offset (no detour without a reason).
    pub w_offset: f64,
    /// σ written on every waypoint, m (0–5).
    pub sigma_m: f64,
}

impl Default for ExpertParams {
    fn default() -> Self {
        Self {
            horizon_s: 4.0,
            plan_dt_s: 0.1,
            plan_horizon_s: 4.0,
            offsets_m: vec![-1.8, -1.2, -0.8, -0.45, -0.2, 0.0, 0.2, 0.45, 0.8, 1.2, 1.8],
            speed_fractions: vec![0.0, 0.4, 0.7, 1.0],
            max_speed_mps: 1.0,
            max_accel_mps2: 1.5,
            max_omega_rad_s: 2.0,
            lookahead_s: 0.6,
            route_margin_m: 0.15,
            w_progress: 1.0,
            lateral_progress_weight: 0.1,
            w_disturbance: 1.0,
            w_collision: 200.0,
            w_intimate: 40.0,
            w_personal: 5.0,
            w_ttc: 2.0,
            ttc_threshold_s: 4.0,
            w_wall: 4.0,
            wall_margin_m: 0.25,
            w_side: 0.6,
            w_consistency: 0.3,
            w_offset: 0.05,
            sigma_m: 0.3,
        }
    }
}

fn in_range(cfg: &StageConfig, key: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(cfg.invalid(key, format!("must be in {lo}..={hi}, got {}", socnav_core::config::show_value(v))))
    }
}

impl ExpertParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self, cfg: &StageConfig) -> Result<(), ConfigError> {
        in_range(cfg, "horizon_s", self.horizon_s, 0.5, 10.0)?;
        in_range(cfg, "plan_dt_s", self.plan_dt_s, 0.05, 1.0)?;
        in_range(cfg, "plan_horizon_s", self.plan_horizon_s, self.plan_dt_s, self.horizon_s)?;
        if self.plan_points() > MAX_PLAN_POINTS {
            return Err(cfg.invalid(
                "plan_horizon_s",
                format!("plan_horizon_s / plan_dt_s must be at most {MAX_PLAN_POINTS} waypoints"),
            ));
        }
        if self.offsets_m.is_empty() || self.offsets_m.len() > 32 {
            return Err(cfg.invalid("offsets_m", "must hold 1 to 32 offsets"));
        }
        for &d in &self.offsets_m {
            in_range(cfg, "offsets_m", d, -5.0, 5.0)?;
        }
        if self.speed_fractions.is_empty() || self.speed_fractions.len() > 16 {
            return Err(cfg.invalid("speed_fractions", "must hold 1 to 16 fractions"));
        }
        for &f in &self.speed_fractions {
            in_range(cfg, "speed_fractions", f, 0.0, 1.0)?;
        }
        in_range(cfg, "max_speed_mps", self.max_speed_mps, 0.01, 5.0)?;
        in_range(cfg, "max_accel_mps2", self.max_accel_mps2, 0.01, 10.0)?;
        in_range(cfg, "max_omega_rad_s", self.max_omega_rad_s, 0.01, 10.0)?;
        in_range(cfg, "lookahead_s", self.lookahead_s, 0.1, 3.0)?;
        in_range(cfg, "route_margin_m", self.route_margin_m, 0.0, 1.0)?;
        in_range(cfg, "ttc_threshold_s", self.ttc_threshold_s, 0.5, 20.0)?;
        in_range(cfg, "wall_margin_m", self.wall_margin_m, 0.0, 2.0)?;
        in_range(cfg, "lateral_progress_weight", self.lateral_progress_weight, 0.0, 1.0)?;
        in_range(cfg, "sigma_m", self.sigma_m, 0.0, 5.0)?;
        for (key, w) in [
            ("w_progress", self.w_progress),
            ("w_disturbance", self.w_disturbance),
            ("w_collision", self.w_collision),
            ("w_intimate", self.w_intimate),
            ("w_personal", self.w_personal),
            ("w_ttc", self.w_ttc),
            ("w_wall", self.w_wall),
            ("w_side", self.w_side),
            ("w_consistency", self.w_consistency),
            ("w_offset", self.w_offset),
        ] {
            in_range(cfg, key, w, 0.0, 1e6)?;
        }
        Ok(())
    }

    /// The tracking law of the roll-outs (and of the `plan-tracker` stage with the same values).
    pub fn tracking_law(&self) -> crate::tracking::TrackingLaw {
        crate::tracking::TrackingLaw {
            lookahead_s: self.lookahead_s,
            max_speed_mps: self.max_speed_mps,
            max_omega_rad_s: self.max_omega_rad_s,
        }
    }

    /// Waypoints in the written plan.
    pub fn plan_points(&self) -> usize {
        (self.plan_horizon_s / self.plan_dt_s).round().max(1.0) as usize
    }
}
