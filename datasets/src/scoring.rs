//! ADE/FDE accumulation and the constant-velocity baseline.

use crate::eth_ucy::{Window, OBS_LEN, PRED_LEN};

/// Running mean of average and final displacement errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisplacementErrors {
    ade_sum_m: f64,
    fde_sum_m: f64,
    count: usize,
}

impl DisplacementErrors {
    /// Adds one prediction of the `PRED_LEN` future positions against the truth.
    pub fn add(&mut self, predicted: &[[f64; 2]; PRED_LEN], truth: &[[f64; 2]]) {
        debug_assert_eq!(truth.len(), PRED_LEN);
        let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let total: f64 = predicted.iter().zip(truth).map(|(p, t)| dist(*p, *t)).sum();
        self.ade_sum_m += total / PRED_LEN as f64;
        self.fde_sum_m += dist(predicted[PRED_LEN - 1], truth[PRED_LEN - 1]);
        self.count += 1;
    }

    /// Mean displacement over all predicted points, m (NaN with nothing added).
    pub fn ade_m(&self) -> f64 {
        self.ade_sum_m / self.count as f64
    }

    /// Mean displacement at the last point, m (NaN with nothing added).
    pub fn fde_m(&self) -> f64 {
        self.fde_sum_m / self.count as f64
    }

    /// Predictions added.
    pub fn count(&self) -> usize {
        self.count
    }
}

/// Constant velocity: the last observed displacement, repeated.
pub fn constant_velocity(window: &Window) -> [[f64; 2]; PRED_LEN] {
    let last = window[OBS_LEN - 1];
    let prev = window[OBS_LEN - 2];
    let v = [last[0] - prev[0], last[1] - prev[1]];
    std::array::from_fn(|k| {
        let n = (k + 1) as f64;
        [last[0] + n * v[0], last[1] + n * v[1]]
    })
}
