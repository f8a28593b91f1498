//! [`ExpertPlanner`]: each tick, every candidate (offset × speed, and pulling over) is rolled
//! forward in a private copy of the simulated world and the cheapest one — with a consistency
//! cost against last tick's plan — becomes the local plan: its timed reference, which
//! `plan-tracker` follows with the same law the roll-out used.

use socnav_algorithms::grid_route::GridRouter;
use socnav_core::{
    ConfigError, ForkSlot, LocalPlan, PlanPoint, RobotState, SimulationFork, SocialInput, SocialPlanner,
    StageConfig, StageError, Tracks, Vec2,
};

use crate::params::ExpertParams;
use crate::rollout::{candidate_reference, roll_out, Candidate, Counterfactual, Rollout};
use crate::route::Route;

/// The privileged expert.
pub struct ExpertPlanner {
    params: ExpertParams,
    router: Box<GridRouter>,
    waypoints: Vec<Vec2>,
    route: Route,
    people: Box<Tracks>,
    trial: Rollout,
    best: Rollout,
    counterfactual: Counterfactual,
    /// Last tick's chosen reference (the plan written is sampled from it) and, when there is
    /// one this episode, its start time (the memory is kept across episodes).
    previous_reference: Vec<Vec2>,
    previous_start_s: Option<f64>,
    previous_offset_m: f64,
    /// Where the simulator keeps the world's copy from tick to tick (no allocation to fork).
    fork_slot: ForkSlot,
}

impl std::fmt::Debug for ExpertPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExpertPlanner").field("params", &self.params).finish_non_exhaustive()
    }
}

/// The message of a plan call without privileged access.
pub const NEEDS_SIMULATION: &str = "the `expert` social planner needs privileged simulator access: \
run it in-process in the simulator (`socnav run`, `socnav eval`, `socnav demos`), not in a stage \
process (`socnav launch`), as a plugin library or on a robot";

impl ExpertPlanner {
    /// Builds the stage from its TOML table.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let params: ExpertParams = cfg.parse()?;
        params.validate(cfg)?;
        Ok(Self::new(params))
    }

    /// The planner with validated `params`.
    pub fn new(params: ExpertParams) -> Self {
        Self {
            params,
            router: Box::default(),
            waypoints: Vec::new(),
            route: Route::default(),
            people: Box::new(Tracks::EMPTY),
            trial: Rollout::default(),
            best: Rollout::default(),
            counterfactual: Counterfactual::default(),
            previous_reference: Vec::new(),
            previous_start_s: None,
            previous_offset_m: 0.0,
            fork_slot: ForkSlot::default(),
        }
    }

    /// Last tick's chosen reference and its start time, if this episode has one.
    fn previous(&self) -> Option<(f64, &[Vec2])> {
        self.previous_start_s.map(|t0| (t0, self.previous_reference.as_slice()))
    }

    /// The plan written from a timed `reference` (`reference[k]` at `(k + 1)·dt_s`): its
    /// waypoint times and positions.
    fn plan_samples<'r>(&self, reference: &'r [Vec2], dt_s: f64) -> impl Iterator<Item = (f64, Vec2)> + 'r {
        let plan_dt_s = self.params.plan_dt_s;
        (1..=self.params.plan_points()).filter_map(move |i| {
            let t_s = i as f64 * plan_dt_s;
            let k = ((t_s / dt_s).round() as usize).saturating_sub(1).min(reference.len().saturating_sub(1));
            reference.get(k).map(|&p| (t_s, p))
        })
    }

    /// Mean distance, m, between a roll-out's reference at the plan times and last tick's plan at
    /// the same absolute times (0 without a previous plan).
    fn inconsistency_m(&self, now_s: f64, dt_s: f64, rollout: &Rollout) -> f64 {
        let Some((t0, prev)) = self.previous() else { return 0.0 };
        let (mut sum, mut n) = (0.0, 0usize);
        for (t_s, position) in self.plan_samples(prev, dt_s) {
            let rel = t0 + t_s - now_s;
            if rel <= 0.0 {
                continue;
            }
            let k = ((rel / dt_s).round() as usize).saturating_sub(1);
            if let Some(p) = rollout.reference.get(k) {
                sum += p.distance(position);
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            sum / n as f64
        }
    }

    /// Rolls every candidate forward in `fork` and keeps the cheapest in `self.best`; its
    /// lateral offset, and the simulation step.
    fn choose(&mut self, fork: &mut dyn SimulationFork, robot: &RobotState) -> (f64, f64) {
        let dt = fork.dt_s();
        self.counterfactual.record(&self.params, &mut *fork, &mut self.people);
        // Within the base: its speed caps the cruise speeds, its turn rate the tracking law.
        let law = self.params.tracking_law().within(&robot.limits);
        let max_speed_mps = law.max_speed_mps;
        let mut best_cost = f64::INFINITY;
        let mut best_offset_m = 0.0;
        let p = &self.params;
        // Per offset: each cruise speed, then pulling over (aside at half speed, then wait).
        let candidates = p.offsets_m.iter().flat_map(|&offset_m| {
            let cruise = p.speed_fractions.iter().map(move |&f| Candidate {
                offset_m,
                speed_mps: f * max_speed_mps,
                pull_over: false,
            });
            let pull_over = (offset_m != 0.0).then_some(Candidate {
                offset_m,
                speed_mps: 0.5 * max_speed_mps,
                pull_over: true,
            });
            cruise.chain(pull_over)
        });
        for c in candidates {
            candidate_reference(p, &law, &*fork, &self.route, c, &mut self.trial.reference);
            roll_out(
                p,
                &law,
                &mut *fork,
                &self.route,
                c.offset_m,
                &self.counterfactual,
                &mut self.people,
                &mut self.trial,
            );
            let cost =
                self.trial.cost + p.w_consistency * self.inconsistency_m(robot.time_s, dt, &self.trial);
            if cost < best_cost {
                best_cost = cost;
                std::mem::swap(&mut self.trial, &mut self.best);
                best_offset_m = c.offset_m;
            }
        }
        // Last tick's plan, continued: if it was clear, its continuation still is (the world
        // copy predicts people exactly), so the expert can never be cornered by replanning.
        if let (Some(t0), prev) = (self.previous_start_s, &self.previous_reference) {
            let elapsed = ((robot.time_s - t0) / dt).round().max(0.0) as usize;
            if elapsed > 0 && elapsed < prev.len() {
                self.trial.reference.clear();
                self.trial.reference.extend_from_slice(&prev[elapsed..]);
                roll_out(
                    &self.params,
                    &law,
                    &mut *fork,
                    &self.route,
                    self.previous_offset_m,
                    &self.counterfactual,
                    &mut self.people,
                    &mut self.trial,
                );
                if self.trial.cost < best_cost {
                    std::mem::swap(&mut self.trial, &mut self.best);
                    best_offset_m = self.previous_offset_m;
                }
            }
        }
        (best_offset_m, dt)
    }
}

impl SocialPlanner for ExpertPlanner {
    fn reset(&mut self) {
        self.previous_start_s = None;
    }

    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        let sim = input.simulation.ok_or_else(|| StageError::InvalidInput(NEEDS_SIMULATION.into()))?;
        let robot = input.robot;
        let from = robot.pose.position;
        // The route around walls, with less clearance from inside the inflated zone.
        let clearances = [robot.radius_m + self.params.route_margin_m, robot.radius_m];
        self.router.route_leaving_inflation(input.image, from, robot.goal, &clearances, &mut self.waypoints);
        self.route.rebuild(from, &self.waypoints);
        let mut slot = std::mem::take(&mut self.fork_slot);
        let mut chosen = None;
        sim.with_fork(&mut slot, &mut |fork| chosen = Some(self.choose(fork, robot)));
        self.fork_slot = slot;
        let Some((best_offset_m, dt)) = chosen else {
            return Err(StageError::Failed("the simulator never handed over its copy of the world".into()));
        };
        self.previous_start_s = Some(robot.time_s);
        self.previous_reference.clear();
        self.previous_reference.extend_from_slice(&self.best.reference);
        self.previous_offset_m = best_offset_m;
        out.clear();
        out.time_s = robot.time_s;
        // The plan is the chosen candidate's timed reference: what the tracking law followed in
        // the roll-out, and what `plan-tracker` follows on the real base.
        let mut last = robot.pose.position;
        let mut heading = robot.pose.theta_rad;
        for (t_s, position) in self.plan_samples(&self.best.reference, dt) {
            if position.distance(last) > 1e-3 {
                heading = (position - last).angle();
            }
            out.push(PlanPoint { t_s, position, heading_rad: heading, sigma_m: self.params.sigma_m })?;
            last = position;
        }
        Ok(())
    }
}
