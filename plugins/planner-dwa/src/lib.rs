//! `dwa` kinematic planner: the Dynamic Window Approach (Fox, Burgard & Thrun 1997) in the
//! form of ROS `dwa_local_planner`, extended to forecast pedestrians.
//!
//! Each tick it samples velocities reachable within one control period (the dynamic window),
//! forward-simulates each for `sim_time` seconds and scores the trajectory:
//!
//! `cost = path_distance_bias · max(0, d_path − σ_plan)`
//! `     + goal_distance_bias · d_goal(forward point)`
//! `     + occdist_scale · max static-obstacle cost along the trajectory`
//! `     + peddist_scale · mean pedestrian cost along the trajectory (at matching future times)`
//! `     + speed_bias · (1 − v / max_vel_x) + twirling_scale · |ω|`
//!
//! Obstacle and pedestrian costs follow the ROS costmap inflation curve: 254 inside an
//! obstacle, 253 within the robot's radius, `252·exp(−cost_scaling_factor·(d − r))` out to
//! `inflation_radius`. Pedestrians are inflated the same way around their forecast position
//! at each simulated time (radius + `ped_margin_m` + `ped_sigma_scale`·σ), the curve growing
//! further into predicted overlap, discounted by `exp(−t/ped_time_constant_s)`. A trajectory
//! touching a static obstacle is inadmissible; pedestrians only cost (people move, a plan is
//! never infeasible because of them). When nothing is
//! admissible the robot stops and turns in place towards the plan (a circular base can always
//! turn) until a trajectory is admissible again.
#![warn(missing_docs)]

mod distance_field;
mod params;
mod planner;
mod scoring;

pub use distance_field::DistanceField;
pub use params::DwaParams;
pub use planner::DwaPlanner;

use socnav_core::{PluginInfo, Registry};

/// Registers `dwa`.
pub fn register(r: &mut Registry) {
    r.add_kinematic(
        PluginInfo::new::<DwaParams>("dwa", "Dynamic Window Approach (ROS dwa_local_planner) with forecast pedestrians"),
        |cfg| Ok(Box::new(DwaPlanner::from_config(cfg)?)),
    );
}
