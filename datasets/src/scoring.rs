//! ADE/FDE accumulation (and, for a predictor with a σ, its 1σ/2σ coverage) and the
//! constant-velocity baseline.

use crate::eth_ucy::{Window, OBS_LEN, PRED_LEN};

/// Running mean of average and final displacement errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisplacementErrors {
    ade_sum_m: f64,
    fde_sum_m: f64,
    count: usize,
    points_with_sigma: usize,
    within_1sigma: usize,
    within_2sigma: usize,
}

/// The share of truth points within 1σ of an isotropic 2-D Gaussian's mean: 1 − e^(−1/2).
pub const CALIBRATED_1SIGMA: f64 = 0.393_469_340_287_366_6;
/// The same within 2σ: 1 − e^(−2).
pub const CALIBRATED_2SIGMA: f64 = 0.864_664_716_763_387_3;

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

    /// [`add`](Self::add), and counts the truth points within 1σ and 2σ of each predicted
    /// point (`sigmas_m`: an isotropic standard deviation per point).
    pub fn add_with_sigma(
        &mut self,
        predicted: &[[f64; 2]; PRED_LEN],
        sigmas_m: &[f64; PRED_LEN],
        truth: &[[f64; 2]],
    ) {
        self.add(predicted, truth);
        for ((p, t), s) in predicted.iter().zip(truth).zip(sigmas_m) {
            let d = ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2)).sqrt();
            self.within_1sigma += usize::from(d <= *s);
            self.within_2sigma += usize::from(d <= 2.0 * s);
            self.points_with_sigma += 1;
        }
    }

    /// The share of truth points within 1σ (calibrated: [`CALIBRATED_1SIGMA`]); `None` when
    /// no prediction came with a σ.
    pub fn coverage_1sigma(&self) -> Option<f64> {
        (self.points_with_sigma > 0).then(|| self.within_1sigma as f64 / self.points_with_sigma as f64)
    }

    /// The share within 2σ (calibrated: [`CALIBRATED_2SIGMA`]).
    pub fn coverage_2sigma(&self) -> Option<f64> {
        (self.points_with_sigma > 0).then(|| self.within_2sigma as f64 / self.points_with_sigma as f64)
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
