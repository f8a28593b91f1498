//! The default's step solved banded by the cumulative times, damped as by the intervals,
//! against the same step solved dense by the intervals (how it was solved until 2026-12-25).

use faer::MatMut;
use proptest::prelude::*;

use super::super::test_scenes::{field, forecast, params, wobbly_band, Fixture};
use super::super::{TermList, Workspace};
use super::{damping_by_intervals, intervals_diagonal, NormalEquations};
use crate::normal_solver::dense::dense_solve;
use crate::normal_solver::{Accumulate, BandedMatrix, NormalSolver};
use crate::params::Derivatives;
use crate::variables::{band_position, pose_vars};

/// The normal equations' lower triangle, dense (`nv × nv`, row-major), as the dense solve
/// takes it.
#[derive(Default)]
struct Dense {
    nv: usize,
    hess: Vec<f64>,
}

impl Accumulate for Dense {
    fn reset(&mut self, nv: usize) {
        self.nv = nv;
        self.hess.clear();
        self.hess.resize(nv * nv, 0.0);
    }

    fn add(&mut self, i: usize, j: usize, s: f64) {
        self.hess[i.max(j) * self.nv + i.min(j)] += s;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn the_step_by_the_times_damped_by_the_intervals_is_the_step_by_the_intervals(
        wobble in proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3, -1.0f64..1.0, 0.05f64..0.8), 3..40),
        cells in proptest::collection::vec((0usize..60, 0usize..60), 0..8),
        people in proptest::collection::vec(((-0.5f64..4.0, -2.0f64..2.0), (-1.2f64..1.2, -1.2f64..1.2)), 0..4),
        start_velocity in (-0.2f64..1.0, -1.0f64..1.0),
        tight in any::<bool>(),
        analytic in any::<bool>(),
        lambda in prop_oneof![Just(1e-7), 1e-4f64..10.0],
    ) {
        let n = wobble.len();
        let mut band = wobbly_band(&wobble);
        let mut p = params(tight);
        if analytic {
            p.derivatives = Derivatives::Analytic;
        }
        let fixture = Fixture::new(p, field(&cells), forecast(&people, 0.1), n);
        let scene = fixture.scene(start_velocity, false);
        let mut list = TermList::default();
        scene.terms(&band, &mut list);
        let nv = pose_vars(n) + n - 1;
        let mut ws = Workspace::default();
        let damped = |d: f64| d + lambda * (d + 1e-6) + 1e-9;

        // By the intervals, dense.
        let mut dense = Dense::default();
        let eq = NormalEquations { jac: &mut ws.jac, scratch: &mut ws.scratch, intervals: &mut ws.intervals, grad: &mut ws.grad, matrix: &mut dense };
        scene.normal_equations(&mut band, &list, false, eq);
        let (hess, grad) = (dense.hess, ws.grad.clone());
        let mut by_intervals: Vec<f64> = grad.iter().map(|g| -g).collect();
        let solved = dense_solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut by_intervals, nv, 1));
        prop_assume!(solved.is_ok());
        let first = pose_vars(n);
        let diagonal: Vec<f64> = (first..nv).map(|v| hess[v * nv + v]).collect();

        // By the times, banded, damped as by the intervals.
        let mut matrix = BandedMatrix::default();
        matrix.set_order(nv, |v| band_position(n, v));
        let eq = NormalEquations { jac: &mut ws.jac, scratch: &mut ws.scratch, intervals: &mut ws.intervals, grad: &mut ws.grad, matrix: &mut matrix };
        let width = scene.normal_equations(&mut band, &list, true, eq).max(4);
        intervals_diagonal(&matrix, n, &mut ws.interval_diagonal);
        // Summed from the times' entries, which cancel: to rounding of the largest.
        let largest = hess.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for (m, (d, from_times)) in diagonal.iter().zip(&ws.interval_diagonal).enumerate() {
            prop_assert!((d - from_times).abs() <= 1e-9 * largest, "interval {m}: {d} against {from_times}");
        }
        let mut by_times: Vec<f64> = ws.grad.iter().map(|g| -g).collect();
        let (diag, coupling) = damping_by_intervals(n, lambda, &ws.interval_diagonal);
        NormalSolver::default().solve(&matrix, width, diag, coupling, &mut by_times).unwrap();

        // Back to the intervals: δΔT_m = δT_m − δT_{m−1}; the poses' steps as they are.
        let step: Vec<f64> = (0..nv)
            .map(|v| if v <= first { by_times[v] } else { by_times[v] - by_times[v - 1] })
            .collect();
        // It solves the damped system by the intervals, to rounding: the matrix by the times
        // sums to the one by the intervals within rounding of its largest entry (the limits'
        // hinges give entries of 10⁸ beside ones of 1), however ill-conditioned the system
        // (λ = 10⁻⁷ is nearly Gauss–Newton's).
        let entry = |i: usize, j: usize| if i == j { damped(hess[i * nv + i]) } else { hess[i.max(j) * nv + i.min(j)] };
        let step_size: f64 = step.iter().map(|s| s.abs()).sum();
        for (i, g) in grad.iter().enumerate() {
            let row = g + step.iter().enumerate().map(|(j, s)| entry(i, j) * s).sum::<f64>();
            let rounding = 1e-12 * (largest * step_size + g.abs());
            prop_assert!(row.abs() <= rounding, "row {i} of {nv}: residual {row}, rounding {rounding}");
        }
    }
}
