//! `teb` kinematic planner: the Timed Elastic Band (Rösmann et al. 2012, 2017), the ROS planner
//! of choice where people move.
//!
//! The band — poses and the time intervals between them, from the robot to the end of the
//! local plan — is optimised as weighted least squares (see [`optimizer`]): follow the plan,
//! keep `min_obstacle_dist` from static obstacles and `dynamic_obstacle_dist` from every
//! forecast pedestrian *at the band's own time*, respect speed and acceleration limits and the
//! non-holonomic kinematics, and be fast. Levenberg–Marquardt solves it by a banded Cholesky
//! in the order that makes the normal equations banded (see `normal_solver`); the band is
//! resized between outer iterations by `dt_ref` / `dt_hysteresis`.
//! Several candidates are optimised each cycle (see `candidates`): the straight band, the same
//! band timed to yield, bands bent left and right of the nearest person or obstacle, and last
//! cycle's band (warm start, favoured by `selection_cost_hysteresis`). The cheapest whose first
//! `feasibility_check_lookahead_s` is free of collisions wins; when none is, short escape bands
//! get the robot out of the way. The command comes from the winner's first segment. Parameter
//! names and defaults follow `teb_local_planner`.
#![warn(missing_docs)]

pub mod band;
mod candidates;
mod escape;
mod feasibility;
mod normal_solver;
pub mod optimizer;
pub mod params;
mod planner;
mod variables;

pub use params::TebParams;
pub use planner::TebPlanner;

use socnav_core::kind;
use socnav_core::{PluginInfo, Registry};

/// Registers `teb`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Kinematic>(
        PluginInfo::new::<TebParams>(
            "teb",
            "Timed Elastic Band (teb_local_planner) with forecast pedestrians, banded LM",
        )
        .without_scan(),
        |cfg| Ok(Box::new(TebPlanner::from_config(cfg)?)),
    );
}

#[cfg(test)]
mod tests;
