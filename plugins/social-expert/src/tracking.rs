//! The expert's tracking law, shared by its roll-outs and by the `plan-tracker` kinematic
//! stage that executes its plans: aim at where the timed plan will be `lookahead_s` from now
//! and drive there within the base's limits. Because the roll-outs and the executed robot use
//! the same law, what the expert predicted for the first tick is what happens.

use socnav_core::{normalize_angle, BaseLimits, Kinematics, PlanPoint, Pose2, Vec2, VelocityCmd};

/// Limits and gain of the tracking law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingLaw {
    /// How far ahead on the timed plan the carrot is, s.
    pub lookahead_s: f64,
    /// Largest speed commanded, m/s.
    pub max_speed_mps: f64,
    /// Largest turn rate commanded, rad/s.
    pub max_omega_rad_s: f64,
}

/// Turn-rate gain per radian of heading error, 1/s.
const HEADING_GAIN: f64 = 3.0;

/// A unicycle whose carrot is behind it and nearer than this has overshot a stop (braking
/// within the base's deceleration): it holds still rather than turning round to drive back, m.
const OVERSHOOT_TOLERANCE_M: f64 = 0.15;

impl TrackingLaw {
    /// The law within `limits`, the base's (`RobotState::limits`; unstated ones are `+inf`):
    /// its speed and turn rate may only be narrowed by them, never widened.
    pub fn within(&self, limits: &BaseLimits) -> TrackingLaw {
        TrackingLaw {
            max_speed_mps: self.max_speed_mps.min(limits.max_speed_mps),
            max_omega_rad_s: self.max_omega_rad_s.min(limits.max_omega_rad_s),
            ..*self
        }
    }

    /// The command that drives a base at `pose` towards `carrot`, to arrive in `lookahead_s`.
    pub fn command(&self, kinematics: Kinematics, pose: Pose2, carrot: Vec2) -> VelocityCmd {
        let to = carrot - pose.position;
        let dist = to.norm();
        if dist < 1e-3 {
            return VelocityCmd::ZERO;
        }
        let v = (dist / self.lookahead_s).min(self.max_speed_mps);
        let err = normalize_angle(to.angle() - pose.theta_rad);
        let omega = (HEADING_GAIN * err).clamp(-self.max_omega_rad_s, self.max_omega_rad_s);
        match kinematics {
            Kinematics::Unicycle => {
                let behind = err.abs() >= std::f64::consts::FRAC_PI_2;
                if behind && dist < OVERSHOOT_TOLERANCE_M {
                    return VelocityCmd::ZERO;
                }
                let forward = if behind { 0.0 } else { v * err.cos() };
                VelocityCmd::unicycle(forward, omega)
            }
            Kinematics::Holonomic => {
                let body = (to / dist * v).rotated(-pose.theta_rad);
                VelocityCmd { vx_mps: body.x, vy_mps: body.y, omega_rad_s: omega }
            }
        }
    }
}

/// Where a timed plan is `t_s` after its start: linear between waypoints, the first waypoint
/// before it, the last after it (`None` for an empty plan).
pub fn plan_position_at(points: &[PlanPoint], t_s: f64) -> Option<Vec2> {
    let first = points.first()?;
    if t_s <= first.t_s {
        return Some(first.position);
    }
    let i = points.partition_point(|p| p.t_s <= t_s);
    let Some(b) = points.get(i) else { return points.last().map(|p| p.position) };
    let a = &points[i - 1];
    let span = b.t_s - a.t_s;
    let frac = if span > 0.0 { (t_s - a.t_s) / span } else { 1.0 };
    Some(a.position.lerp(b.position, frac))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(t_s: f64, x: f64) -> PlanPoint {
        PlanPoint { t_s, position: Vec2::new(x, 0.0), heading_rad: 0.0, sigma_m: 0.1 }
    }

    #[test]
    fn plan_positions_by_hand() {
        let plan = [point(0.5, 1.0), point(1.0, 2.0)];
        assert_eq!(plan_position_at(&plan, 0.2), Some(Vec2::new(1.0, 0.0)));
        assert_eq!(plan_position_at(&plan, 0.75), Some(Vec2::new(1.5, 0.0)));
        assert_eq!(plan_position_at(&plan, 9.0), Some(Vec2::new(2.0, 0.0)));
        assert_eq!(plan_position_at(&[], 1.0), None);
    }

    #[test]
    fn a_unicycle_just_past_its_carrot_holds_still_instead_of_turning_round() {
        let law = TrackingLaw { lookahead_s: 0.5, max_speed_mps: 1.0, max_omega_rad_s: 2.0 };
        let pose = Pose2::new(0.0, 0.0, 0.0);
        // 7 cm past a stop: hold still.
        assert_eq!(law.command(Kinematics::Unicycle, pose, Vec2::new(-0.07, 0.01)), VelocityCmd::ZERO);
        // Far behind: turn towards it.
        let cmd = law.command(Kinematics::Unicycle, pose, Vec2::new(-1.0, 0.1));
        assert!(cmd.vx_mps == 0.0 && cmd.omega_rad_s.abs() == 2.0, "{cmd:?}");
        // A holonomic base steps back.
        let cmd = law.command(Kinematics::Holonomic, pose, Vec2::new(-0.07, 0.0));
        assert!(cmd.vx_mps < 0.0, "{cmd:?}");
    }

    #[test]
    fn a_slower_base_narrows_the_law_and_an_unstated_one_leaves_it() {
        let law = TrackingLaw { lookahead_s: 0.5, max_speed_mps: 1.0, max_omega_rad_s: 2.0 };
        assert_eq!(law.within(&BaseLimits::UNSTATED), law);
        let slow = BaseLimits { max_speed_mps: 0.4, max_omega_rad_s: 3.0, ..BaseLimits::UNSTATED };
        let narrowed = law.within(&slow);
        assert_eq!((narrowed.max_speed_mps, narrowed.max_omega_rad_s), (0.4, 2.0));
        let cmd = narrowed.command(Kinematics::Unicycle, Pose2::new(0.0, 0.0, 0.0), Vec2::new(2.0, 0.0));
        assert!((cmd.vx_mps - 0.4).abs() < 1e-12, "{cmd:?}");
    }

    #[test]
    fn the_law_arrives_in_the_lookahead_within_the_limits() {
        let law = TrackingLaw { lookahead_s: 0.5, max_speed_mps: 1.0, max_omega_rad_s: 2.0 };
        let ahead = law.command(Kinematics::Unicycle, Pose2::new(0.0, 0.0, 0.0), Vec2::new(0.4, 0.0));
        assert_eq!(ahead, VelocityCmd::unicycle(0.8, 0.0));
        let far = law.command(Kinematics::Unicycle, Pose2::new(0.0, 0.0, 0.0), Vec2::new(5.0, 0.0));
        assert_eq!(far.vx_mps, 1.0);
        // Behind: turn on the spot at the turn-rate limit, no reversing.
        let behind = law.command(Kinematics::Unicycle, Pose2::new(0.0, 0.0, 0.0), Vec2::new(-1.0, 0.1));
        assert_eq!((behind.vx_mps, behind.omega_rad_s), (0.0, 2.0));
        // A holonomic base moves straight at it, sideways included.
        let side = law.command(Kinematics::Holonomic, Pose2::new(0.0, 0.0, 0.0), Vec2::new(0.0, 0.25));
        assert!((side.vy_mps - 0.5).abs() < 1e-12 && side.vx_mps.abs() < 1e-12);
    }
}
