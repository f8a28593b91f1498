//! The bounds of a sample's terms that need the scene: the path term's from the end of the
//! arc the sample follows, and the worst intrusion's from a few of its times (`Scene::score`
//! rules samples out by them before their roll-out; `choice::tests` hold them below the terms).

use socnav_core::geometry::BodyStep;
use socnav_core::{Pose2, Vec2};

use crate::bounds::arc_distance_lower_bound_m;
use crate::braking::{braking_times, BrakingPath};
use crate::people::{Grid, IntrusionAt, PeopleSamples};
use crate::plan_deviation::plan_deviation_at_least;
use crate::scoring::Scene;

impl Scene<'_> {
    /// A lower bound of the path term's distance (`Score::path_m`) of a trajectory, before it
    /// is rolled out, for a trajectory that ends where its arc does ([`Self::ends_on_arc`]);
    /// `end`: that arc's end, the arc of the whole `sim_time` taken in one step;
    /// `near_local_goal`: whether the path term reads the end alone.
    ///
    /// The roll-out's steps compose to the arc of the whole `sim_time`, so its end is that
    /// arc's end taken in one step, to rounding (`slack_m`, micrometres). The plan deviation
    /// there, less those micrometres and the σ of each segment that could be the nearest,
    /// bounds the deviation at the roll-out's end from below; the forward point likewise.
    pub fn path_lower_bound_m(&self, end: Pose2, near_local_goal: bool, slack_m: f64) -> f64 {
        let p = self.p;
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

    /// Whether the roll-out of `(vx, vy, ω)`, driving at most `reach_m`, ends where its arc
    /// does: it cannot reach the navigation goal and stop there early (`slack_m`:
    /// [`Self::arc_slack_m`]). Either the goal is beyond its reach, or, near the goal, the
    /// arc itself (without lateral speed) passes farther from it than the goal's tolerance.
    pub(crate) fn ends_on_arc(&self, (vx, vy, w): (f64, f64, f64), reach_m: f64, slack_m: f64) -> bool {
        let tolerance_m = self.p.xy_goal_tolerance;
        self.start.position.distance(self.goal) > tolerance_m + reach_m + slack_m
            || (vy == 0.0
                && arc_distance_lower_bound_m(self.start, vx, w, self.p.sim_time, self.goal, slack_m)
                    > tolerance_m)
    }

    /// A lower bound of the worst intrusion along the roll-out of `(body, ω)` on `grid`'s
    /// times, before it is rolled out, for a trajectory that ends where its arc does (at
    /// `end`, as [`Self::path_lower_bound_m`] takes it): the
    /// intrusion at a few of its times, with the robot where the arc taken in one step puts it
    /// and each gap widened by `slack_m`. The worst intrusion is at least each of them.
    ///
    /// The times probed, in this order: first where the last sample scored met its worst
    /// intrusion, at the same share of the way (`PeopleSamples::last_intrusion`); then the
    /// arc's end and, unless the robot may keep its arc instead of braking (`ped_arc_escape`),
    /// the braking path's end, where crowds closing in meet it; then half way along each. (Two
    /// more, a quarter and three quarters along the arc, measured no faster in `socnav bench
    /// --planners`.) The probing stops as soon as the bound so far is `enough` (the caller then
    /// rules the sample out; `|_| false` probes every time).
    pub(crate) fn intrusion_lower_bound(
        &self,
        people: &PeopleSamples,
        grid: Grid,
        (body, w): (Vec2, f64),
        end: Pose2,
        slack_m: f64,
        enough: impl Fn(f64) -> bool,
    ) -> f64 {
        /// A time probed: the `k`-th along the arc or along the braking path.
        enum Probe {
            Arc(usize),
            Braking(usize),
        }
        let p = self.p;
        let steps = grid.steps;
        let dt = p.sim_time / steps as f64;
        let (_, extra, brake_steps) = braking_times(p, steps, dt);
        let braking = (!p.ped_arc_escape && brake_steps > 0).then(|| BrakingPath::new(end, body));
        let share_of = |share: f64, n: usize| ((share * n as f64).round() as usize).clamp(1, n.max(1));
        let where_the_last_intruded = people.last_intrusion().map(|at| match at {
            IntrusionAt::Arc(share) => Probe::Arc(share_of(share, steps)),
            IntrusionAt::Braking(share) => Probe::Braking(share_of(share, brake_steps)),
        });
        let probes = [
            Probe::Arc(steps),
            Probe::Braking(brake_steps),
            Probe::Arc(steps.div_ceil(2)),
            Probe::Braking(brake_steps.div_ceil(2)),
        ];
        let mut bound = 0.0f64;
        for probe in where_the_last_intruded.into_iter().chain(probes) {
            let (q, k, slack_m) = match (probe, &braking) {
                (Probe::Arc(k), _) => {
                    (BodyStep::new(body, w, k as f64 * dt).apply(self.start).position, k, slack_m)
                }
                (Probe::Braking(k), Some(braking)) => {
                    let (q, travelled_m) = braking.at(p, k as f64 * extra / brake_steps as f64);
                    // The roll-out's heading at its end differs from the arc's by rounding,
                    // which moves the braking point by far less than a nanometre per metre.
                    (q, steps + k, slack_m + 1e-9 * (1.0 + travelled_m))
                }
                (Probe::Braking(_), None) => continue,
            };
            let at = people.at(grid, k);
            bound = bound.max(self.pedestrian_costs(q, slack_m, at.discount, at.people.iter().copied()).0);
            if enough(bound) {
                break;
            }
        }
        bound
    }
}
