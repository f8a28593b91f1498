//! A 360° planar lidar at the robot's centre: one ray per beam against the static map
//! (parry2d ray casts) and the pedestrians (circles), with optional Gaussian range noise,
//! beam dropout and mixed pixels. Beams without a return read `+inf`, dropped beams `NaN`
//! (REP 117).
//!
//! Mixed pixels: a real beam is a cone, and where it straddles a depth edge — a person in
//! front of a wall, a door jamb — it returns a range between the two surfaces, a point in
//! thin air (Tuley, Vandapel & Hebert 2005). With `mixed_pixel_probability` p, a beam whose
//! neighbour's range differs from its own by more than [`MIXED_PIXEL_MIN_JUMP_M`] returns,
//! with probability p, a uniformly drawn range between the two.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use socnav_core::{LaserScan, Pose2, Vec2};

use crate::map::StaticMap;
use crate::pedestrians::Pedestrian;
use crate::scenario::LidarSpec;

/// Distance along a unit ray from `o` in direction `d` to a circle, if it is hit ahead.
pub fn ray_circle(o: Vec2, d: Vec2, center: Vec2, radius_m: f64) -> Option<f64> {
    let oc = center - o;
    let b = d.dot(oc);
    let c = oc.norm_squared() - radius_m * radius_m;
    if c <= 0.0 {
        return Some(0.0); // origin inside the circle
    }
    let disc = b * b - c;
    if disc < 0.0 || b < 0.0 {
        return None;
    }
    Some(b - disc.sqrt())
}

/// A depth edge at least this deep can make a mixed pixel, m.
pub const MIXED_PIXEL_MIN_JUMP_M: f64 = 0.2;

/// Fills `scan` with one revolution seen from `pose` at `time_s`.
pub fn scan(
    spec: &LidarSpec,
    pose: Pose2,
    time_s: f64,
    map: &StaticMap,
    pedestrians: &[Pedestrian],
    rng: &mut ChaCha8Rng,
    scan: &mut LaserScan,
) {
    let beams = spec.beams.min(socnav_core::MAX_BEAMS);
    scan.time_s = time_s;
    scan.angle_min_rad = -std::f64::consts::PI;
    scan.angle_increment_rad = std::f64::consts::TAU / beams as f64;
    scan.range_min_m = spec.range_min_m;
    scan.range_max_m = spec.range_max_m;
    scan.count = beams as u32;
    let noise = (spec.noise_std_m > 0.0).then(|| Normal::new(0.0, spec.noise_std_m).ok()).flatten();
    let o = pose.position;
    let mut true_ranges = [f64::INFINITY; socnav_core::MAX_BEAMS];
    for (i, slot) in true_ranges.iter_mut().enumerate().take(beams) {
        let dir = Vec2::from_angle(pose.theta_rad + scan.beam_angle_rad(i));
        let mut range = map.cast_ray(o, dir, spec.range_max_m).unwrap_or(f64::INFINITY);
        for p in pedestrians.iter().filter(|p| p.active) {
            if let Some(t) = ray_circle(o, dir, p.position, p.radius_m) {
                range = range.min(t);
            }
        }
        *slot = range;
    }
    for i in 0..beams {
        let mut range = true_ranges[i];
        if spec.mixed_pixel_probability > 0.0 && range.is_finite() {
            // The neighbour across the deepest finite edge, if any.
            let neighbours = [true_ranges[(i + beams - 1) % beams], true_ranges[(i + 1) % beams]];
            let other = neighbours
                .into_iter()
                .filter(|r| r.is_finite() && (r - range).abs() > MIXED_PIXEL_MIN_JUMP_M)
                .max_by(|a, b| (a - range).abs().total_cmp(&(b - range).abs()));
            if let Some(other) = other {
                if rng.random::<f64>() < spec.mixed_pixel_probability {
                    range += rng.random::<f64>() * (other - range);
                }
            }
        }
        if range.is_finite() {
            if let Some(n) = &noise {
                range += n.sample(rng);
            }
        }
        if spec.dropout_probability > 0.0 && rng.random::<f64>() < spec.dropout_probability {
            range = f64::NAN;
        }
        scan.ranges_m[i] =
            if range.is_finite() && range > spec.range_max_m { f32::INFINITY } else { range as f32 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::ObstacleSpec;
    use rand::SeedableRng;

    /// A person of radius 0.3 standing at their goal `at`.
    fn standing_person(at: Vec2) -> Pedestrian {
        Pedestrian {
            replay: None,
            id: 0,
            position: at,
            velocity: Vec2::ZERO,
            radius_m: 0.3,
            preferred_speed_mps: 1.0,
            route: vec![at, at],
            next_waypoint: 1,
            appear_s: 0.0,
            active: true,
            arrived: true,
        }
    }

    #[test]
    fn ray_circle_hand_computed() {
        let t = ray_circle(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(3.0, 0.0), 0.5).unwrap();
        assert!((t - 2.5).abs() < 1e-12);
        assert!(ray_circle(Vec2::ZERO, Vec2::new(-1.0, 0.0), Vec2::new(3.0, 0.0), 0.5).is_none());
        assert!(ray_circle(Vec2::ZERO, Vec2::new(0.0, 1.0), Vec2::new(3.0, 0.0), 0.5).is_none());
    }

    #[test]
    fn scan_sees_wall_and_person() {
        let map = StaticMap::new(&[ObstacleSpec::Segment { a: [2.0, -5.0], b: [2.0, 5.0] }]);
        let ped = standing_person(Vec2::new(0.0, 3.0));
        let spec = LidarSpec { beams: 360, ..LidarSpec::default() };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut s = LaserScan::EMPTY;
        scan(&spec, Pose2::new(0.0, 0.0, 0.0), 0.0, &map, &[ped], &mut rng, &mut s);
        // Beam 180 points along +x (angle_min = -π, 1° per beam).
        assert!((s.ranges()[180] - 2.0).abs() < 1e-4, "{}", s.ranges()[180]);
        // Beam 270 points along +y at the person.
        assert!((s.ranges()[270] - 2.7).abs() < 1e-4, "{}", s.ranges()[270]);
        // Beam 0 points along -x: nothing there.
        assert!(s.ranges()[0].is_infinite());
    }

    #[test]
    fn mixed_pixels_fall_between_a_person_and_the_wall_behind_and_nowhere_else() {
        // A person 2 m ahead in front of a wall 4 m ahead: the beams at the person's edges
        // straddle the depth edge.
        let map = StaticMap::new(&[ObstacleSpec::Segment { a: [4.0, -5.0], b: [4.0, 5.0] }]);
        let ped = standing_person(Vec2::new(2.0, 0.0));
        let clean_spec = LidarSpec { beams: 720, ..LidarSpec::default() };
        let mixed_spec = LidarSpec { mixed_pixel_probability: 1.0, ..clean_spec.clone() };
        let (mut clean, mut mixed) = (LaserScan::EMPTY, LaserScan::EMPTY);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        scan(&clean_spec, pose, 0.0, &map, std::slice::from_ref(&ped), &mut rng, &mut clean);
        scan(&mixed_spec, pose, 0.0, &map, &[ped], &mut rng, &mut mixed);
        let changed: Vec<usize> = (0..720).filter(|&i| clean.ranges()[i] != mixed.ranges()[i]).collect();
        assert_eq!(changed.len(), 4, "both edge beams on each side: {changed:?}");
        for i in changed {
            let r = mixed.ranges()[i];
            assert!(r > 1.7 && r < 4.1, "beam {i}: {r} between the surfaces");
        }
    }
}
