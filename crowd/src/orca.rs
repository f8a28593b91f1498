//! ORCA: Optimal Reciprocal Collision Avoidance (van den Berg, Guy, Lin, Manocha 2011), as in
//! RVO2 and CrowdNav. Each agent takes half the responsibility for avoiding each neighbour.
//!
//! Static obstacles: RVO2 builds obstacle lines from polygon edges. Here each obstacle within
//! range contributes the half-plane of the velocity obstacle of its closest point (a static
//! point of radius 0) over `time_horizon_obst_s`, with full responsibility; for walls and
//! convex obstacles near the agent this is the same constraint to first order.

use serde::{Deserialize, Serialize};
use socnav_core::Vec2;

use crate::linear_program::{lp2, lp3, Line};
use crate::Neighbour;

/// ORCA parameters; defaults are CrowdNav's.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaParams {
    /// Neighbours this far or farther are ignored, m (RVO2's `distSq < rangeSq`).
    pub neighbor_dist_m: f64,
    /// At most this many nearest neighbours are considered.
    pub max_neighbors: usize,
    /// Horizon over which collisions with agents are avoided, s.
    pub time_horizon_s: f64,
    /// Horizon over which collisions with obstacles are avoided, s.
    pub time_horizon_obst_s: f64,
    /// Agents' speed limit as a multiple of their preferred speed.
    pub max_speed_factor: f64,
    /// Added to this agent's radius and to every neighbour's when building the velocity
    /// obstacles, m: CrowdNav's ORCA adds 0.01 (`crowd_sim/envs/policy/orca.py`), so its
    /// agents keep 0.02 m more apart than contact. 0 keeps RVO2's exact radii.
    pub radius_padding_m: f64,
}

impl Default for OrcaParams {
    fn default() -> Self {
        Self {
            neighbor_dist_m: 10.0,
            max_neighbors: 10,
            time_horizon_s: 5.0,
            time_horizon_obst_s: 5.0,
            max_speed_factor: 1.0,
            radius_padding_m: 0.0,
        }
    }
}

impl OrcaParams {
    /// The first invalid value as `(key, message)`, keys relative to the table.
    pub fn first_invalid(&self) -> Option<(&'static str, String)> {
        for (key, v) in [
            ("neighbor_dist_m", self.neighbor_dist_m),
            ("time_horizon_s", self.time_horizon_s),
            ("time_horizon_obst_s", self.time_horizon_obst_s),
            ("max_speed_factor", self.max_speed_factor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Some((key, format!("must be > 0, got {}", socnav_core::config::show_value(v))));
            }
        }
        if !(self.radius_padding_m.is_finite() && (0.0..=1.0).contains(&self.radius_padding_m)) {
            return Some(("radius_padding_m", format!("must be in [0, 1] m, got {}", self.radius_padding_m)));
        }
        if self.max_neighbors > socnav_core::MAX_AGENTS {
            return Some((
                "max_neighbors",
                format!("must be ≤ {}, got {}", socnav_core::MAX_AGENTS, self.max_neighbors),
            ));
        }
        None
    }
}

/// Reusable storage for one ORCA solve.
#[derive(Clone, Default, Debug)]
pub struct OrcaScratch {
    lines: Vec<Line>,
    projected: Vec<Line>,
    order: Vec<(f64, usize)>,
}

/// The ORCA velocity of one agent.
#[allow(clippy::too_many_arguments)]
pub fn orca_velocity(
    params: &OrcaParams,
    position: Vec2,
    velocity: Vec2,
    radius_m: f64,
    preferred: Vec2,
    max_speed: f64,
    neighbours: &[Neighbour],
    obstacle_points: &[Vec2],
    dt_s: f64,
    scratch: &mut OrcaScratch,
) -> Vec2 {
    let OrcaScratch { lines, projected, order } = scratch;
    lines.clear();
    let pad = params.radius_padding_m;
    let radius_m = radius_m + pad;

    // Obstacle lines first: they stay hard in the 3-D fallback.
    for &c in obstacle_points {
        lines.push(vo_line(
            position,
            velocity,
            radius_m,
            c,
            Vec2::ZERO,
            0.0,
            params.time_horizon_obst_s,
            dt_s,
            1.0,
        ));
    }
    let num_obstacle_lines = lines.len();

    // The nearest `max_neighbors` within `neighbor_dist_m`, by squared distance, as RVO2's
    // `insertAgentNeighbor` (`distSq < rangeSq`; no root for any of them).
    order.clear();
    let range_sq = params.neighbor_dist_m * params.neighbor_dist_m;
    for (i, n) in neighbours.iter().enumerate() {
        let d_sq = (n.position - position).norm_squared();
        if d_sq < range_sq {
            order.push((d_sq, i));
        }
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order.truncate(params.max_neighbors);
    for &(_, i) in order.iter() {
        let n = &neighbours[i];
        lines.push(vo_line(
            position,
            velocity,
            radius_m,
            n.position,
            n.velocity,
            n.radius_m + pad,
            params.time_horizon_s,
            dt_s,
            0.5,
        ));
    }

    let mut result = Vec2::ZERO;
    let fail = lp2(lines, max_speed, preferred, false, &mut result);
    if fail < lines.len() {
        lp3(lines, num_obstacle_lines, fail, max_speed, &mut result, projected);
    }
    result
}

/// The ORCA half-plane induced by one neighbour (RVO2 `computeNewVelocity`, agent part);
/// `responsibility` is 0.5 for reciprocal agents and 1.0 for static obstacles.
#[allow(clippy::too_many_arguments)]
fn vo_line(
    position: Vec2,
    velocity: Vec2,
    radius_m: f64,
    other_position: Vec2,
    other_velocity: Vec2,
    other_radius_m: f64,
    time_horizon_s: f64,
    dt_s: f64,
    responsibility: f64,
) -> Line {
    let inv_horizon = 1.0 / time_horizon_s;
    let rel_pos = other_position - position;
    let rel_vel = velocity - other_velocity;
    let dist_sq = rel_pos.norm_squared();
    let combined = radius_m + other_radius_m;
    let combined_sq = combined * combined;
    let (direction, u);
    if dist_sq > combined_sq {
        // No collision yet.
        let w = rel_vel - rel_pos * inv_horizon;
        let w_len_sq = w.norm_squared();
        let dot1 = w.dot(rel_pos);
        if dot1 < 0.0 && dot1 * dot1 > combined_sq * w_len_sq {
            // Project on the cut-off circle.
            let w_len = w_len_sq.sqrt();
            let unit_w = w / w_len;
            direction = Vec2::new(unit_w.y, -unit_w.x);
            u = unit_w * (combined * inv_horizon - w_len);
        } else {
            // Project on a leg.
            let leg = (dist_sq - combined_sq).sqrt();
            direction = if rel_pos.cross(w) > 0.0 {
                Vec2::new(rel_pos.x * leg - rel_pos.y * combined, rel_pos.x * combined + rel_pos.y * leg)
                    / dist_sq
            } else {
                -Vec2::new(rel_pos.x * leg + rel_pos.y * combined, -rel_pos.x * combined + rel_pos.y * leg)
                    / dist_sq
            };
            u = direction * rel_vel.dot(direction) - rel_vel;
        }
    } else {
        // Already colliding: resolve within one time step.
        let inv_dt = 1.0 / dt_s;
        let w = rel_vel - rel_pos * inv_dt;
        let w_len = w.norm().max(1e-12);
        let unit_w = w / w_len;
        direction = Vec2::new(unit_w.y, -unit_w.x);
        u = unit_w * (combined * inv_dt - w_len);
    }
    Line { point: velocity + u * responsibility, direction }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closest two agents 0.3 m in radius come when they pass head-on, less contact (0.6 m).
    fn head_on_min_gap(p: &OrcaParams) -> (f64, Vec2, Vec2) {
        let mut s = OrcaScratch::default();
        let (mut a, mut b) = (Vec2::new(-4.0, 0.01), Vec2::new(4.0, -0.01));
        let (mut va, mut vb) = (Vec2::ZERO, Vec2::ZERO);
        let dt = 0.1;
        let mut min_gap = f64::INFINITY;
        for _ in 0..120 {
            let pa = (Vec2::new(4.0, 0.0) - a).normalized_or_zero();
            let pb = (Vec2::new(-4.0, 0.0) - b).normalized_or_zero();
            let na = [Neighbour { position: b, velocity: vb, radius_m: 0.3 }];
            let nb = [Neighbour { position: a, velocity: va, radius_m: 0.3 }];
            let new_a = orca_velocity(p, a, va, 0.3, pa, 1.0, &na, &[], dt, &mut s);
            let new_b = orca_velocity(p, b, vb, 0.3, pb, 1.0, &nb, &[], dt, &mut s);
            va = new_a;
            vb = new_b;
            a += va * dt;
            b += vb * dt;
            min_gap = min_gap.min(a.distance(b) - 0.6);
        }
        (min_gap, a, b)
    }

    #[test]
    fn two_agents_head_on_swerve_and_never_overlap() {
        let (min_gap, a, b) = head_on_min_gap(&OrcaParams::default());
        assert!(min_gap > -1e-3, "agents overlapped: {min_gap}");
        assert!(a.x > 3.0 && b.x < -3.0, "agents did not pass: {a:?} {b:?}");
    }

    #[test]
    fn crowdnavs_radius_padding_keeps_agents_that_much_apart() {
        let (exact, ..) = head_on_min_gap(&OrcaParams::default());
        let (padded, a, b) = head_on_min_gap(&OrcaParams { radius_padding_m: 0.01, ..OrcaParams::default() });
        assert!(exact < 0.01, "without padding ORCA grazes: {exact}");
        assert!(padded > 0.02 - 1e-3, "padded agents came within {padded} m of contact");
        assert!(a.x > 3.0 && b.x < -3.0);
    }

    #[test]
    fn wall_point_keeps_agent_out() {
        let p = OrcaParams::default();
        let mut s = OrcaScratch::default();
        let mut a = Vec2::new(0.0, 0.0);
        let mut v = Vec2::ZERO;
        for _ in 0..50 {
            let wall = Vec2::new(1.0, a.y); // wall x = 1
            v = orca_velocity(&p, a, v, 0.3, Vec2::new(1.0, 0.0), 1.0, &[], &[wall], 0.1, &mut s);
            a += v * 0.1;
        }
        assert!(a.x < 0.7 + 1e-6, "agent went through the wall: {a:?}");
    }
}
