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
    /// `(body, ω)` that drives at most `reach_m`, before it is rolled out.
    ///
    /// The roll-out's steps compose to the arc of the whole `sim_time`, so its end is that
    /// arc's end taken in one step, to rounding (micrometres to spare, far more than the steps'
    /// rounding). The plan deviation there, less those micrometres and the σ of each segment
    /// that could be the nearest, bounds the deviation at the roll-out's end from below; the
    /// forward point likewise. A trajectory that could stop early at the navigation goal ends
    /// elsewhere: 0 (no bound) for it.
    pub fn path_lower_bound_m(&self, body: Vec2, w: f64, reach_m: f64) -> f64 {
        let p = self.p;
        let slack_m = self.arc_slack_m(reach_m);
        if self.may_stop_at_goal(reach_m) {
            return 0.0;
        }
        let end = BodyStep::new(body, w, p.sim_time).apply(self.start);
        let at_end = plan_deviation_at_least(self.start.position, self.plan, end.position, slack_m);
        if self.near_local_goal() {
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

    /// Whether a roll-out driving at most `reach_m` could reach the navigation goal and stop
    /// there early (then it does not end where its arc does).
    fn may_stop_at_goal(&self, reach_m: f64) -> bool {
        self.start.position.distance(self.goal)
            <= self.p.xy_goal_tolerance + reach_m + self.arc_slack_m(reach_m)
    }

    /// A lower bound of the worst intrusion along the roll-out of `(body, ω)`, before it is
    /// rolled out: the intrusion at a few of its times (`probe_steps`), with the robot where the
    /// arc taken in one step puts it and its gaps widened by the micrometres that may differ
    /// from the roll-out. The worst intrusion is at least each of them. 0 for a trajectory that
    /// may stop early at the goal.
    pub(crate) fn intrusion_lower_bound(
        &self,
        people: &PeopleSamples,
        grid: Grid,
        step: (Vec2, f64, f64),
        reach_m: f64,
        probe_steps: &[usize],
    ) -> f64 {
        let (body, w, dt) = step;
        if self.may_stop_at_goal(reach_m) {
            return 0.0;
        }
        let slack_m = self.arc_slack_m(reach_m);
        let mut bound = 0.0f64;
        for &k in probe_steps {
            let q = BodyStep::new(body, w, k as f64 * dt).apply(self.start).position;
            let at = people.at(grid, k);
            bound = bound.max(self.pedestrian_costs(q, slack_m, at.discount, at.people.iter().copied()).0);
        }
        bound
    }

    /// The probes' intrusion bound of `(vx, vy, ω)` as `score` takes it, for the tests that
    /// hold it below the intrusion scored in full.
    #[cfg(test)]
    pub(crate) fn probed_intrusion(&self, people: &mut PeopleSamples, vx: f64, vy: f64, w: f64) -> f64 {
        let speed = socnav_core::geometry::hypot(vx, vy);
        let steps = self.steps(speed, w);
        let dt = self.p.sim_time / steps as f64;
        let grid = people.grid(self.p, self.forecast, self.relevant, self.radius_m, steps);
        let probes = [steps.div_ceil(2), steps];
        self.intrusion_lower_bound(people, grid, (Vec2::new(vx, vy), w, dt), speed * self.p.sim_time, &probes)
    }
}
