//! Is a place hidden from the lidar? A track that is missed where the scan could have seen
//! it is probably gone; one missed where something nearer blocks every beam is probably
//! still there, behind it. The tracker lets the second coast far longer than the first.

use socnav_core::{LaserScan, Pose2, Vec2};

/// Whether a body of radius `radius_m` centred at `q` is hidden from the scan taken at
/// `pose`: no beam of the arc it would cover reaches its near surface (each returns nearer,
/// or says nothing). Out of range counts as not hidden: the lidar could not see it anyway,
/// and nobody is expected there.
pub fn hidden(scan: &LaserScan, pose: Pose2, q: Vec2, radius_m: f64, max_range_m: f64) -> bool {
    let d = q.distance(pose.position);
    let inc = scan.angle_increment_rad;
    if scan.count == 0 || !(inc > 0.0 && inc.is_finite()) || d > max_range_m || d <= radius_m {
        return false; // no scan, out of range, or on top of the robot: not behind anything
    }
    let near_surface = d - radius_m;
    // A return at or beyond the near surface, or a beam that saw through: visible.
    !beams_over(scan, pose, q, radius_m)
        .any(|r| r == f64::INFINITY || (r.is_finite() && r >= near_surface - 0.05))
}

/// How many returns of the scan lie on a body of radius `radius_m` centred at `q` (within
/// 5 cm of its outline or inside it): whether the lidar sees that person, and how well.
pub fn returns_on(scan: &LaserScan, pose: Pose2, q: Vec2, radius_m: f64) -> usize {
    let d = q.distance(pose.position);
    if d <= radius_m {
        return 0;
    }
    let along = |r: f64| (r - (d * d - radius_m * radius_m).max(0.0).sqrt()).abs();
    beams_over(scan, pose, q, radius_m)
        .filter(|&r| r.is_finite() && r > 0.0 && along(r) <= radius_m + 0.05)
        .count()
}

/// The ranges of the beams whose direction passes within `radius_m` of `q` (NaN for the
/// beams outside a scan of less than a full turn).
fn beams_over(scan: &LaserScan, pose: Pose2, q: Vec2, radius_m: f64) -> impl Iterator<Item = f64> + '_ {
    let to = q - pose.position;
    let d = to.norm();
    let beams = scan.count as usize;
    let inc = scan.angle_increment_rad;
    let usable = beams > 0 && inc > 0.0 && inc.is_finite() && d > radius_m;
    let half_width = if usable { (radius_m / d).asin() } else { 0.0 };
    let tau = std::f64::consts::TAU;
    let from_first_beam = (to.y.atan2(to.x) - pose.theta_rad - scan.angle_min_rad).rem_euclid(tau);
    let (first, last) = if usable {
        (
            ((from_first_beam - half_width) / inc).ceil() as i64,
            ((from_first_beam + half_width) / inc).floor() as i64,
        )
    } else {
        (1, 0)
    };
    let per_turn = if usable { ((tau / inc).round() as i64).max(1) } else { 1 };
    (first..=last).map(move |k| {
        let i = k.rem_euclid(per_turn) as usize;
        if i < beams {
            scan.ranges_m[i] as f64
        } else {
            f64::NAN // outside a scan of less than a full turn: says nothing
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(ranges: impl Fn(f64) -> f32) -> LaserScan {
        let mut s = LaserScan::EMPTY;
        s.set_count(720).unwrap();
        s.angle_min_rad = -std::f64::consts::PI;
        s.angle_increment_rad = std::f64::consts::TAU / 720.0;
        for i in 0..720 {
            s.ranges_m[i] = ranges(s.beam_angle_rad(i));
        }
        s
    }

    #[test]
    fn behind_a_nearer_body_is_hidden_in_the_open_is_not() {
        let origin = Pose2::new(0.0, 0.0, 0.0);
        // Something 2 m away covering ±0.2 rad ahead; free elsewhere.
        let s = scan(|a| if a.abs() < 0.2 { 2.0 } else { f32::INFINITY });
        assert!(hidden(&s, origin, Vec2::new(5.0, 0.0), 0.3, 10.0));
        assert!(!hidden(&s, origin, Vec2::new(0.0, 5.0), 0.3, 10.0), "in the open");
        assert!(!hidden(&s, origin, Vec2::new(1.0, 0.0), 0.3, 10.0), "in front of the blocker");
        assert!(!hidden(&s, origin, Vec2::new(20.0, 0.0), 0.3, 10.0), "out of range");
        // Half behind the blocker's edge: some beams reach it, so it could have been seen.
        assert!(!hidden(&s, origin, Vec2::new(5.0, 5.0 * 0.2f64.tan()), 0.3, 10.0));
    }

    #[test]
    fn returns_on_a_person_count_only_the_beams_that_end_on_them() {
        let origin = Pose2::new(0.0, 0.0, 0.0);
        // A person of radius 0.3 at (5, 0): its near surface 4.7 m along the central beams.
        let on = scan(|a| if a.abs() < 0.05 { 4.72 } else { f32::INFINITY });
        let n = returns_on(&on, origin, Vec2::new(5.0, 0.0), 0.3);
        assert!(n >= 10, "{n}");
        // Something nearer in front of them: the beams end there, not on the person.
        let blocked = scan(|a| if a.abs() < 0.2 { 2.0 } else { f32::INFINITY });
        assert_eq!(returns_on(&blocked, origin, Vec2::new(5.0, 0.0), 0.3), 0);
    }

    #[test]
    fn the_robot_heading_turns_the_scan() {
        let s = scan(|a| if a.abs() < 0.2 { 2.0 } else { f32::INFINITY });
        let facing_up = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!(hidden(&s, facing_up, Vec2::new(0.0, 5.0), 0.3, 10.0));
        assert!(!hidden(&s, facing_up, Vec2::new(5.0, 0.0), 0.3, 10.0));
    }

    #[test]
    fn dropped_beams_alone_hide_and_empty_scans_never_do() {
        let origin = Pose2::new(0.0, 0.0, 0.0);
        let s = scan(|_| f32::NAN);
        assert!(hidden(&s, origin, Vec2::new(5.0, 0.0), 0.3, 10.0), "no beam could see it");
        assert!(!hidden(&LaserScan::EMPTY, origin, Vec2::new(5.0, 0.0), 0.3, 10.0));
    }
}
