//! The 2-D and 3-D linear programs of RVO2 (van den Berg et al. 2011, §5): find the velocity
//! closest to the preferred one that satisfies every ORCA half-plane, or, when infeasible, the
//! one that violates them least. A faithful port of RVO2's `linearProgram1/2/3`.

use socnav_core::Vec2;

const EPSILON: f64 = 1e-5;

/// A directed line; the permitted half-plane is to its left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// A point on the line.
    pub point: Vec2,
    /// Unit direction.
    pub direction: Vec2,
}

fn lp1(lines: &[Line], line_no: usize, radius: f64, opt: Vec2, direction_opt: bool) -> Option<Vec2> {
    let line = lines[line_no];
    let dot = line.point.dot(line.direction);
    let discriminant = dot * dot + radius * radius - line.point.norm_squared();
    if discriminant < 0.0 {
        return None; // the max-speed circle misses this line entirely
    }
    let sqrt_disc = discriminant.sqrt();
    let mut t_left = -dot - sqrt_disc;
    let mut t_right = -dot + sqrt_disc;
    for other in &lines[..line_no] {
        let denominator = line.direction.cross(other.direction);
        let numerator = other.direction.cross(line.point - other.point);
        if denominator.abs() <= EPSILON {
            if numerator < 0.0 {
                return None; // parallel and on the wrong side
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            t_right = t_right.min(t);
        } else {
            t_left = t_left.max(t);
        }
        if t_left > t_right {
            return None;
        }
    }
    let t = if direction_opt {
        if opt.dot(line.direction) > 0.0 {
            t_right
        } else {
            t_left
        }
    } else {
        line.direction.dot(opt - line.point).clamp(t_left, t_right)
    };
    Some(line.point + line.direction * t)
}

/// Solves the 2-D program; returns the number of lines satisfied in order (== `lines.len()` on
/// success) and writes the best velocity found into `result`.
pub fn lp2(lines: &[Line], radius: f64, opt: Vec2, direction_opt: bool, result: &mut Vec2) -> usize {
    *result = if direction_opt {
        opt * radius
    } else if opt.norm_squared() > radius * radius {
        opt.normalized_or_zero() * radius
    } else {
        opt
    };
    for i in 0..lines.len() {
        if lines[i].direction.cross(lines[i].point - *result) > 0.0 {
            match lp1(lines, i, radius, opt, direction_opt) {
                Some(r) => *result = r,
                None => return i,
            }
        }
    }
    lines.len()
}

/// The 3-D program used when the 2-D one is infeasible: minimises the largest violation of
/// the agent lines (the first `num_obstacle_lines` stay hard). `scratch` is reused storage.
pub fn lp3(
    lines: &[Line],
    num_obstacle_lines: usize,
    begin_line: usize,
    radius: f64,
    result: &mut Vec2,
    scratch: &mut Vec<Line>,
) {
    let mut distance = 0.0;
    for i in begin_line..lines.len() {
        if lines[i].direction.cross(lines[i].point - *result) > distance {
            scratch.clear();
            scratch.extend_from_slice(&lines[..num_obstacle_lines]);
            for j in num_obstacle_lines..i {
                let determinant = lines[i].direction.cross(lines[j].direction);
                let point = if determinant.abs() <= EPSILON {
                    if lines[i].direction.dot(lines[j].direction) > 0.0 {
                        continue; // same direction
                    }
                    (lines[i].point + lines[j].point) * 0.5
                } else {
                    lines[i].point
                        + lines[i].direction
                            * (lines[j].direction.cross(lines[i].point - lines[j].point) / determinant)
                };
                let direction = (lines[j].direction - lines[i].direction).normalized_or_zero();
                scratch.push(Line { point, direction });
            }
            let temp = *result;
            let opt = Vec2::new(-lines[i].direction.y, lines[i].direction.x);
            if lp2(scratch, radius, opt, true, result) < scratch.len() {
                // Only possible through numerical error: keep the previous result.
                *result = temp;
            }
            distance = lines[i].direction.cross(lines[i].point - *result);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconstrained_returns_preferred_clamped_to_radius() {
        let mut r = Vec2::ZERO;
        assert_eq!(lp2(&[], 1.0, Vec2::new(0.5, 0.0), false, &mut r), 0);
        assert_eq!(r, Vec2::new(0.5, 0.0));
        lp2(&[], 1.0, Vec2::new(3.0, 4.0), false, &mut r);
        assert!((r.norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn half_plane_projects_preferred_velocity() {
        // Permitted: y ≥ 0.2 (the left side of a line pointing +x through (0, 0.2)).
        let line = Line { point: Vec2::new(0.0, 0.2), direction: Vec2::new(1.0, 0.0) };
        let mut r = Vec2::ZERO;
        assert_eq!(lp2(&[line], 1.0, Vec2::new(0.5, 0.0), false, &mut r), 1);
        assert!((r.x - 0.5).abs() < 1e-12 && (r.y - 0.2).abs() < 1e-12);
    }

    #[test]
    fn infeasible_program_falls_back_to_least_violation() {
        // y ≥ 0.5 and y ≤ -0.5 cannot both hold: lp3 picks y = 0.
        let a = Line { point: Vec2::new(0.0, 0.5), direction: Vec2::new(1.0, 0.0) };
        let b = Line { point: Vec2::new(0.0, -0.5), direction: Vec2::new(-1.0, 0.0) };
        let lines = [a, b];
        let mut r = Vec2::ZERO;
        let fail = lp2(&lines, 1.0, Vec2::new(0.3, 0.0), false, &mut r);
        assert!(fail < lines.len());
        let mut scratch = Vec::new();
        lp3(&lines, 0, fail, 1.0, &mut r, &mut scratch);
        assert!(r.y.abs() < 1e-9, "{r:?}");
    }
}
