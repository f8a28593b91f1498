//! `cnn-cnp` social planner: a Conditional Neural Process conditioned on a CNN encoding of the
//! surroundings, learned from demonstrations (`socnav demos`, `training/`), run with ONNX
//! Runtime.
//!
//! Each tick it renders the robot's view ([`image`]: static obstacles, people now, their
//! forecasts fading with time), takes a goal `lookahead_m` along the route to the robot's goal
//! (around static obstacles, as the `goal` planner routes), conditions the CNP on the robot's
//! position (t = 0) and that goal, queries `plan_points` instants over the model's horizon
//! (4.8 s) and writes them as the `LocalPlan` — in the world frame, with σ. DWA and TEB track
//! it; a larger σ lets them deviate further. Model contract: `socnav-cnp/1`
//! (`models/cnp/README.md`).
#![warn(missing_docs)]

pub mod image;
mod planner;
pub mod view;

pub use planner::{CnpParams, CnpPlanner, CNP_CONTRACT};
pub use view::CnpView;

use socnav_core::kind;
use socnav_core::{PluginInfo, Registry};

/// Registers `cnn-cnp`.
pub fn register(r: &mut Registry) {
    r.add::<kind::Social>(
        PluginInfo::new::<CnpParams>(
            "cnn-cnp",
            "CNN-conditioned CNP learned from demonstrations (ONNX); plans towards a local goal around people and their forecasts",
        ),
        |cfg| Ok(Box::new(CnpPlanner::from_config(cfg)?)),
    );
}
