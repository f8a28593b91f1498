//! The robot base: a unicycle (differential drive) or holonomic body that follows velocity
//! commands within speed and acceleration limits. A unicycle is integrated exactly along arcs;
//! a holonomic base moves straight along its commanded (world-frame) velocity while its heading
//! turns independently, and may move in any direction within its speed disc (CrowdNav's
//! holonomic robot: `px += vx·dt`), so `max_reverse_mps` limits unicycles only.

use socnav_core::{Kinematics, Pose2, RobotState, Vec2, VelocityCmd};

use crate::scenario::RobotSpec;

/// Speed and acceleration limits of the base: the core message every planner reads.
pub use socnav_core::BaseLimits;

impl From<&RobotSpec> for BaseLimits {
    fn from(s: &RobotSpec) -> Self {
        Self {
            max_speed_mps: s.max_speed_mps,
            max_reverse_mps: s.max_reverse_mps,
            max_omega_rad_s: s.max_omega_rad_s,
            max_accel_mps2: s.max_accel_mps2,
            max_alpha_rad_s2: s.max_alpha_rad_s2,
        }
    }
}

/// The robot's body state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotBody {
    /// Pose in the world frame.
    pub pose: Pose2,
    /// Body-frame velocity (forward, left), m/s.
    pub body_velocity: Vec2,
    /// Turn rate, rad/s.
    pub omega_rad_s: f64,
    /// Footprint radius, m.
    pub radius_m: f64,
    /// Kinematic model.
    pub kinematics: Kinematics,
    /// Limits.
    pub limits: BaseLimits,
}

fn approach(current: f64, target: f64, max_delta: f64) -> f64 {
    current + (target - current).clamp(-max_delta, max_delta)
}

impl RobotBody {
    /// World-frame linear velocity, m/s.
    pub fn world_velocity(&self) -> Vec2 {
        self.body_velocity.rotated(self.pose.theta_rad)
    }

    /// Applies one command for `dt_s`: clamps it to the limits, ramps the velocity within the
    /// acceleration limits, then integrates the pose. Non-finite commands are treated as stop.
    pub fn step(&mut self, cmd: &VelocityCmd, dt_s: f64) {
        let l = self.limits;
        let finite = cmd.vx_mps.is_finite() && cmd.vy_mps.is_finite() && cmd.omega_rad_s.is_finite();
        let cmd = if finite { *cmd } else { VelocityCmd::ZERO };
        let (mut target_vx, mut target_vy) = match self.kinematics {
            Kinematics::Unicycle => (cmd.vx_mps.clamp(-l.max_reverse_mps, l.max_speed_mps), 0.0),
            Kinematics::Holonomic => (
                cmd.vx_mps.clamp(-l.max_speed_mps, l.max_speed_mps),
                cmd.vy_mps.clamp(-l.max_speed_mps, l.max_speed_mps),
            ),
        };
        let target_speed = socnav_core::geometry::hypot(target_vx, target_vy);
        if target_speed > l.max_speed_mps {
            let s = l.max_speed_mps / target_speed;
            target_vx *= s;
            target_vy *= s;
        }
        let target_w = cmd.omega_rad_s.clamp(-l.max_omega_rad_s, l.max_omega_rad_s);
        // Limit the change of the velocity vector; both the current and the target velocity lie
        // in the (convex) speed disc, so every step between them does too.
        let current = self.body_velocity;
        let delta = (Vec2::new(target_vx, target_vy) - current).clamp_norm(l.max_accel_mps2 * dt_s);
        let Vec2 { x: vx, y: vy } = current + delta;
        let w = approach(self.omega_rad_s, target_w, l.max_alpha_rad_s2 * dt_s);
        self.omega_rad_s = w;
        match self.kinematics {
            Kinematics::Unicycle => {
                self.body_velocity = Vec2::new(vx, vy);
                self.pose = integrate(self.pose, self.body_velocity, w, dt_s);
            }
            Kinematics::Holonomic => {
                // Straight along the world velocity of the command (taken in the heading at the
                // start of the step); the body turns under it, the velocity stays.
                let world = Vec2::new(vx, vy).rotated(self.pose.theta_rad);
                let theta = socnav_core::normalize_angle(self.pose.theta_rad + w * dt_s);
                let position = self.pose.position + world * dt_s;
                self.pose = Pose2::new(position.x, position.y, theta);
                self.body_velocity = world.rotated(-theta);
            }
        }
    }

    /// The core message for this body.
    pub fn state(&self, time_s: f64, goal: Vec2) -> RobotState {
        RobotState {
            time_s,
            pose: self.pose,
            velocity: self.world_velocity(),
            omega_rad_s: self.omega_rad_s,
            goal,
            radius_m: self.radius_m,
            kinematics: self.kinematics,
            limits: self.limits,
        }
    }
}

/// Integrates a constant body velocity and turn rate (re-exported from socnav-core).
pub use socnav_core::geometry::integrate_body_velocity as integrate;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use socnav_core::normalize_angle;

    fn body(kinematics: Kinematics) -> RobotBody {
        RobotBody {
            pose: Pose2::new(0.0, 0.0, 0.0),
            body_velocity: Vec2::ZERO,
            omega_rad_s: 0.0,
            radius_m: 0.3,
            kinematics,
            limits: BaseLimits {
                max_speed_mps: 1.0,
                max_reverse_mps: 0.0,
                max_omega_rad_s: 2.0,
                max_accel_mps2: 1.0,
                max_alpha_rad_s2: 3.0,
            },
        }
    }

    #[test]
    fn quarter_circle_is_exact() {
        // v = 1, w = π/2 for 1 s: quarter circle of radius 2/π.
        let r = 2.0 / std::f64::consts::PI;
        let p = integrate(Pose2::new(0.0, 0.0, 0.0), Vec2::new(1.0, 0.0), std::f64::consts::FRAC_PI_2, 1.0);
        assert!((p.position.x - r).abs() < 1e-12 && (p.position.y - r).abs() < 1e-12);
        assert!((p.theta_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn acceleration_is_limited_and_unicycle_ignores_lateral() {
        let mut b = body(Kinematics::Unicycle);
        b.step(&VelocityCmd { vx_mps: 5.0, vy_mps: 3.0, omega_rad_s: 0.0 }, 0.1);
        assert!((b.body_velocity.x - 0.1).abs() < 1e-12);
        assert_eq!(b.body_velocity.y, 0.0);
        for _ in 0..100 {
            b.step(&VelocityCmd::unicycle(5.0, 0.0), 0.1);
        }
        assert!((b.body_velocity.x - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_holonomic_base_moves_along_its_command_while_turning_and_backwards() {
        let mut b = body(Kinematics::Holonomic);
        b.limits.max_accel_mps2 = 100.0;
        b.limits.max_alpha_rad_s2 = 100.0;
        // Facing +x, commanded (0, 1) m/s in its frame while turning at 2 rad/s: it moves
        // straight along +y (an arc-integrated body would curve).
        b.step(&VelocityCmd { vx_mps: 0.0, vy_mps: 1.0, omega_rad_s: 2.0 }, 0.25);
        assert!(b.pose.position.x.abs() < 1e-12 && (b.pose.position.y - 0.25).abs() < 1e-12, "{:?}", b.pose);
        assert!((b.pose.theta_rad - 0.5).abs() < 1e-12);
        assert!((b.world_velocity() - Vec2::new(0.0, 1.0)).norm() < 1e-12);
        // Backwards relative to its heading, with max_reverse_mps = 0.
        let mut b = body(Kinematics::Holonomic);
        b.limits.max_accel_mps2 = 100.0;
        b.step(&VelocityCmd { vx_mps: -0.8, vy_mps: 0.0, omega_rad_s: 0.0 }, 0.5);
        assert!((b.pose.position.x + 0.4).abs() < 1e-12, "{:?}", b.pose);
    }

    #[test]
    fn nan_command_stops() {
        let mut b = body(Kinematics::Holonomic);
        b.body_velocity = Vec2::new(0.05, 0.0);
        b.step(&VelocityCmd { vx_mps: f64::NAN, vy_mps: 0.0, omega_rad_s: 0.0 }, 0.1);
        assert_eq!(b.body_velocity, Vec2::ZERO);
        assert!(b.pose.is_finite());
    }

    proptest! {
        #[test]
        fn straight_motion_travels_v_dt(v in 0.0f64..2.0, th in -3.0f64..3.0, dt in 0.01f64..1.0) {
            let p = integrate(Pose2::new(1.0, 2.0, th), Vec2::new(v, 0.0), 0.0, dt);
            prop_assert!((p.position.distance(Vec2::new(1.0, 2.0)) - v * dt).abs() < 1e-9);
            prop_assert!((p.theta_rad - normalize_angle(th)).abs() < 1e-12);
        }

        #[test]
        fn two_half_steps_equal_one_step(vx in -2.0f64..2.0, vy in -2.0f64..2.0,
                                         w in -3.0f64..3.0, th in -3.0f64..3.0, dt in 0.01f64..1.0) {
            let start = Pose2::new(0.5, -0.5, th);
            let v = Vec2::new(vx, vy);
            let once = integrate(start, v, w, dt);
            let twice = integrate(integrate(start, v, w, dt / 2.0), v, w, dt / 2.0);
            prop_assert!(once.position.distance(twice.position) < 1e-9);
            prop_assert!(normalize_angle(once.theta_rad - twice.theta_rad).abs() < 1e-9);
        }

        #[test]
        fn speed_stays_within_limits(cmds in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0, -9.0f64..9.0), 1..50),
                                     holonomic in any::<bool>()) {
            let mut b = body(if holonomic { Kinematics::Holonomic } else { Kinematics::Unicycle });
            for (vx, vy, w) in cmds {
                // The acceleration limit holds in the body frame of a unicycle, in the world frame
                // of a holonomic base (its body turns under its velocity).
                let velocity = |b: &RobotBody| if holonomic { b.world_velocity() } else { b.body_velocity };
                let before = velocity(&b);
                b.step(&VelocityCmd { vx_mps: vx, vy_mps: vy, omega_rad_s: w }, 0.1);
                prop_assert!(b.body_velocity.norm() <= b.limits.max_speed_mps + 1e-9);
                prop_assert!(holonomic || b.body_velocity.x >= -1e-12);
                prop_assert!(b.omega_rad_s.abs() <= 2.0 + 1e-9);
                prop_assert!((velocity(&b) - before).norm() <= 0.1 + 1e-12);
            }
        }
    }
}
