//! `dwa` kinematic planner: the Dynamic Window Approach (Fox, Burgard & Thrun 1997) in the
//! form of ROS `dwa_local_planner`, extended to forecast pedestrians.
//!
//! Each tick it samples velocities reachable within one control period (the dynamic window),
//! forward-simulates each for `sim_time` seconds and scores the trajectory:
//!
//! `cost = path_distance_bias · max(0, d_path − σ_plan)` (of the end and the forward point)
//! `     + goal_distance_bias · closest approach to the local goal`
//! `     + occdist_scale · max static-obstacle cost along the trajectory`
//! `     + peddist_scale · worst predicted intrusion into a pedestrian's space`
//! `     + ped_comfort_scale · mean pedestrian comfort cost`
//! `     + speed_bias · (1 − v / max_vel_x) + twirling_scale · |ω|`
//!
//! Obstacle and pedestrian costs follow the ROS costmap inflation curve: 254 inside an
//! obstacle, 253 within the robot's radius, `252·exp(−cost_scaling_factor·(d − r))` out to
//! `inflation_radius`. A trajectory touching a static obstacle is inadmissible. Pedestrians
//! are checked at each simulated time against their forecast position: an *intrusion* is a
//! gap below radius + `ped_margin_m` + `ped_sigma_scale`·σ; its cost (253, growing with
//! depth) is discounted by `exp(−t/ped_time_constant_s)` and the worst one counts. Outside
//! that space a mild inflation-curve *comfort* cost applies. People move, so they only cost:
//! a plan is never inadmissible because of them. Trajectories end where they reach the goal
//! (the robot stops there). When nothing is
//! admissible the robot stops and turns in place towards the plan (a circular base can always
//! turn) until a trajectory is admissible again.
#![warn(missing_docs)]

mod bounds;
mod braking;
mod choice;
mod cost_curves;
mod params;
mod people;
mod plan_deviation;
mod planner;
mod scene_bounds;
mod scoring;
mod sight;

pub use params::DwaParams;
pub use planner::DwaPlanner;

use socnav_core::kind;
use socnav_core::{PluginInfo, Registry};

/// Registers `dwa`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Kinematic>(
        PluginInfo::new::<DwaParams>(
            "dwa",
            "Dynamic Window Approach (ROS dwa_local_planner) with forecast pedestrians",
        )
        .without_scan(),
        |cfg| Ok(Box::new(DwaPlanner::from_config(cfg)?)),
    );
}
