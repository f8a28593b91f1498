//! The agent's action: its bounds from the scenario's base, and what it becomes.
//!
//! - As the base or the kinematic planner ([`AgentRole::Base`], [`AgentRole::Kinematic`]) the
//!   action is the velocity command, in the robot's frame: `(v_mps, omega_rad_s)` for a
//!   unicycle, `(vx_mps, vy_mps)` for a holonomic base (which then does not turn, as
//!   CrowdNav's holonomic robot).
//! - As the social planner ([`AgentRole::Social`]) it is a sub-goal `(dx_m, dy_m)` in the
//!   robot's frame, within the distance the base covers in [`PLAN_HORIZON_S`]; it becomes a
//!   straight plan reaching it at the horizon, which the pipeline's kinematic planner tracks.
//!
//! Actions outside the bounds are clipped to them (as gymnasium's `ClipAction` would); a
//! non-finite value is refused.

use socnav_core::{Kinematics, LocalPlan, PlanPoint, RobotState, Vec2, VelocityCmd};
use socnav_sim::scenario::RobotSpec;

use crate::error::GymError;
use crate::spec::AgentRole;

/// How far ahead an agent's plan reaches, s.
pub const PLAN_HORIZON_S: f64 = 3.0;
/// Time between an agent plan's waypoints, s (the `goal` social planner's default).
pub const PLAN_DT_S: f64 = 0.25;
/// How far a tracker may deviate from an agent's plan, m (the `goal` planner's default).
pub const PLAN_SIGMA_M: f64 = 0.5;

/// A box of actions.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionSpace {
    /// Lower bounds.
    pub low: [f64; 2],
    /// Upper bounds.
    pub high: [f64; 2],
    /// What each component is, with its unit.
    pub names: [&'static str; 2],
}

impl ActionSpace {
    /// The action box of an agent in `role` on the base `robot`.
    pub fn of(role: AgentRole, robot: &RobotSpec) -> Self {
        let v = robot.max_speed_mps;
        match (role, robot.kinematics) {
            (AgentRole::Social, _) => {
                let reach = v * PLAN_HORIZON_S;
                Self { low: [-reach; 2], high: [reach; 2], names: ["subgoal_dx_m", "subgoal_dy_m"] }
            }
            (_, Kinematics::Unicycle) => Self {
                low: [-robot.max_reverse_mps, -robot.max_omega_rad_s],
                high: [v, robot.max_omega_rad_s],
                names: ["v_mps", "omega_rad_s"],
            },
            (_, Kinematics::Holonomic) => Self { low: [-v; 2], high: [v; 2], names: ["vx_mps", "vy_mps"] },
        }
    }

    /// `action` checked (two finite values) and clipped into the box.
    pub fn clip(&self, action: &[f64]) -> Result<[f64; 2], GymError> {
        let [a, b] = action else {
            return Err(GymError::Action(format!(
                "must have 2 values ({}, {}), got {}",
                self.names[0],
                self.names[1],
                action.len()
            )));
        };
        for (name, x) in self.names.iter().zip([a, b]) {
            if !x.is_finite() {
                return Err(GymError::Action(format!("{name} must be finite, got {x}")));
            }
        }
        Ok([a.clamp(self.low[0], self.high[0]), b.clamp(self.low[1], self.high[1])])
    }
}

/// A clipped velocity action as the base's command.
pub fn velocity_command(kinematics: Kinematics, action: [f64; 2]) -> VelocityCmd {
    match kinematics {
        Kinematics::Unicycle => VelocityCmd::unicycle(action[0], action[1]),
        Kinematics::Holonomic => VelocityCmd { vx_mps: action[0], vy_mps: action[1], omega_rad_s: 0.0 },
    }
}

/// A clipped sub-goal as a straight, timed plan from the robot to it, reached at
/// [`PLAN_HORIZON_S`].
pub fn subgoal_plan(robot: &RobotState, subgoal: [f64; 2], out: &mut LocalPlan) {
    out.clear();
    out.time_s = robot.time_s;
    let offset = Vec2::new(subgoal[0], subgoal[1]).rotated(robot.pose.theta_rad);
    let heading_rad = if offset.norm() > 1e-9 { offset.angle() } else { robot.pose.theta_rad };
    let points = (PLAN_HORIZON_S / PLAN_DT_S).round() as usize;
    for k in 1..=points {
        let t_s = k as f64 * PLAN_DT_S;
        let position = robot.pose.position + offset * (t_s / PLAN_HORIZON_S);
        // `points` is 12, well within the plan's capacity.
        let _ = out.push(PlanPoint { t_s, position, heading_rad, sigma_m: PLAN_SIGMA_M });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::Pose2;

    fn robot(kinematics: &str) -> RobotSpec {
        let text = format!(
            "[scenario]\nname = \"t\"\nduration_s = 5.0\ndt_s = 0.1\n\n[robot]\nstart = [0.0, 0.0]\ngoal = [5.0, 0.0]\n\
             kinematics = \"{kinematics}\"\nmax_speed_mps = 1.2\nmax_omega_rad_s = 2.0\n\n[pedestrians]\nmodel = \"sfm\"\n"
        );
        socnav_sim::Scenario::parse(std::path::Path::new("t.toml"), &text).unwrap().robot
    }

    #[test]
    fn bounds_follow_the_base_and_the_role() {
        let u = ActionSpace::of(AgentRole::Base, &robot("unicycle"));
        assert_eq!((u.low, u.high), ([0.0, -2.0], [1.2, 2.0]));
        let h = ActionSpace::of(AgentRole::Kinematic, &robot("holonomic"));
        assert_eq!((h.low, h.high, h.names[1]), ([-1.2, -1.2], [1.2, 1.2], "vy_mps"));
        let s = ActionSpace::of(AgentRole::Social, &robot("unicycle"));
        assert!((s.high[0] - 3.6).abs() < 1e-12);
    }

    #[test]
    fn actions_are_clipped_and_bad_ones_refused() {
        let u = ActionSpace::of(AgentRole::Base, &robot("unicycle"));
        assert_eq!(u.clip(&[5.0, -9.0]).unwrap(), [1.2, -2.0]);
        assert!(u.clip(&[f64::NAN, 0.0]).unwrap_err().to_string().contains("v_mps must be finite"));
        assert!(u.clip(&[1.0]).unwrap_err().to_string().contains("2 values"));
        let cmd = velocity_command(Kinematics::Holonomic, [0.3, -0.4]);
        assert_eq!((cmd.vx_mps, cmd.vy_mps, cmd.omega_rad_s), (0.3, -0.4, 0.0));
    }

    #[test]
    fn a_subgoal_becomes_a_straight_plan_in_the_world_frame() {
        let state = RobotState {
            pose: Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2),
            time_s: 4.0,
            ..RobotState::default()
        };
        let mut plan = LocalPlan::EMPTY;
        subgoal_plan(&state, [2.0, 0.0], &mut plan);
        assert_eq!(plan.count, 12);
        let last = plan.last().unwrap();
        // 2 m ahead of a robot facing +y is (1, 4).
        assert!((last.position - Vec2::new(1.0, 4.0)).norm() < 1e-12, "{:?}", last.position);
        assert!((last.t_s - 3.0).abs() < 1e-12 && plan.time_s == 4.0);
        assert!((plan.points[5].position - Vec2::new(1.0, 3.0)).norm() < 1e-12);
    }
}
