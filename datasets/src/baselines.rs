//! The simple forecasters a learned one must beat, fitted on a fold's validation split:
//! damped constant velocity (the last displacement times a factor below one, people slowing
//! down on average) and a σ for either that grows linearly with the horizon, calibrated on
//! validation as the learned forecaster's is, so that their coverage can be read beside a
//! model's.

use crate::eth_ucy::{Window, OBS_LEN, PRED_LEN, STEP_S};
use crate::scoring::{DisplacementErrors, CALIBRATED_1SIGMA};

/// The last observed displacement, times `factor`, repeated (`factor` 1: constant velocity).
pub fn damped_constant_velocity(window: &Window, factor: f64) -> [[f64; 2]; PRED_LEN] {
    let last = window[OBS_LEN - 1];
    let prev = window[OBS_LEN - 2];
    let v = [factor * (last[0] - prev[0]), factor * (last[1] - prev[1])];
    std::array::from_fn(|k| {
        let n = (k + 1) as f64;
        [last[0] + n * v[0], last[1] + n * v[1]]
    })
}

/// The damping factor in `[0, 1.5]` with the least ADE on `windows` (to 1e-4; ADE is convex in
/// the factor, a sum of norms of affine functions of it, so a golden-section search finds it).
/// 1 (constant velocity) when `windows` is empty.
pub fn fit_damping(windows: &[Window]) -> f64 {
    if windows.is_empty() {
        return 1.0;
    }
    let ade = |f: f64| {
        let mut e = DisplacementErrors::default();
        for w in windows {
            e.add(&damped_constant_velocity(w, f), &w[OBS_LEN..]);
        }
        e.ade_m()
    };
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (0.0, 1.5);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (ade(c), ade(d));
    while b - a > 1e-4 {
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - ratio * (b - a);
            fc = ade(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + ratio * (b - a);
            fd = ade(d);
        }
    }
    (a + b) / 2.0
}

/// A σ growing linearly with the horizon: `sigma_per_s · t` at `t` seconds after the last
/// observation, isotropic in 2-D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSigma {
    /// Standard deviation per second of horizon, m/s.
    pub sigma_per_s: f64,
}

impl LinearSigma {
    /// Fitted to `predict`'s errors on `windows` as the trainer calibrates a model's σ: `s`
    /// such that a 2-D Gaussian's share of points, 39.3 %, lies within 1σ — the 39.3 % quantile
    /// of |e_k| / t_k over every point. (The maximum-likelihood `s` would be wider: the errors'
    /// tails are heavier than a Gaussian's.) NaN for no windows.
    pub fn fit(windows: &[Window], predict: impl Fn(&Window) -> [[f64; 2]; PRED_LEN]) -> Self {
        let mut ratios: Vec<f64> = Vec::with_capacity(windows.len() * PRED_LEN);
        for w in windows {
            let p = predict(w);
            for (k, (p, t)) in p.iter().zip(&w[OBS_LEN..]).enumerate() {
                let t_s = (k + 1) as f64 * STEP_S;
                ratios.push(((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2)).sqrt() / t_s);
            }
        }
        if ratios.is_empty() {
            return LinearSigma { sigma_per_s: f64::NAN };
        }
        let k = ((ratios.len() as f64 * CALIBRATED_1SIGMA) as usize).min(ratios.len() - 1);
        let (_, s, _) = ratios.select_nth_unstable_by(k, f64::total_cmp);
        LinearSigma { sigma_per_s: *s }
    }

    /// σ at each predicted step, m.
    pub fn sigmas_m(&self) -> [f64; PRED_LEN] {
        std::array::from_fn(|k| self.sigma_per_s * (k + 1) as f64 * STEP_S)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walker at `speed` steps per step along x, who slows to `slow` of it after the
    /// observation.
    fn slowing(speed: f64, slow: f64) -> Window {
        std::array::from_fn(|k| {
            let x = if k < OBS_LEN {
                k as f64 * speed
            } else {
                (OBS_LEN - 1) as f64 * speed + (k + 1 - OBS_LEN) as f64 * speed * slow
            };
            [x, 0.0]
        })
    }

    #[test]
    fn the_damping_fitted_is_the_slow_down_of_the_walkers() {
        let walks: Vec<Window> = [0.3, 0.5, 0.4].iter().map(|s| slowing(*s, 0.8)).collect();
        assert!((fit_damping(&walks) - 0.8).abs() < 1e-3, "{}", fit_damping(&walks));
        let steady: Vec<Window> = [0.3, 0.5].iter().map(|s| slowing(*s, 1.0)).collect();
        assert!((fit_damping(&steady) - 1.0).abs() < 1e-3);
        assert_eq!(fit_damping(&[]), 1.0);
    }

    #[test]
    fn the_linear_sigma_puts_two_fifths_of_the_points_within_it() {
        // Walker j's error grows by 0.1·j m per second of horizon: 100 walkers, so the 39.3 %
        // quantile is walker 39's 3.9 m/s. Walker j walks along y = j.
        let windows: Vec<Window> = (0..100).map(|j| slowing(0.4, 1.0).map(|p| [p[0], j as f64])).collect();
        let s = LinearSigma::fit(&windows, |w| {
            let growth_mps = 0.1 * w[0][1];
            let mut p = damped_constant_velocity(w, 1.0);
            for (k, p) in p.iter_mut().enumerate() {
                p[0] += growth_mps * (k + 1) as f64 * STEP_S;
            }
            p
        });
        assert!((s.sigma_per_s - 3.9).abs() < 1e-9, "{s:?}");
        assert!((s.sigmas_m()[PRED_LEN - 1] - 3.9 * 4.8).abs() < 1e-9);
        assert!(LinearSigma::fit(&[], |w| damped_constant_velocity(w, 1.0)).sigma_per_s.is_nan());
    }
}
