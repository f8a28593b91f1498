//! Forward simulation and scoring of one DWA velocity sample.

use socnav_core::geometry::BodyStep;
use socnav_core::{Forecast, LocalPlan, Pose2, Vec2};

use crate::bounds::{arc_distance_lower_bound_m, goal_distance_lower_bound_m, Beat};
use crate::braking::{braking_times, BrakingPath};
use crate::cost_curves::{comfort_cost, inflation_cost, intrusion_cost, INSCRIBED};
use crate::params::DwaParams;
use crate::people::{free_of, AtTime, IntrusionAt, PeopleSamples, PersonSample};
use crate::plan_deviation::plan_deviation;
use socnav_algorithms::distance_field::DistanceField;

/// Writes into `out` the indices of the agents whose forecast comes close enough to what the
/// robot can reach within `ped_horizon_s` to cost anything; returns how many. Agents that
/// cannot matter are skipped for every sample, which keeps the tick cheap in crowds.
pub fn relevant_agents(
    p: &DwaParams,
    start: Vec2,
    radius_m: f64,
    forecast: &Forecast,
    out: &mut [u8],
) -> usize {
    let reach = p.max_vel_x.max(p.max_vel_y).max(-p.min_vel_x) * p.ped_horizon_s;
    let mut n = 0;
    for (i, a) in forecast.as_slice().iter().enumerate() {
        let keep_out = reach
            + radius_m
            + a.radius_m
            + p.ped_margin_m
            + p.ped_sigma_scale * p.ped_sigma_cap_m
            + p.ped_inflation_radius;
        if a.comes_within(start, keep_out) && n < out.len() {
            out[n] = i as u8;
            n += 1;
        }
    }
    n
}

/// Everything a trajectory is scored against this tick.
pub struct Scene<'a> {
    /// Parameters.
    pub p: &'a DwaParams,
    /// Start pose.
    pub start: Pose2,
    /// Robot radius, m.
    pub radius_m: f64,
    /// Static distance field.
    pub field: &'a DistanceField,
    /// Clearance at the start (when already inside the radius, trajectories only need not
    /// get deeper).
    pub start_clearance_m: f64,
    /// The start's clearance on the field interpolated between cell centres: what "not
    /// deeper" is measured on when already inside. The field itself is constant across each
    /// 0.1 m cell, so a trajectory could slide deeper into a wall's corner through cells that
    /// all read the same (a door jamb, doorway seed 65).
    pub start_clearance_interpolated_m: f64,
    /// Pedestrian forecasts.
    pub forecast: &'a Forecast,
    /// Indices into `forecast` of the agents that can matter this tick (see
    /// [`relevant_agents`]).
    pub relevant: &'a [u8],
    /// Plan to follow.
    pub plan: &'a LocalPlan,
    /// The end of the plan (or the goal).
    pub local_goal: Vec2,
    /// The navigation goal: a trajectory that reaches it (within `xy_goal_tolerance`) ends
    /// there, because the robot stops at its goal.
    pub goal: Vec2,
}

/// The robot keeping its arc after `sim_time` (`ped_arc_escape`): where it is at the latest
/// braking check and the worst intrusion on the way.
#[derive(Clone, Copy, Debug)]
struct ArcWayOut {
    step: BodyStep,
    pose: Pose2,
    intrusion: f64,
}

/// The intrusion of the better way out: braking (`brake_intrusion`) or keeping the arc while
/// it is still open.
fn way_out(brake_intrusion: f64, arc: Option<ArcWayOut>) -> f64 {
    arc.map_or(brake_intrusion, |a| brake_intrusion.min(a.intrusion))
}

/// The terms of one scored trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Score {
    /// Total cost (lower is better).
    pub total: f64,
    /// Distance to the plan beyond its σ, m.
    pub path_m: f64,
    /// Closest approach of the trajectory to the local goal, m.
    pub goal_m: f64,
    /// Worst static-obstacle cost.
    pub obstacle: f64,
    /// Worst time-discounted intrusion into a pedestrian's space.
    pub intrusion: f64,
    /// Pedestrian comfort cost, averaged over the trajectory.
    pub comfort: f64,
}

impl Scene<'_> {
    /// Simulates `(vx, vy, ω)` for `sim_time` and scores it; `None` when it hits a static
    /// obstacle.
    /// People are sampled through `people` (this tick's grids, see [`PeopleSamples`]).
    ///
    /// Also `None`, abandoned early, once the trajectory cannot beat `beat` (the best so far):
    /// its obstacle and intrusion costs only grow along it, its closest approach to the local
    /// goal is at least the start's distance less the length it can drive
    /// ([`goal_distance_lower_bound_m`]), and the total adds non-negative terms to them, so
    /// what it has gathered is a lower bound of its total as computed (rounding is monotone).
    /// A trajectory the bound alone rules out is not rolled out at all. A trajectory abandoned
    /// this way would never have been chosen; the choice is the same as scoring every one in
    /// full.
    pub fn score(&self, people: &mut PeopleSamples, beat: Beat, vx: f64, vy: f64, w: f64) -> Option<Score> {
        let p = self.p;
        let speed = socnav_core::geometry::hypot(vx, vy);
        let steps = self.steps(speed, w);
        let dt = p.sim_time / steps as f64;
        let reach_m = speed * p.sim_time;
        let to_local_goal_m = self.start.position.distance(self.local_goal);
        // As ROS: the forward point keeps the heading aligned with the plan, except close to
        // the goal, where only reaching it matters.
        let near_local_goal = to_local_goal_m <= p.forward_point_distance * 2.0;
        let slack_m = self.arc_slack_m(reach_m);
        let ends_on_arc = self.ends_on_arc((vx, vy, w), reach_m, slack_m);
        let mut goal_lower_bound_m = goal_distance_lower_bound_m(to_local_goal_m, reach_m);
        if vy == 0.0 {
            // The arc itself, nearer the truth than a straight run at the goal.
            let arc_m = arc_distance_lower_bound_m(self.start, vx, w, p.sim_time, self.local_goal, slack_m);
            goal_lower_bound_m = goal_lower_bound_m.max(arc_m);
        }
        let body = Vec2::new(vx, vy);
        let step = BodyStep::new(body, w, dt);
        let mut pose = self.start;
        let mut obstacle: f64 = 0.0;
        let mut intrusion: f64 = 0.0;
        let mut comfort: f64 = 0.0;
        let already_inside = self.start_clearance_m < self.radius_m;
        let mut simulated = 0;
        let slowness = if p.max_vel_x > 0.0 { (1.0 - vx / p.max_vel_x).max(0.0) } else { 0.0 };
        let scales_non_negative = [
            p.path_distance_bias,
            p.goal_distance_bias,
            p.occdist_scale,
            p.peddist_scale,
            p.ped_comfort_scale,
            p.speed_bias,
            p.twirling_scale,
        ]
        .iter()
        .all(|s| *s >= 0.0);
        // The total with the terms not known yet at zero (the goal's at its lower bound), summed
        // in the total's order.
        let cannot_win_with =
            |path_lower_bound_m: f64, goal_lower_bound_m: f64, obstacle: f64, intrusion: f64| {
                scales_non_negative
                    && beat.ruled_out(
                        p.path_distance_bias * path_lower_bound_m
                            + p.goal_distance_bias * goal_lower_bound_m
                            + p.occdist_scale * obstacle
                            + p.peddist_scale * intrusion
                            + 0.0
                            + p.speed_bias * slowness
                            + p.twirling_scale * w.abs(),
                    )
            };
        if cannot_win_with(0.0, goal_lower_bound_m, 0.0, 0.0) {
            return None;
        }
        // Where the roll-out ends, to rounding, when it ends where its arc does: the arc of the
        // whole `sim_time` taken in one step, which both scene bounds read.
        let arc_end = ends_on_arc.then(|| BodyStep::new(body, w, p.sim_time).apply(self.start));
        let path_lower_bound_m =
            arc_end.map_or(0.0, |end| self.path_lower_bound_m(end, near_local_goal, slack_m));
        let cannot_win = |goal_lower_bound_m: f64, obstacle: f64, intrusion: f64| {
            cannot_win_with(path_lower_bound_m, goal_lower_bound_m, obstacle, intrusion)
        };
        if cannot_win(goal_lower_bound_m, 0.0, 0.0) {
            return None;
        }
        let step_reach_m = speed * dt;
        let grid = people.grid(p, self.forecast, self.relevant, self.radius_m, steps);
        let probed = arc_end.map_or(0.0, |end| {
            self.intrusion_lower_bound(people, grid, (body, w), end, slack_m, |bound| {
                cannot_win(goal_lower_bound_m, 0.0, bound)
            })
        });
        if cannot_win(goal_lower_bound_m, 0.0, probed) {
            return None;
        }
        // The closest approach to the local goal, compared squared (one root at the end).
        let mut closest_to_goal_sq = f64::INFINITY;
        let mut closest_point = self.start.position;
        let goal_tolerance_sq = (p.xy_goal_tolerance + 1e-9).powi(2);
        for k in 1..=steps {
            pose = step.apply(pose);
            simulated = k;
            let to_local_goal = pose.position - self.local_goal;
            let sq = to_local_goal.x * to_local_goal.x + to_local_goal.y * to_local_goal.y;
            if sq < closest_to_goal_sq {
                (closest_to_goal_sq, closest_point) = (sq, pose.position);
            }
            // The rest of the roll-out comes no closer than its length left.
            let left_m = step_reach_m * (steps - k) as f64;
            goal_lower_bound_m = goal_lower_bound_m
                .max(goal_distance_lower_bound_m(closest_to_goal_sq.sqrt().min(sq.sqrt() - left_m), 0.0));
            if cannot_win(goal_lower_bound_m, obstacle, intrusion.max(probed)) {
                return None;
            }
            if already_inside {
                if self.field.interpolated_distance_m(pose.position) + 1e-3
                    < self.start_clearance_interpolated_m
                {
                    return None;
                }
            } else {
                let c = self.wall_cost(pose.position);
                if c >= INSCRIBED {
                    return None;
                }
                obstacle = obstacle.max(c);
            }
            let at = people.at(grid, k);
            let (i, c) = self.pedestrian_costs(pose.position, 0.0, at.discount, at.people.iter().copied());
            if i > intrusion {
                people.note_intrusion(IntrusionAt::Arc(k as f64 / steps as f64));
            }
            intrusion = intrusion.max(i);
            comfort += c;
            if cannot_win(goal_lower_bound_m, obstacle, intrusion.max(probed)) {
                return None;
            }
            let to_goal = pose.position - self.goal;
            if to_goal.x * to_goal.x + to_goal.y * to_goal.y <= goal_tolerance_sq
                && pose.position.distance(self.goal) <= p.xy_goal_tolerance
            {
                break;
            }
        }
        comfort /= simulated as f64;
        // Beyond sim_time the robot is assumed to brake to a stop (at acc_lim_x, straight on)
        // and people are checked against it until ped_horizon_s: the end state must leave a
        // way to stop without being run into (Fox et al.'s admissibility, for moving people).
        let (_, extra, extra_steps) = braking_times(p, simulated, dt);
        if extra_steps > 0 {
            let braking = BrakingPath::new(pose, body);
            // With `ped_arc_escape`, the robot may instead keep its arc after sim_time: the end
            // state is admissible if either way out stays clear (a swerve that would be run
            // into were the robot to brake, but not were it to keep swerving). Not when it
            // stopped at the goal, and not through a wall.
            let mut arc = (p.ped_arc_escape && simulated == steps).then(|| ArcWayOut {
                step: BodyStep::new(body, w, extra / extra_steps as f64),
                pose,
                intrusion: 0.0,
            });
            // Stopped at the goal early: times only trajectories stopping after as many steps share.
            let stop = (simulated < steps)
                .then(|| people.after_stop(p, self.forecast, self.relevant, self.radius_m, steps, simulated));
            let mut brake_intrusion = 0.0f64;
            for k in 1..=extra_steps {
                let tau = k as f64 * extra / extra_steps as f64;
                let (q, _) = braking.at(p, tau);
                let (i, _) = match stop {
                    None => {
                        let at = people.at(grid, steps + k);
                        arc = arc.and_then(|a| self.keep_arc(a, &at));
                        self.pedestrian_costs(q, 0.0, at.discount, at.people.iter().copied())
                    }
                    Some(stop) => {
                        let at = people.at_stop(stop, k);
                        self.pedestrian_costs(q, 0.0, at.discount, at.people.iter().copied())
                    }
                };
                if i > brake_intrusion && stop.is_none() {
                    people.note_intrusion(IntrusionAt::Braking(k as f64 / extra_steps as f64));
                }
                brake_intrusion = brake_intrusion.max(i);
                // Each way out's intrusion only grows, so the lesser of them is a lower bound.
                if cannot_win(
                    goal_lower_bound_m,
                    obstacle,
                    probed.max(intrusion.max(way_out(brake_intrusion, arc))),
                ) {
                    return None;
                }
            }
            intrusion = intrusion.max(way_out(brake_intrusion, arc));
        }
        let end = pose.position;
        let forward = end + pose.heading() * p.forward_point_distance;
        let path_m = if near_local_goal {
            self.plan_deviation(end)
        } else {
            self.plan_deviation(end).max(self.plan_deviation(forward))
        };
        // Closest approach: a trajectory that passes the local goal has made that progress.
        let goal_m = closest_point.distance(self.local_goal);
        let total = p.path_distance_bias * path_m
            + p.goal_distance_bias * goal_m
            + p.occdist_scale * obstacle
            + p.peddist_scale * intrusion
            + p.ped_comfort_scale * comfort
            + p.speed_bias * slowness
            + p.twirling_scale * w.abs();
        Some(Score { total, path_m, goal_m, obstacle, intrusion, comfort })
    }

    /// The simulation steps of a trajectory at `speed` m/s turning at `w` rad/s.
    pub(crate) fn steps(&self, speed: f64, w: f64) -> usize {
        let p = self.p;
        ((speed * p.sim_time / p.sim_granularity).ceil())
            .max((w.abs() * p.sim_time / p.angular_sim_granularity).ceil())
            .clamp(1.0, crate::params::MAX_SIM_STEPS as f64) as usize
    }

    /// Distance from `q` to the plan beyond the nearest waypoint's σ ([`plan_deviation`]).
    pub(crate) fn plan_deviation(&self, q: Vec2) -> f64 {
        plan_deviation(self.start.position, self.plan, q)
    }

    /// The static obstacle cost of the robot at `q` (the ROS curve; ≥ [`INSCRIBED`]: blocked).
    fn wall_cost(&self, q: Vec2) -> f64 {
        let p = self.p;
        inflation_cost(self.field.distance_m(q), self.radius_m, p.cost_scaling_factor, p.inflation_radius)
    }

    /// `arc` one braking check further on (its people at `at`), or `None` once it meets a wall.
    fn keep_arc(&self, mut arc: ArcWayOut, at: &AtTime<'_>) -> Option<ArcWayOut> {
        arc.pose = arc.step.apply(arc.pose);
        if self.wall_cost(arc.pose.position) >= INSCRIBED {
            return None;
        }
        let (i, _) = self.pedestrian_costs(arc.pose.position, 0.0, at.discount, at.people.iter().copied());
        arc.intrusion = arc.intrusion.max(i);
        Some(arc)
    }

    /// The discounted intrusion cost and the comfort cost of the robot at `q` among `people`
    /// (each at one time, whose discount is `discount`), each gap widened by `gap_slack_m` (0
    /// but for a bound: `x + 0.0` is `x`, and `−0.0` costs what `0.0` does). A person clear of
    /// every cost is skipped: it would add nothing.
    pub(crate) fn pedestrian_costs(
        &self,
        q: Vec2,
        gap_slack_m: f64,
        discount: f64,
        people: impl Iterator<Item = PersonSample>,
    ) -> (f64, f64) {
        let p = self.p;
        let (mut intrusion, mut comfort) = (0.0f64, 0.0);
        for s in people {
            if free_of(q, &s) {
                continue;
            }
            let gap = q.distance(s.at.position)
                - self.radius_m
                - s.radius_m
                - p.ped_margin_m
                - p.ped_sigma_scale * s.at.sigma_m.min(p.ped_sigma_cap_m)
                + gap_slack_m;
            intrusion = intrusion.max(discount * intrusion_cost(gap));
            comfort += comfort_cost(gap, p.ped_cost_scaling_factor, p.ped_inflation_radius);
        }
        (intrusion, comfort)
    }
}

#[cfg(test)]
mod tests;

/// The people grid's pruning, checked against this module's costs (it lives here, above both).
#[cfg(test)]
mod people_pruning_tests;
