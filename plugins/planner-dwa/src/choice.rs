//! The velocity samples of one tick and the choice among them.
//!
//! The samples have an order (forward speed, then lateral speed, then turn rate, each from its
//! window's low end, the straight sample after each row of turn rates) and the chosen one is
//! the first of least total in that order. They are *scored* fastest first: a fast sample
//! usually sets a good total early, and the slower ones, which cannot come as close to the
//! local goal, are then ruled out by that alone before they are rolled out (`Scene::score`).
//! [`Beat`]'s ties rule keeps the choice the first of least total whatever the scoring order;
//! the tests below hold it to scoring every sample in full, in order.

use socnav_core::VelocityCmd;

use crate::bounds::Beat;
use crate::people::PeopleSamples;
use crate::scoring::{Scene, Score};

/// `n` evenly spaced values over `[lo, hi]` (the midpoint when `n == 1`).
pub fn samples(lo: f64, hi: f64, n: usize) -> impl DoubleEndedIterator<Item = f64> + ExactSizeIterator {
    (0..n).map(move |i| if n == 1 { 0.5 * (lo + hi) } else { lo + (hi - lo) * i as f64 / (n - 1) as f64 })
}

/// The window `[current − a·dt, current + a·dt]` clamped into `[min, max]`; never empty
/// (a velocity outside the limits gives the reachable limit).
pub fn window(current: f64, accel: f64, dt: f64, min: f64, max: f64) -> (f64, f64) {
    ((current - accel * dt).clamp(min, max), (current + accel * dt).clamp(min, max))
}

/// One axis of the dynamic window: `n` samples over `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Lowest value.
    pub lo: f64,
    /// Highest value.
    pub hi: f64,
    /// Number of samples.
    pub n: usize,
}

/// The dynamic window of one tick, sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleWindow {
    /// Forward speed, m/s.
    pub vx: Axis,
    /// Lateral speed, m/s (one sample of 0 on a differential drive).
    pub vy: Axis,
    /// Turn rate, rad/s.
    pub omega: Axis,
}

impl SampleWindow {
    /// Whether a straight sample (ω = 0) is added after each row of turn rates: when the turn
    /// rates straddle zero (driving straight is always tried).
    pub fn straight_too(&self) -> bool {
        self.omega.lo < 0.0 && self.omega.hi > 0.0
    }

    /// The place in the window's order of the sample nearest to `cmd` (the last tick's
    /// command, most often near this tick's best).
    fn nearest_order(&self, cmd: &VelocityCmd) -> usize {
        let index = |axis: &Axis, v: f64| {
            if axis.n <= 1 || axis.hi <= axis.lo {
                0
            } else {
                let at = (v - axis.lo) / (axis.hi - axis.lo) * (axis.n - 1) as f64;
                if at.is_finite() {
                    at.round().clamp(0.0, (axis.n - 1) as f64) as usize
                } else {
                    0
                }
            }
        };
        let per_vy = self.omega.n + usize::from(self.straight_too());
        let first = (index(&self.vx, cmd.vx_mps) * self.vy.n + index(&self.vy, cmd.vy_mps)) * per_vy;
        if self.straight_too() && cmd.omega_rad_s == 0.0 {
            first + self.omega.n
        } else {
            first + index(&self.omega, cmd.omega_rad_s)
        }
    }

    /// The sample at `order` in the window's order, as `(vx, vy, ω)`.
    fn at(&self, order: usize) -> (f64, f64, f64) {
        let value = |axis: &Axis, i: usize| samples(axis.lo, axis.hi, axis.n).nth(i).unwrap_or(axis.lo);
        let per_vy = self.omega.n + usize::from(self.straight_too());
        let (row, k) = (order / per_vy, order % per_vy);
        let (i, j) = (row / self.vy.n, row % self.vy.n);
        let w = if k == self.omega.n { 0.0 } else { value(&self.omega, k) };
        (value(&self.vx, i), value(&self.vy, j), w)
    }

    /// Calls `f(order, vx, vy, ω)` for every sample: first the one at `first` (when given),
    /// then the others fastest forward speed first; `order` is the sample's place in the
    /// window's order.
    fn visit(&self, first: Option<usize>, mut f: impl FnMut(usize, f64, f64, f64)) {
        if let Some(order) = first {
            let (vx, vy, w) = self.at(order);
            f(order, vx, vy, w);
        }
        let straight_too = self.straight_too();
        let per_vy = self.omega.n + usize::from(straight_too);
        let mut g = |order: usize, vx: f64, vy: f64, w: f64| {
            if first != Some(order) {
                f(order, vx, vy, w);
            }
        };
        for (i, vx) in samples(self.vx.lo, self.vx.hi, self.vx.n).enumerate().rev() {
            for (j, vy) in samples(self.vy.lo, self.vy.hi, self.vy.n).enumerate() {
                let row_start = (i * self.vy.n + j) * per_vy;
                for (k, w) in samples(self.omega.lo, self.omega.hi, self.omega.n).enumerate() {
                    g(row_start + k, vx, vy, w);
                }
                if straight_too {
                    g(row_start + self.omega.n, vx, vy, 0.0);
                }
            }
        }
    }
}

/// The first sample of least total in the window's order, with its score; `None` when every
/// sample meets a wall. The sample nearest to `hint` (the last command) is scored first.
pub fn choose(
    scene: &Scene<'_>,
    people: &mut PeopleSamples,
    window: &SampleWindow,
    hint: Option<&VelocityCmd>,
) -> Option<(Score, VelocityCmd)> {
    choose_by(window, hint, |beat, vx, vy, w| scene.score(people, beat, vx, vy, w))
}

/// [`choose`] with the scoring `score(beat, vx, vy, ω)` given: `None` for a sample that meets
/// a wall or cannot win against `beat`.
fn choose_by(
    window: &SampleWindow,
    hint: Option<&VelocityCmd>,
    mut score: impl FnMut(Beat, f64, f64, f64) -> Option<Score>,
) -> Option<(Score, VelocityCmd)> {
    let mut best: Option<(Score, VelocityCmd, usize)> = None;
    window.visit(hint.map(|cmd| window.nearest_order(cmd)), |order, vx, vy, w| {
        let beat = best
            .as_ref()
            .map_or(Beat::NOTHING, |(b, _, b_order)| Beat { total: b.total, ties_win: order < *b_order });
        if let Some(s) = score(beat, vx, vy, w) {
            let wins = best
                .as_ref()
                .is_none_or(|(b, _, b_order)| s.total < b.total || (s.total == b.total && order < *b_order));
            if wins {
                best = Some((s, VelocityCmd { vx_mps: vx, vy_mps: vy, omega_rad_s: w }, order));
            }
        }
    });
    best.map(|(s, cmd, _)| (s, cmd))
}

#[cfg(test)]
mod tests;
