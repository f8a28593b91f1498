//! TEB parameters; names and defaults follow ROS `teb_local_planner`.

use serde::{Deserialize, Serialize};
use socnav_core::{BaseLimits, ConfigError, StageConfig, StageError};

/// Parameters of [`TebPlanner`](crate::TebPlanner).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TebParams {
    /// Reference time between consecutive poses, s.
    pub dt_ref: f64,
    /// Band resizing hysteresis around `dt_ref`, s.
    pub dt_hysteresis: f64,
    /// Largest forward speed, m/s; by default (`inf`) the base's (`RobotState::limits`), which
    /// a value here may only narrow.
    pub max_vel_x: f64,
    /// Largest reverse speed (within the base's), m/s.
    pub max_vel_x_backwards: f64,
    /// Largest turn rate, rad/s; by default the base's.
    pub max_vel_theta: f64,
    /// Forward acceleration limit, m/s²; by default the base's.
    pub acc_lim_x: f64,
    /// Angular acceleration limit, rad/s²; by default the base's.
    pub acc_lim_theta: f64,
    /// Clearance kept from static obstacles (beyond the robot's radius), m.
    pub min_obstacle_dist: f64,
    /// Clearance kept from pedestrians (beyond both radii), m.
    pub dynamic_obstacle_dist: f64,
    /// Weight of the non-holonomic kinematics.
    pub weight_kinematics_nh: f64,
    /// Weight of driving forwards.
    pub weight_kinematics_forward_drive: f64,
    /// Weight of the speed limit.
    pub weight_max_vel_x: f64,
    /// Weight of the turn-rate limit.
    pub weight_max_vel_theta: f64,
    /// Weight of the acceleration limit.
    pub weight_acc_lim_x: f64,
    /// Weight of the angular acceleration limit.
    pub weight_acc_lim_theta: f64,
    /// Weight of time optimality.
    pub weight_optimaltime: f64,
    /// Weight of static obstacle clearance.
    pub weight_obstacle: f64,
    /// Weight of pedestrian clearance (at the band's time).
    pub weight_dynamic_obstacle: f64,
    /// Weight of following the local plan (via-points).
    pub weight_viapoint: f64,
    /// Solver iterations per outer iteration.
    pub no_inner_iterations: usize,
    /// Outer iterations (band resizing between them).
    pub no_outer_iterations: usize,
    /// Smallest and largest number of poses.
    pub min_samples: usize,
    /// Largest number of poses.
    pub max_samples: usize,
    /// Plan the band to at most this far along the local plan, m.
    pub max_global_plan_lookahead_dist: f64,
    /// Also optimise bands passing left and right of the nearest person or obstacle.
    pub enable_homotopy_class_planning: bool,
    /// Last cycle's band competes with its cost multiplied by this (< 1 favours keeping the
    /// homotopy class).
    pub selection_cost_hysteresis: f64,
    /// Within this distance of the goal the robot stops, m.
    pub xy_goal_tolerance: f64,
    /// The chosen band's first this-many seconds must be free of collisions with obstacles and
    /// forecast people (teb's `feasibility_check_no_poses`, in time), s.
    pub feasibility_check_lookahead_s: f64,
    /// In that check, a person's disc grows by this many σ of their forecast (0: the mean
    /// forecast only, as teb).
    pub feasibility_check_sigma_scale: f64,
    /// How the optimiser differentiates its terms: `"central_differences"` (the default) or
    /// `"analytic"` (teb_local_planner's edges' Jacobians: a cycle about a quarter cheaper at
    /// 20 people, and on the tuning seeds no better on the Francis suite; README, "Measured").
    pub derivatives: Derivatives,
    /// Each segment's start time against people's forecasts fixed when an outer iteration
    /// builds its terms, as teb_local_planner's dynamic obstacle edges take each pose's time
    /// when the graph is built, instead of moving with every interval before it inside the
    /// iteration. A pedestrian term then reads only its own segment, and the normal equations
    /// are banded by the intervals themselves. Off by default: with analytic derivatives, on
    /// the Francis suite's tuning seeds it collided more (README, "Measured").
    pub fix_pedestrian_times: bool,
    /// What the optimiser steps in for the band's times: `"intervals"` (each segment's ΔT,
    /// teb's vertices; the default) or `"cumulative"` (the time at each pose: the same cost,
    /// but Levenberg–Marquardt's damping falls on the times instead of the intervals, and so
    /// do its steps; on the Francis suite fewer successes; README, "Measured"). Either way the
    /// system is solved by the cumulative times, in which it is banded; by the intervals with
    /// their own damping carried over.
    pub time_variables: TimeVariables,
}

/// The optimiser's time variables (`time_variables`).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TimeVariables {
    /// Each segment's interval ΔT_k.
    #[default]
    Intervals,
    /// The time at each pose, T_k = ΔT_0 + … + ΔT_{k−1}.
    Cumulative,
}

/// How the TEB optimiser gets each term's derivatives.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Derivatives {
    /// Central differences of each term over its variables (relative step 1e-5): two
    /// evaluations per variable. Every TEB figure in the README was measured with them.
    #[default]
    CentralDifferences,
    /// Each term's analytic Jacobian, checked against central differences by the tests.
    Analytic,
}

impl Default for TebParams {
    fn default() -> Self {
        Self {
            dt_ref: 0.3,
            dt_hysteresis: 0.1,
            max_vel_x: f64::INFINITY,
            max_vel_x_backwards: 0.2,
            max_vel_theta: f64::INFINITY,
            acc_lim_x: f64::INFINITY,
            acc_lim_theta: f64::INFINITY,
            min_obstacle_dist: 0.5,
            dynamic_obstacle_dist: 0.6,
            weight_kinematics_nh: 1000.0,
            weight_kinematics_forward_drive: 1.0,
            weight_max_vel_x: 2.0,
            weight_max_vel_theta: 1.0,
            weight_acc_lim_x: 1.0,
            weight_acc_lim_theta: 1.0,
            weight_optimaltime: 1.0,
            weight_obstacle: 50.0,
            weight_dynamic_obstacle: 50.0,
            weight_viapoint: 1.0,
            no_inner_iterations: 5,
            no_outer_iterations: 4,
            min_samples: 3,
            max_samples: 40,
            max_global_plan_lookahead_dist: 3.0,
            enable_homotopy_class_planning: true,
            selection_cost_hysteresis: 0.7,
            xy_goal_tolerance: 0.2,
            feasibility_check_lookahead_s: 1.5,
            feasibility_check_sigma_scale: 0.0,
            derivatives: Derivatives::CentralDifferences,
            fix_pedestrian_times: false,
            time_variables: TimeVariables::Intervals,
        }
    }
}

impl TebParams {
    /// Parses and validates the stage table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: TebParams = cfg.parse()?;
        cfg.require_limits(&p.base_limits())?;
        cfg.require_positive(&[
            ("dt_ref", p.dt_ref),
            ("max_global_plan_lookahead_dist", p.max_global_plan_lookahead_dist),
        ])?;
        cfg.require_non_negative(&[
            ("dt_hysteresis", p.dt_hysteresis),
            ("max_vel_x_backwards", p.max_vel_x_backwards),
            ("min_obstacle_dist", p.min_obstacle_dist),
            ("dynamic_obstacle_dist", p.dynamic_obstacle_dist),
            ("weight_kinematics_nh", p.weight_kinematics_nh),
            ("weight_kinematics_forward_drive", p.weight_kinematics_forward_drive),
            ("weight_max_vel_x", p.weight_max_vel_x),
            ("weight_max_vel_theta", p.weight_max_vel_theta),
            ("weight_acc_lim_x", p.weight_acc_lim_x),
            ("weight_acc_lim_theta", p.weight_acc_lim_theta),
            ("weight_optimaltime", p.weight_optimaltime),
            ("weight_obstacle", p.weight_obstacle),
            ("weight_dynamic_obstacle", p.weight_dynamic_obstacle),
            ("weight_viapoint", p.weight_viapoint),
            ("xy_goal_tolerance", p.xy_goal_tolerance),
            ("selection_cost_hysteresis", p.selection_cost_hysteresis),
            ("feasibility_check_lookahead_s", p.feasibility_check_lookahead_s),
            ("feasibility_check_sigma_scale", p.feasibility_check_sigma_scale),
        ])?;
        if p.dt_hysteresis >= p.dt_ref {
            return Err(cfg.invalid("dt_hysteresis", "must be smaller than dt_ref"));
        }
        if p.min_samples < 3 || p.max_samples < p.min_samples || p.max_samples > 200 {
            return Err(cfg.invalid("max_samples", "need 3 ≤ min_samples ≤ max_samples ≤ 200"));
        }
        for (key, n) in
            [("no_inner_iterations", p.no_inner_iterations), ("no_outer_iterations", p.no_outer_iterations)]
        {
            if n == 0 || n > MAX_ITERATIONS {
                return Err(cfg.invalid(key, format!("must be in 1..={MAX_ITERATIONS}, got {n}")));
            }
        }
        Ok(p)
    }

    /// The limits a base states, by key (`+∞`: the base's).
    fn base_limits(&self) -> [(&'static str, f64); 4] {
        [
            ("max_vel_x", self.max_vel_x),
            ("max_vel_theta", self.max_vel_theta),
            ("acc_lim_x", self.acc_lim_x),
            ("acc_lim_theta", self.acc_lim_theta),
        ]
    }

    /// These parameters within what the base can do (`RobotState::limits`): every limit
    /// narrowed to the base's; an error when one is left to a base that states none.
    pub fn within(&self, base: &BaseLimits) -> Result<TebParams, StageError> {
        let mut p = self.clone();
        p.max_vel_x = p.max_vel_x.min(base.max_speed_mps);
        p.max_vel_x_backwards = p.max_vel_x_backwards.min(base.max_reverse_mps);
        p.max_vel_theta = p.max_vel_theta.min(base.max_omega_rad_s);
        p.acc_lim_x = p.acc_lim_x.min(base.max_accel_mps2);
        p.acc_lim_theta = p.acc_lim_theta.min(base.max_alpha_rad_s2);
        BaseLimits::require_stated(&p.base_limits())?;
        Ok(p)
    }
}

/// Most inner (Gauss-Newton) or outer (band resizing) iterations per cycle: each costs a
/// factorisation, and teb_local_planner's defaults are 5 and 4.
pub const MAX_ITERATIONS: usize = 100;
