//! A 360° planar lidar at the robot's centre: one ray per beam against the static map
//! (parry2d ray casts) and the pedestrians (circles), with optional Gaussian range noise and
//! beam dropout. Beams without a return read `+inf`, dropped beams `NaN` (REP 117).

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
    for i in 0..beams {
        let dir = Vec2::from_angle(pose.theta_rad + scan.beam_angle_rad(i));
        let mut range = map.cast_ray(o, dir, spec.range_max_m).unwrap_or(f64::INFINITY);
        for p in pedestrians.iter().filter(|p| p.active) {
            if let Some(t) = ray_circle(o, dir, p.position, p.radius_m) {
                range = range.min(t);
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
    use crate::scenario::ObstacleSpec;
    use rand::SeedableRng;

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
        let ped = Pedestrian {
            replay: None,
            id: 0,
            position: Vec2::new(0.0, 3.0),
            velocity: Vec2::ZERO,
            radius_m: 0.3,
            preferred_speed_mps: 1.0,
            route: vec![Vec2::new(0.0, 3.0), Vec2::new(0.0, 3.0)],
            next_waypoint: 1,
            appear_s: 0.0,
            active: true,
            arrived: true,
        };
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
}
