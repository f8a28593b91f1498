//! The bounds of a sample's terms that need the scene: the path term's from the end of the
//! arc the sample follows, and the worst intrusion's from a few of its times (`Scene::score`
//! rules samples out by them before their roll-out; `choice::tests` hold them below the terms).

use socnav_core::geometry::BodyStep;
use socnav_core::Vec2;

use crate::people::{Grid, PeopleSamples};
use crate::plan_deviation::plan_deviation_at_least;
use crate::scoring::Scene;

impl Scene<'_> {
    /// A lower bound of the path term's distance (`Score::path_m`) of the trajectory
    /// `(body, ω)`, before it is rolled out, for a trajectory that ends where its arc does
    /// ([`Self::ends_on_arc`]); `near_local_goal`: whether the path term reads the end alone.
    ///
    /// The roll-out's steps compose to the arc of the whole `sim_time`, so its end is that
    /// arc's end taken in one step, to rounding (`slack_m`, micrometres). The plan deviation
    /// there, less those micrometres and the σ of each segment that could be the nearest,
    /// bounds the deviation at the roll-out's end from below; the forward point likewise.
    pub fn path_lower_bound_m(&self, body: Vec2, w: f64, near_local_goal: bool, slack_m: f64) -> f64 {
        let p = self.p;
        let end = BodyStep::new(body, w, p.sim_time).apply(self.start);
        let at_end = plan_deviation_at_least(self.start.position, self.plan, end.position, slack_m);
        if near_local_goal {
            at_end
        } else {
            let forward = end.position + end.heading() * p.forward_point_distance;
            at_end.max(plan_deviation_at_least(self.start.position, self.plan, forward, slack_m))
        }
    }

    /// How far, m, a roll-out driving at most `reach_m` may be from the same arc taken in one
    /// step: micrometres, far more than the steps' rounding.
    pub(crate) fn arc_slack_m(&self, reach_m: f64) -> f64 {
        1e-6 * (1.0 + reach_m + self.start.position.x.abs().max(self.start.position.y.abs()))
    }

    /// Whether a roll-out driving at most `reach_m` ends where its arc does: it cannot reach
    /// the navigation goal and stop there early (`slack_m`: [`Self::arc_slack_m`]).
    pub(crate) fn ends_on_arc(&self, reach_m: f64, slack_m: f64) -> bool {
        self.start.position.distance(self.goal) > self.p.xy_goal_tolerance + reach_m + slack_m
    }

    /// A lower bound of the worst intrusion along the roll-out of `(body, ω)` on `grid`'s
    /// times, before it is rolled out, for a trajectory that ends where its arc does: the
    /// intrusion half way and at the end, where people coming closer meet it, with the robot
    /// where the arc taken in one step puts it and each gap widened by `slack_m`. The worst
    /// intrusion is at least each of them.
    pub(crate) fn intrusion_lower_bound(
        &self,
        people: &PeopleSamples,
        grid: Grid,
        body: Vec2,
        w: f64,
        slack_m: f64,
    ) -> f64 {
        let dt = self.p.sim_time / grid.steps as f64;
        let mut bound = 0.0f64;
        for k in [grid.steps.div_ceil(2), grid.steps] {
            let q = BodyStep::new(body, w, k as f64 * dt).apply(self.start).position;
            let at = people.at(grid, k);
            bound = bound.max(self.pedestrian_costs(q, slack_m, at.discount, at.people.iter().copied()).0);
        }
        bound
    }
}
