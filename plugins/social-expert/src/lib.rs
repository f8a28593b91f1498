//! `expert` social planner: a slow, privileged planner that reaches the goal with clear, early
//! and legible maneuvers — the demonstrator the learned planner is trained on, and the upper
//! bound it is measured against.
//!
//! It sees what a real robot cannot: through [`socnav_core::privileged`] it copies the
//! simulated world each tick and rolls every candidate plan forward in the copy, people
//! reacting to the robot as they would. A candidate is a lateral offset from the route to the
//! goal (A* around walls on the local image, [`route`]) eased in and out, and a cruise speed
//! (waiting included). The roll-out ([`rollout`]) drives the copy's robot along it within the
//! base's limits and sums the cost terms of [`cost`]: route still to go, collisions, Hall's
//! intimate and personal space, time to collision (a conflict resolved early costs less),
//! wall clearance, the passing side (keep right), distance from last tick's plan
//! (consistency), and the offset itself, plus how much the robot makes people walk differently
//! than they would without it (a counterfactual roll-out with the robot hidden). The cheapest
//! candidate's timed reference is the plan; `plan-tracker` ([`tracker`]) executes it with the
//! roll-outs' own [`tracking`] law, so what the expert predicted is what the base does.
//!
//! Without privileged access (a stage process, a plugin library, a robot) every tick fails
//! with [`planner::NEEDS_SIMULATION`].
#![warn(missing_docs)]

pub mod cost;
pub mod params;
pub mod planner;
pub mod rollout;
pub mod route;
pub mod tracker;
pub mod tracking;

pub use params::ExpertParams;
pub use planner::ExpertPlanner;

use socnav_core::kind;
use socnav_core::{PluginInfo, Registry};

/// Registers `expert` (social) and `plan-tracker` (kinematic).
pub fn register(r: &mut Registry) {
    r.add::<kind::Kinematic>(
        PluginInfo::new::<tracker::TrackerParams>(
            "plan-tracker",
            "follows a timed plan with the expert's tracking law (no checks of its own: use it behind `expert`)",
        )
        .without_scan(),
        |cfg| Ok(Box::new(tracker::PlanTracker::from_config(cfg)?)),
    );
    r.add::<kind::Social>(
        PluginInfo::new::<ExpertParams>(
            "expert",
            "privileged expert: candidate plans rolled forward in a copy of the simulated world (simulation only)",
        ),
        |cfg| Ok(Box::new(ExpertPlanner::from_config(cfg)?)),
    );
}
