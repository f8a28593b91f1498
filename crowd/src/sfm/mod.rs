//! The Social Force Model of Helbing & Molnár (1995), "Social force model for pedestrian
//! dynamics", Phys. Rev. E 51(5).
//!
//! Each pedestrian `a` feels
//! - a driving force `(v0·e − v) / τ` towards its waypoint,
//! - a repulsion from each other pedestrian `b`, `f_ab = −∇_{r_ab} V0·exp(−b/σ)`, where the
//!   semi-minor axis `b` of the ellipse around `b`'s next step `s_b = v_b·Δt` is
//!   `2b = √((|r_ab| + |r_ab − s_b·e_b|)² − s_b²)`,
//! - a repulsion from the nearest point of each obstacle, `f_aB = (U0/R)·exp(−|r_aB|/R)·r̂_aB`,
//!
//! with forces from behind (outside the 2φ field of view) weighted by `c`. Speeds are capped at
//! `max_speed_factor·v0`. Defaults are the paper's: τ = 0.5 s, V0 = 2.1 m²/s², σ = 0.3 m,
//! Δt = 2 s, U0 = 10 m²/s², R = 0.2 m, 2φ = 200°, c = 0.5, cap 1.3.

mod exp_lanes;
mod pedestrian_batch;

use serde::{Deserialize, Serialize};
use socnav_core::Vec2;

use crate::Neighbour;
use pedestrian_batch::{first_lane, BATCH};

/// Social force parameters (Helbing & Molnár 1995 defaults).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SfmParams {
    /// Relaxation time of the driving force, s.
    pub tau_s: f64,
    /// Strength of the pedestrian potential V0, m²/s².
    pub v0_m2_s2: f64,
    /// Range of the pedestrian potential σ, m.
    pub sigma_m: f64,
    /// Step time Δt of the elliptical potential, s.
    pub step_time_s: f64,
    /// Strength of the obstacle potential U0, m²/s².
    pub u0_m2_s2: f64,
    /// Range of the obstacle potential R, m.
    pub obstacle_range_m: f64,
    /// Full field-of-view angle 2φ, degrees.
    pub field_of_view_deg: f64,
    /// Weight of forces from outside the field of view.
    pub outside_view_weight: f64,
    /// Speed cap as a multiple of the preferred speed.
    pub max_speed_factor: f64,
    /// Interactions beyond this distance are ignored, m.
    pub cutoff_m: f64,
}

impl SfmParams {
    /// The first invalid value as `(key, message)`, keys relative to the table: the force
    /// divides by `tau_s` and `sigma_m`, so zero makes every step non-finite.
    pub fn first_invalid(&self) -> Option<(&'static str, String)> {
        let positive = [
            ("tau_s", self.tau_s),
            ("sigma_m", self.sigma_m),
            ("step_time_s", self.step_time_s),
            ("obstacle_range_m", self.obstacle_range_m),
            ("max_speed_factor", self.max_speed_factor),
            ("cutoff_m", self.cutoff_m),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Some((key, format!("must be > 0, got {}", socnav_core::config::show_value(v))));
            }
        }
        for (key, v) in [
            ("v0_m2_s2", self.v0_m2_s2),
            ("u0_m2_s2", self.u0_m2_s2),
            ("outside_view_weight", self.outside_view_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Some((key, format!("must be ≥ 0, got {}", socnav_core::config::show_value(v))));
            }
        }
        if !(self.field_of_view_deg > 0.0 && self.field_of_view_deg <= 360.0) {
            return Some((
                "field_of_view_deg",
                format!("must be in (0, 360], got {}", self.field_of_view_deg),
            ));
        }
        None
    }
}

impl Default for SfmParams {
    fn default() -> Self {
        Self {
            tau_s: 0.5,
            v0_m2_s2: 2.1,
            sigma_m: 0.3,
            step_time_s: 2.0,
            u0_m2_s2: 10.0,
            obstacle_range_m: 0.2,
            field_of_view_deg: 200.0,
            outside_view_weight: 0.5,
            max_speed_factor: 1.3,
            cutoff_m: 8.0,
        }
    }
}

impl SfmParams {
    /// `V0·exp(−b/σ)` at `r_ab` (the expression [`Self::pedestrian_force`] differentiates).
    #[cfg(test)]
    fn potential(&self, r_ab: Vec2, step: Vec2) -> f64 {
        let s = step.norm();
        let a = r_ab.norm() + (r_ab - step).norm();
        let b = 0.5 * (a * a - s * s).max(0.0).sqrt();
        self.v0_m2_s2 * (-b / self.sigma_m).exp()
    }

    /// Repulsive force on an agent at `r_a` from neighbour `n`, `−∇V`, analytically: with
    /// `a = |r_ab| + |r_ab − s_b|`, `b = ½√(a² − s²)`, `−∇V = (V/σ)·a/(4b)·(r̂_ab + (r_ab − s_b)^)`.
    /// Zero where the ellipse degenerates (`b = 0`: the agent exactly on the neighbour's next
    /// step, where `b` has no gradient). One lane of the batched force, so its bits.
    pub fn pedestrian_force(&self, r_a: Vec2, n: &Neighbour) -> Vec2 {
        first_lane(self.pedestrian_force_lanes(r_a, std::slice::from_ref(n)))
    }

    /// Repulsive force on an agent at `r_a` from an obstacle's closest point `c`. One lane of
    /// the batched force, so its bits.
    pub fn obstacle_force(&self, r_a: Vec2, c: Vec2) -> Vec2 {
        first_lane(self.obstacle_force_lanes(r_a, &[c]))
    }

    /// Whether `to_other` (from a person to someone) lies within the field of view around
    /// `heading`, a unit vector (zero: no heading, which sees only what a field of view of
    /// 180° or more takes in, as the force model weighs it).
    pub fn in_view(&self, heading: Vec2, to_other: Vec2) -> bool {
        in_view(heading, to_other, self.cos_half_view())
    }

    /// cos φ, half the field of view's cosine.
    fn cos_half_view(&self) -> f64 {
        (self.field_of_view_deg.to_radians() * 0.5).cos()
    }

    /// The new velocity after one explicit Euler step of the total force.
    #[allow(clippy::too_many_arguments)]
    pub fn step_velocity(
        &self,
        position: Vec2,
        velocity: Vec2,
        preferred: Vec2,
        preferred_speed: f64,
        neighbours: &[Neighbour],
        obstacle_points: &[Vec2],
        dt_s: f64,
    ) -> Vec2 {
        // `velocity.normalized_or_zero()` once moving, with the length taken once.
        let speed_now = velocity.norm();
        let heading = if speed_now > 1e-6 { velocity / speed_now } else { preferred.normalized_or_zero() };
        let cos_half_view = self.cos_half_view();
        let cutoff_sq = self.cutoff_m * self.cutoff_m;
        let mut force = (preferred - velocity) / self.tau_s;
        // The neighbours within the cutoff, in order, a batch at a time (`pedestrian_batch`:
        // every force of a batch at once), each force added in turn; then the walls' points.
        let mut batch = [Neighbour { position: Vec2::ZERO, velocity: Vec2::ZERO, radius_m: 0.0 }; BATCH];
        let mut filled = 0;
        for n in neighbours {
            if (n.position - position).norm_squared() > cutoff_sq {
                continue;
            }
            batch[filled] = *n;
            filled += 1;
            if filled == BATCH {
                let forces = self.pedestrian_force_lanes(position, &batch);
                self.add_weighted(&mut force, forces, BATCH, heading, cos_half_view);
                filled = 0;
            }
        }
        if filled > 0 {
            let forces = self.pedestrian_force_lanes(position, &batch[..filled]);
            self.add_weighted(&mut force, forces, filled, heading, cos_half_view);
        }
        for points in obstacle_points.chunks(BATCH) {
            let forces = self.obstacle_force_lanes(position, points);
            self.add_weighted(&mut force, forces, points.len(), heading, cos_half_view);
        }
        let v = velocity + force * dt_s;
        let cap = self.max_speed_factor * preferred_speed;
        let speed = v.norm();
        if speed > cap {
            v * (cap / speed)
        } else {
            v
        }
    }
}

/// Whether `to_other` lies within the field of view of half-angle cosine `cos_half_view`
/// around `heading`.
fn in_view(heading: Vec2, to_other: Vec2, cos_half_view: f64) -> bool {
    let along = heading.dot(to_other);
    // A field of view wider than 180° (cos φ < 0, as the default 200°) sees whatever is not
    // behind without its length: `along ≥ 0 ≥ |to_other|·cos φ` (the length is never negative,
    // and an infinite one makes the right side −∞), so the answer is the full test's, and one
    // square root per pair is saved.
    if cos_half_view < 0.0 && along >= 0.0 {
        return true;
    }
    along >= to_other.norm() * cos_half_view
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// The shortcut answers as the full test for any direction, field of view (180° and
        /// 360° included) and distance, near and far.
        #[test]
        fn in_view_is_the_full_field_of_view_test(
            heading_rad in -4.0..4.0f64,
            to in (-50.0..50.0f64, -50.0..50.0f64),
            view in proptest::prop_oneof![0.0..360.0f64, proptest::strategy::Just(180.0), proptest::strategy::Just(360.0)],
            scale in proptest::prop_oneof![proptest::strategy::Just(1.0), proptest::strategy::Just(1e-300), proptest::strategy::Just(1e300)],
        ) {
            let heading = Vec2::from_angle(heading_rad);
            let to_other = Vec2::new(to.0, to.1) * scale;
            let cos_half_view = (view.to_radians() * 0.5).cos();
            let full = heading.dot(to_other) >= to_other.norm() * cos_half_view;
            proptest::prop_assert_eq!(in_view(heading, to_other, cos_half_view), full);
        }
    }

    #[test]
    fn static_neighbour_force_is_radial_and_decays() {
        let p = SfmParams::default();
        let n = Neighbour { position: Vec2::ZERO, velocity: Vec2::ZERO, radius_m: 0.3 };
        let f1 = p.pedestrian_force(Vec2::new(1.0, 0.0), &n);
        let f2 = p.pedestrian_force(Vec2::new(2.0, 0.0), &n);
        assert!(f1.x > 0.0 && f1.y.abs() < 1e-6);
        assert!(f1.x > f2.x);
        // For a static neighbour b = |r|, so |f| = V0/σ · exp(−|r|/σ).
        let expected = 2.1 / 0.3 * (-1.0f64 / 0.3).exp();
        assert!((f1.x - expected).abs() < 1e-4, "{} vs {expected}", f1.x);
    }

    /// `−∇V` by central differences, what the analytic force must equal.
    fn numeric_force(p: &SfmParams, r_a: Vec2, n: &Neighbour) -> Vec2 {
        let (r_ab, step, h) = (r_a - n.position, n.velocity * p.step_time_s, 1e-5);
        let (dx, dy) = (Vec2::new(h, 0.0), Vec2::new(0.0, h));
        let gx = (p.potential(r_ab + dx, step) - p.potential(r_ab - dx, step)) / (2.0 * h);
        let gy = (p.potential(r_ab + dy, step) - p.potential(r_ab - dy, step)) / (2.0 * h);
        Vec2::new(-gx, -gy)
    }

    #[test]
    fn the_analytic_force_is_the_potentials_gradient() {
        let p = SfmParams::default();
        // A deterministic spread of positions and walking neighbours around the agent.
        let mut worst = 0.0f64;
        for i in 0..400 {
            let k = i as f64;
            let r_a = Vec2::new((k * 0.37).sin() * 3.0, (k * 0.61).cos() * 3.0);
            let n = Neighbour {
                position: Vec2::new((k * 0.13).cos(), (k * 0.29).sin()),
                velocity: Vec2::new((k * 0.71).sin() * 1.4, (k * 0.53).cos() * 1.4),
                radius_m: 0.3,
            };
            let (exact, numeric) = (p.pedestrian_force(r_a, &n), numeric_force(&p, r_a, &n));
            let error = (exact - numeric).norm() / numeric.norm().max(1e-3);
            worst = worst.max(error);
        }
        assert!(worst < 1e-5, "largest relative error {worst}");
    }

    #[test]
    fn on_the_neighbours_next_step_the_force_is_zero_not_nan() {
        let p = SfmParams::default();
        let n = Neighbour { position: Vec2::ZERO, velocity: Vec2::new(1.0, 0.0), radius_m: 0.3 };
        // r_ab on the segment from the neighbour to its next step: b = 0.
        assert_eq!(p.pedestrian_force(Vec2::new(1.0, 0.0), &n), Vec2::ZERO);
        assert_eq!(p.pedestrian_force(Vec2::ZERO, &n), Vec2::ZERO);
    }

    #[test]
    fn obstacle_force_matches_formula() {
        let p = SfmParams::default();
        let f = p.obstacle_force(Vec2::new(0.0, 0.5), Vec2::ZERO);
        assert!((f.y - 10.0 / 0.2 * (-0.5f64 / 0.2).exp()).abs() < 1e-9 && f.x == 0.0);
    }

    #[test]
    fn free_walker_relaxes_to_preferred_velocity() {
        let p = SfmParams::default();
        let mut v = Vec2::ZERO;
        for _ in 0..400 {
            v = p.step_velocity(Vec2::ZERO, v, Vec2::new(1.2, 0.0), 1.2, &[], &[], 0.05);
        }
        assert!((v.x - 1.2).abs() < 1e-6);
    }
}
