//! [`LaserScan`]: one revolution of a planar lidar, as ROS `sensor_msgs/LaserScan`.

use super::check::{all_finite, within_capacity};
use super::{CapacityError, CheckMessage, MessageFault, MAX_BEAMS};

/// Ranges measured by a planar lidar mounted at the robot's centre, angles in the robot's
/// body frame (0 = straight ahead, counter-clockwise positive).
///
/// Following REP 117, a beam without a return holds `+inf` and an invalid reading `NaN`;
/// consumers must handle both.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct LaserScan {
    /// Time of the scan, seconds since the episode start.
    pub time_s: f64,
    /// Angle of beam 0, radians in the body frame.
    pub angle_min_rad: f64,
    /// Angle between consecutive beams, radians.
    pub angle_increment_rad: f64,
    /// Readings below this are invalid, m.
    pub range_min_m: f64,
    /// Readings above this are invalid, m.
    pub range_max_m: f64,
    /// Number of valid beams in `ranges_m`.
    pub count: u32,
    /// Measured ranges, m; only the first `count` are meaningful.
    pub ranges_m: [f32; MAX_BEAMS],
}

impl Default for LaserScan {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl LaserScan {
    /// A scan with no beams.
    pub const EMPTY: LaserScan = LaserScan {
        time_s: 0.0,
        angle_min_rad: 0.0,
        angle_increment_rad: 0.0,
        range_min_m: 0.0,
        range_max_m: 0.0,
        count: 0,
        ranges_m: [0.0; MAX_BEAMS],
    };

    /// Sets the number of beams, or fails if it exceeds [`MAX_BEAMS`].
    pub fn set_count(&mut self, beams: usize) -> Result<(), CapacityError> {
        if beams > MAX_BEAMS {
            return Err(CapacityError { message: "LaserScan", capacity: MAX_BEAMS });
        }
        self.count = beams as u32;
        Ok(())
    }

    /// The valid ranges.
    pub fn ranges(&self) -> &[f32] {
        &self.ranges_m[..(self.count as usize).min(MAX_BEAMS)]
    }

    /// Body-frame angle of beam `i`, radians.
    pub fn beam_angle_rad(&self, i: usize) -> f64 {
        self.angle_min_rad + self.angle_increment_rad * i as f64
    }

    /// The beam whose direction is nearest the body-frame `bearing_rad`, if the scan has one
    /// there (a scan of less than a full turn says nothing outside its arc; a scan without
    /// beams or with an unusable increment says nothing at all).
    pub fn beam_towards(&self, bearing_rad: f64) -> Option<usize> {
        let inc = self.angle_increment_rad;
        let beams = self.ranges().len();
        if beams == 0 || !(inc > 0.0 && inc.is_finite()) || !bearing_rad.is_finite() {
            return None;
        }
        let tau = std::f64::consts::TAU;
        let per_turn = ((tau / inc).round() as i64).max(1);
        let step = ((bearing_rad - self.angle_min_rad).rem_euclid(tau) / inc).round() as i64;
        let i = step.rem_euclid(per_turn) as usize;
        (i < beams).then_some(i)
    }
}

impl CheckMessage for LaserScan {
    /// Ranges may be `+inf` (no return) or NaN (invalid reading), as REP 117 says; the
    /// count and the beam geometry must be valid.
    fn check(&self) -> Result<(), MessageFault> {
        within_capacity("scan.count", self.count, MAX_BEAMS)?;
        all_finite(
            "scan.geometry",
            &[self.time_s, self.angle_min_rad, self.angle_increment_rad, self.range_min_m],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_past_capacity_is_a_fault_not_a_panic() {
        let mut scan = LaserScan::EMPTY;
        scan.count = 5000;
        assert!(matches!(scan.first_fault(), Some(MessageFault::OverCapacity { field: "scan.count", .. })));
        assert_eq!(scan.ranges().len(), MAX_BEAMS);
        scan.count = 3;
        scan.ranges_m[0] = f32::NAN;
        scan.ranges_m[1] = f32::INFINITY;
        assert_eq!(scan.first_fault(), None);
    }

    #[test]
    fn the_beam_towards_a_bearing_is_the_nearest_one_and_none_outside_a_partial_scan() {
        let mut full = LaserScan { angle_min_rad: -std::f64::consts::PI, ..LaserScan::EMPTY };
        full.angle_increment_rad = std::f64::consts::TAU / 360.0;
        full.set_count(360).unwrap();
        assert_eq!(full.beam_towards(0.0), Some(180));
        assert_eq!(full.beam_towards(std::f64::consts::PI), Some(0));
        assert_eq!(full.beam_towards(-std::f64::consts::PI + 1e-9), Some(0));
        assert_eq!(full.beam_towards(3.0 * std::f64::consts::PI), Some(0)); // any turn
                                                                            // A 90° scan ahead says nothing behind.
        let mut ahead = LaserScan { angle_min_rad: -0.25 * std::f64::consts::PI, ..full };
        ahead.set_count(90).unwrap();
        assert_eq!(ahead.beam_towards(0.0), Some(45));
        assert_eq!(ahead.beam_towards(std::f64::consts::PI), None);
        assert_eq!(LaserScan::EMPTY.beam_towards(0.0), None);
    }
}
