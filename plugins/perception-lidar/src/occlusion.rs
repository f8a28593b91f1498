//! Is a place hidden from the lidar? A track that is missed where the scan could have seen
//! it is probably gone; one missed where something nearer blocks every beam is probably
//! still there, behind it. The tracker lets the second coast far longer than the first.

use socnav_core::{LaserScan, Pose2, Vec2};

/// Whether a body of radius `radius_m` centred at `q` is hidden from the scan taken at
/// `pose`: no beam of the arc it would cover reaches its near surface (each returns nearer,
/// or says nothing). Out of range counts as not hidden: the lidar could not see it anyway,
/// and nobody is expected there.
pub fn hidden(scan: &LaserScan, pose: Pose2, q: Vec2, radius_m: f64, max_range_m: f64) -> bool {
    let to = q - pose.position;
    let d = to.norm();
    let beams = scan.count as usize;
    let inc = scan.angle_increment_rad;
    if beams == 0 || inc <= 0.0 || !inc.is_finite() || d > max_range_m {
        return false;
    }
    if d <= radius_m {
        return false; // on top of the robot: seen or not, not behind anything
    }
    let half_width = (radius_m / d).asin();
    let tau = std::f64::consts::TAU;
    let from_first_beam = (to.y.atan2(to.x) - pose.theta_rad - scan.angle_min_rad).rem_euclid(tau);
    let first = ((from_first_beam - half_width) / inc).ceil() as i64;
    let last = ((from_first_beam + half_width) / inc).floor() as i64;
    let per_turn = ((tau / inc).round() as i64).max(1);
    let near_surface = d - radius_m;
    for k in first..=last {
        let i = k.rem_euclid(per_turn) as usize;
        if i >= beams {
            continue; // outside a scan of less than a full turn: says nothing
        }
        let r = scan.ranges_m[i] as f64;
        // A return at or beyond the near surface, or a beam that saw through: visible.
        if r == f64::INFINITY || (r.is_finite() && r >= near_surface - 0.05) {
            return false;
        }
    }
    true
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
