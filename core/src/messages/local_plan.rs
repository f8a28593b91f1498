//! [`LocalPlan`]: the social planner's timed path for the next few seconds.

use super::check::{all_finite, within_capacity};
use super::{CapacityError, CheckMessage, MessageFault, MAX_PLAN_POINTS};
use crate::geometry::Vec2;

/// One timed waypoint of a local plan.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanPoint {
    /// Time after the plan's `time_s` at which the robot should be here, s.
    pub t_s: f64,
    /// Position in the world frame, m.
    pub position: Vec2,
    /// Desired heading, rad.
    pub heading_rad: f64,
    /// Standard deviation of the position, m: how far a tracker may deviate.
    pub sigma_m: f64,
}

/// A timed sequence of waypoints starting at `time_s`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct LocalPlan {
    /// Time the plan starts from, seconds since the episode start.
    pub time_s: f64,
    /// Number of valid waypoints.
    pub count: u32,
    /// Explicit padding.
    pub _reserved: u32,
    /// The waypoints; only the first `count` are meaningful.
    pub points: [PlanPoint; MAX_PLAN_POINTS],
}

impl Default for LocalPlan {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl LocalPlan {
    /// A plan with no waypoints.
    pub const EMPTY: LocalPlan = LocalPlan {
        time_s: 0.0,
        count: 0,
        _reserved: 0,
        points: [PlanPoint { t_s: 0.0, position: Vec2::ZERO, heading_rad: 0.0, sigma_m: 0.0 };
            MAX_PLAN_POINTS],
    };

    /// Removes every waypoint.
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Appends a waypoint, or fails when [`MAX_PLAN_POINTS`] are held.
    pub fn push(&mut self, p: PlanPoint) -> Result<(), CapacityError> {
        let n = self.count as usize;
        if n >= MAX_PLAN_POINTS {
            return Err(CapacityError { message: "LocalPlan", capacity: MAX_PLAN_POINTS });
        }
        self.points[n] = p;
        self.count += 1;
        Ok(())
    }

    /// The valid waypoints.
    pub fn as_slice(&self) -> &[PlanPoint] {
        &self.points[..(self.count as usize).min(MAX_PLAN_POINTS)]
    }

    /// The last waypoint, if any.
    pub fn last(&self) -> Option<&PlanPoint> {
        self.as_slice().last()
    }
}

impl CheckMessage for LocalPlan {
    fn check(&self) -> Result<(), MessageFault> {
        within_capacity("plan.count", self.count, MAX_PLAN_POINTS)?;
        all_finite("plan.time_s", &[self.time_s])?;
        for p in self.as_slice() {
            all_finite("plan.points", &[p.position.x, p.position.y, p.t_s, p.heading_rad])?;
            all_finite("plan.sigma_m", &[p.sigma_m])?;
        }
        Ok(())
    }
}
