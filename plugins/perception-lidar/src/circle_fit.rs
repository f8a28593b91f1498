//! A body's centre from the returns on its visible arc: the centre of a circle of known radius
//! fitted to them by least squares (Gauss–Newton on Σ (|pᵢ − c| − r)², lightly damped).
//!
//! A fixed offset from the returns' centroid cannot be right at every range: beams equally
//! spaced in bearing put more returns near the arc's middle than the arc's length does (far
//! away the centroid is π r / 4 in front of the centre, not 2 r / π), and close by the lidar sees
//! less than half the circle. The fit starts from that far-field offset and moves the centre
//! to where the returns lie at the radius from it.

use socnav_core::Vec2;

/// Gauss–Newton steps; each is a 2 × 2 solve, and a well-seen arc settles in three or four.
const STEPS: usize = 6;
/// Damping of the normal equations relative to the number of returns: keeps the step along the
/// arc bounded when the returns cover only a narrow arc.
const DAMPING: f64 = 1e-3;

/// Where the centre of a circle of radius `radius_m` lies whose visible arc holds `points`,
/// seen from `sensor`. Starts `π r / 4` behind their centroid, away from the sensor; returns that
/// start when the fit does not improve on it (too few points, or a cluster that is not round).
pub fn fit_centre(points: &[Vec2], sensor: Vec2, radius_m: f64) -> Vec2 {
    if points.is_empty() {
        return sensor;
    }
    let centroid = points.iter().fold(Vec2::ZERO, |s, p| s + *p) / points.len() as f64;
    let away = (centroid - sensor).normalized_or_zero();
    let start = centroid + away * (std::f64::consts::FRAC_PI_4 * radius_m);
    if points.len() < 3 {
        return start;
    }
    let cost = |c: Vec2| points.iter().map(|p| (p.distance(c) - radius_m).powi(2)).sum::<f64>();
    let mut centre = start;
    for _ in 0..STEPS {
        // Normal equations of the residuals eᵢ = |pᵢ − c| − r, whose gradient in c is −uᵢ.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in points {
            let d = *p - centre;
            let len = d.norm();
            if len <= f64::EPSILON {
                continue;
            }
            let u = d / len;
            let e = len - radius_m;
            a11 += u.x * u.x;
            a12 += u.x * u.y;
            a22 += u.y * u.y;
            b1 += u.x * e;
            b2 += u.y * e;
        }
        let damping = DAMPING * points.len() as f64;
        let (a11, a22) = (a11 + damping, a22 + damping);
        let det = a11 * a22 - a12 * a12;
        if det <= f64::EPSILON {
            break;
        }
        let step = Vec2::new((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        centre += step;
        if step.norm() < 1e-5 {
            break;
        }
    }
    // A centre on the sensor's side of the returns, far from the start or no better a fit
    // is not a body seen from outside: keep the start.
    let behind = (centre - sensor).dot(away) > (centroid - sensor).dot(away);
    if !centre.is_finite() || !behind || centre.distance(start) > radius_m || cost(centre) > cost(start) {
        return start;
    }
    centre
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Returns of beams `step_rad` apart from `sensor` onto a circle of radius `r` at `c`.
    fn arc(sensor: Vec2, c: Vec2, r: f64, step_rad: f64, noise_m: f64) -> Vec<Vec2> {
        let to = c - sensor;
        let (dist, bearing) = (to.norm(), to.y.atan2(to.x));
        let half = (r / dist).asin();
        let mut out = Vec::new();
        let mut k = 0usize;
        let mut a = bearing - half;
        while a <= bearing + half {
            let d = Vec2::from_angle(a);
            // Nearest intersection of sensor + t·d with the circle.
            let b = d.dot(sensor - c);
            let disc = b * b - ((sensor - c).norm_squared() - r * r);
            if disc >= 0.0 {
                // Deterministic ± noise on the range.
                let jitter = if k % 2 == 0 { noise_m } else { -noise_m };
                out.push(sensor + d * (-b - disc.sqrt() + jitter));
            }
            k += 1;
            a += step_rad;
        }
        out
    }

    #[test]
    fn the_centre_is_found_near_and_far() {
        let step = 0.5f64.to_radians();
        for &dist in &[0.7, 1.0, 2.0, 4.0, 8.0] {
            let c = Vec2::new(dist, 0.4);
            let points = arc(Vec2::ZERO, c, 0.3, step, 0.0);
            let fitted = fit_centre(&points, Vec2::ZERO, 0.3);
            assert!(fitted.distance(c) < 0.005, "at {dist} m: {fitted:?} against {c:?}");
            // The centroid's fixed 2r/π offset it replaces is biased towards the sensor.
            let centroid = points.iter().fold(Vec2::ZERO, |s, p| s + *p) / points.len() as f64;
            let fixed = centroid + (centroid.normalized_or_zero()) * (0.6 / std::f64::consts::PI);
            assert!(fixed.distance(c) > 0.02, "at {dist} m the fixed offset is off by {}", fixed.distance(c));
        }
    }

    #[test]
    fn noisy_returns_still_give_the_centre_within_their_noise() {
        let c = Vec2::new(-1.5, 2.0);
        let sensor = Vec2::new(0.2, -0.1);
        let points = arc(sensor, c, 0.3, 0.5f64.to_radians(), 0.02);
        assert!(fit_centre(&points, sensor, 0.3).distance(c) < 0.03);
    }

    #[test]
    fn few_or_flat_returns_keep_the_start() {
        let sensor = Vec2::ZERO;
        let two = [Vec2::new(2.0, 0.0), Vec2::new(2.0, 0.1)];
        let centroid = Vec2::new(2.0, 0.05);
        let start = centroid + centroid.normalized_or_zero() * (std::f64::consts::FRAC_PI_4 * 0.3);
        assert!(fit_centre(&two, sensor, 0.3).distance(start) < 1e-12);
        // A flat board: no circle of that radius fits better than the start by more than a radius.
        let flat: Vec<Vec2> = (0..20).map(|k| Vec2::new(3.0, -0.3 + 0.03 * k as f64)).collect();
        let fitted = fit_centre(&flat, sensor, 0.3);
        assert!(fitted.is_finite() && fitted.x > 3.0, "{fitted:?}");
        assert_eq!(fit_centre(&[], sensor, 0.3), sensor);
    }
}
