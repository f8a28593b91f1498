//! [`PeopleSamples`]: each relevant person's forecast sampled once per tick at the times the
//! trajectories are checked, instead of once per trajectory and time.
//!
//! A trajectory of `steps` simulation steps is checked against people at `k · sim_time /
//! steps` (k = 1…steps) and, past its end, along its braking path until `ped_horizon_s`. Every
//! velocity sample with the same number of steps uses the very same times, and a tick's ~130
//! samples use only a few dozen step counts: so the forecast positions, σ and time discounts
//! are computed once per step count (a *grid*) and shared — the same numbers, computed by the
//! same expressions, as checking each trajectory on its own would give. A trajectory that stops
//! at the goal after `simulated` steps is checked along its braking path from there: those
//! times too are shared, by every trajectory of as many steps stopping after as many
//! ([`PeopleSamples::after_stop`]).
//!
//! The samples also remember where the last trajectory scored met its worst intrusion
//! ([`IntrusionAt`]): the intrusion bound probes the next one there first.
//!
//! Each sample also holds the squared distance beyond which that person costs nothing at that
//! time (the gap past `ped_inflation_radius`, with a micrometre to spare for rounding), so the
//! scoring loop skips far people without a square root; and a person no trajectory can come
//! that close to by then (the robot covers at most the window's top speed × t) is left out of
//! that time altogether. Skipped people would only have added zeros, in the same order, so the
//! costs are the same. The buffers keep their capacity from tick to tick: after the first ticks
//! DWA allocates nothing (`tests/no_allocation.rs` counts it).

use socnav_core::{Forecast, ForecastInstant, ForecastPoint, Vec2};

use crate::braking::braking_times;
use crate::params::{DwaParams, MAX_SIM_STEPS};

/// One person at one time.
#[derive(Clone, Copy, Debug)]
pub struct PersonSample {
    /// Forecast position and σ.
    pub at: ForecastPoint,
    /// The person's radius, m.
    pub radius_m: f64,
    /// Distance, m, beyond which the person costs nothing (neither intrusion nor comfort).
    pub free_beyond_m: f64,
    /// Its square, m².
    pub free_beyond_sq_m2: f64,
}

/// The times of one step count: where its samples start in [`PeopleSamples`].
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Steps of the trajectory.
    pub steps: usize,
    first_time: usize,
}

/// What the people cost at one time: the time discount and each relevant person there.
pub struct AtTime<'a> {
    /// `exp(−t / ped_time_constant_s)`.
    pub discount: f64,
    /// The relevant people a trajectory can reach by then, in the order of `Scene::relevant`.
    pub people: &'a [PersonSample],
}

/// The braking checks' times of the trajectories that stopped at the goal after the same
/// number of steps: where they start in [`PeopleSamples`].
#[derive(Clone, Copy, Debug)]
pub struct StopTimes {
    first_time: usize,
}

/// Where along a trajectory its worst intrusion so far was met: a share of the way along its
/// roll-out, or along its braking path. The next sample is probed there first (neighbouring
/// samples tend to meet the same person at about the same share of their way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntrusionAt {
    /// At `k / steps` of the roll-out.
    Arc(f64),
    /// At `k / checks` of the braking path.
    Braking(f64),
}

/// The grids of one tick.
#[derive(Debug)]
pub struct PeopleSamples {
    /// Per step count, the index of its grid this tick (`u32::MAX`: none yet).
    grid_of_steps: Vec<u32>,
    grids: Vec<Grid>,
    /// Per (steps, steps simulated before stopping at the goal), its braking checks this tick.
    stops: Vec<((u32, u32), StopTimes)>,
    /// Per grid and time: the discount and where its people start and end in `samples`.
    times: Vec<(f64, u32, u32)>,
    samples: Vec<PersonSample>,
    /// Where the last trajectory scored met its worst intrusion, if it met one this tick.
    last_intrusion: Option<IntrusionAt>,
    /// Where the robot starts this tick.
    start: Vec2,
    /// The robot state's time this tick, s.
    now_s: f64,
    /// The fastest any trajectory of this tick moves, m/s.
    reach_mps: f64,
}

impl Default for PeopleSamples {
    fn default() -> Self {
        Self {
            grid_of_steps: vec![u32::MAX; MAX_SIM_STEPS + 1],
            grids: Vec::new(),
            stops: Vec::new(),
            last_intrusion: None,
            times: Vec::new(),
            samples: Vec::new(),
            start: Vec2::ZERO,
            now_s: 0.0,
            reach_mps: f64::INFINITY,
        }
    }
}

/// Where person `a` of the forecast is at `instant` (`forecast.instant(now_s, t)`: `t` after
/// the robot state's time `now_s`), and the squared distance beyond which it costs nothing for
/// a robot of `radius_m`.
pub fn sample(
    p: &DwaParams,
    forecast: &Forecast,
    a: usize,
    radius_m: f64,
    instant: &ForecastInstant,
) -> PersonSample {
    let agent = &forecast.agents[a];
    let at = forecast.at_instant(a, instant);
    let free = radius_m
        + agent.radius_m
        + p.ped_margin_m
        + p.ped_sigma_scale * at.sigma_m.min(p.ped_sigma_cap_m)
        + p.ped_inflation_radius.max(0.0)
        + 1e-6;
    PersonSample { at, radius_m: agent.radius_m, free_beyond_m: free, free_beyond_sq_m2: free * free }
}

impl PeopleSamples {
    /// Forgets the last tick's grids (keeping their memory), for a robot at `start` at time
    /// `now_s` whose trajectories move at most `reach_mps`.
    pub fn begin_tick(&mut self, start: Vec2, now_s: f64, reach_mps: f64) {
        self.now_s = now_s;
        for g in &self.grids {
            self.grid_of_steps[g.steps] = u32::MAX;
        }
        self.grids.clear();
        self.stops.clear();
        self.last_intrusion = None;
        self.times.clear();
        self.samples.clear();
        self.start = start;
        self.reach_mps = if reach_mps.is_finite() { reach_mps.max(0.0) } else { f64::INFINITY };
    }

    /// The grid of `steps`, computed on first use this tick.
    pub fn grid(
        &mut self,
        p: &DwaParams,
        forecast: &Forecast,
        relevant: &[u8],
        radius_m: f64,
        steps: usize,
    ) -> Grid {
        let slot = self.grid_of_steps[steps];
        if slot != u32::MAX {
            return self.grids[slot as usize];
        }
        let dt = p.sim_time / steps as f64;
        let grid = Grid { steps, first_time: self.times.len() };
        for k in 1..=steps {
            self.add_time(p, forecast, relevant, radius_m, k as f64 * dt);
        }
        self.add_braking_times(p, forecast, relevant, radius_m, steps, dt);
        self.grid_of_steps[steps] = self.grids.len() as u32;
        self.grids.push(grid);
        grid
    }

    /// Where the last trajectory scored met its worst intrusion (see [`IntrusionAt`]).
    pub fn last_intrusion(&self) -> Option<IntrusionAt> {
        self.last_intrusion
    }

    /// Notes where the trajectory being scored met its worst intrusion so far.
    pub fn note_intrusion(&mut self, at: IntrusionAt) {
        self.last_intrusion = Some(at);
    }

    /// Time `k` of `grid` (1…steps along the trajectory, then steps + 1… along the braking path).
    pub fn at(&self, grid: Grid, k: usize) -> AtTime<'_> {
        self.time(grid.first_time, k)
    }

    /// The braking checks' times of a trajectory of `steps` steps that stopped at the goal
    /// after `simulated` of them, computed on first use this tick: every such trajectory with
    /// the same two counts is checked at the same times.
    pub fn after_stop(
        &mut self,
        p: &DwaParams,
        forecast: &Forecast,
        relevant: &[u8],
        radius_m: f64,
        steps: usize,
        simulated: usize,
    ) -> StopTimes {
        let key = (steps as u32, simulated as u32);
        if let Some((_, times)) = self.stops.iter().find(|(k, _)| *k == key) {
            return *times;
        }
        let times = StopTimes { first_time: self.times.len() };
        self.add_braking_times(p, forecast, relevant, radius_m, simulated, p.sim_time / steps as f64);
        self.stops.push((key, times));
        times
    }

    /// Braking check `k` (1…) of `stop`.
    pub fn at_stop(&self, stop: StopTimes, k: usize) -> AtTime<'_> {
        self.time(stop.first_time, k)
    }

    /// Time `k` (1…) of the times that start at `first_time`.
    fn time(&self, first_time: usize, k: usize) -> AtTime<'_> {
        let (discount, first, end) = self.times[first_time + k - 1];
        AtTime { discount, people: &self.samples[first as usize..end as usize] }
    }

    /// The braking checks' times after a trajectory that ran `simulated` steps of `dt`
    /// ([`braking_times`]), each added as [`Self::add_time`] does.
    fn add_braking_times(
        &mut self,
        p: &DwaParams,
        forecast: &Forecast,
        relevant: &[u8],
        radius_m: f64,
        simulated: usize,
        dt: f64,
    ) {
        let (end_time, extra, brake_steps) = braking_times(p, simulated, dt);
        for k in 1..=brake_steps {
            let tau = k as f64 * extra / brake_steps as f64;
            self.add_time(p, forecast, relevant, radius_m, end_time + tau);
        }
    }

    /// Samples every relevant person `t` after the robot state's time, leaving out those no
    /// trajectory can come close enough to by then to cost anything.
    fn add_time(&mut self, p: &DwaParams, forecast: &Forecast, relevant: &[u8], radius_m: f64, t: f64) {
        let first = self.samples.len() as u32;
        let reach_m = self.reach_mps * t + 1e-6;
        let instant = forecast.instant(self.now_s, t);
        for &i in relevant {
            let person = sample(p, forecast, i as usize, radius_m, &instant);
            let d = person.at.position - self.start;
            let bound = reach_m + person.free_beyond_m;
            if d.x * d.x + d.y * d.y <= bound * bound {
                self.samples.push(person);
            }
        }
        self.times.push(((-t / p.ped_time_constant_s).exp(), first, self.samples.len() as u32));
    }
}

/// Whether a robot at `q` is clear of `s` by more than the costs reach (then it costs nothing).
#[inline]
pub fn free_of(q: Vec2, s: &PersonSample) -> bool {
    let d = q - s.at.position;
    d.x * d.x + d.y * d.y > s.free_beyond_sq_m2
}
