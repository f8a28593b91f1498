//! [`Scene::optimize`]: Levenberg–Marquardt on the band's normal equations, built from each
//! term's derivatives (central differences or analytic), by the intervals or, with
//! `time_variables = "cumulative"`, by the cumulative times ([`super::cumulative_times`]), and
//! solved dense, sparse or banded ([`crate::normal_solver`]).

use faer::MatMut;
use socnav_core::normalize_angle;

use super::central_differences::DIFFERENCE_STEP;
use super::cumulative_times::{by_cumulative_times, step_intervals};
use super::{Scene, Workspace};
use crate::band::Band;
use crate::params::{Derivatives, TimeVariables};
use crate::variables::{band_position, get, pose_vars, set};

impl Scene<'_> {
    /// Runs `iterations` Levenberg–Marquardt steps on `band` with `ws`'s buffers; returns the
    /// final cost.
    pub fn optimize(&self, band: &mut Band, iterations: usize, ws: &mut Workspace) -> f64 {
        let Workspace { list, jac, grad, hess, solver, step, trial, order, intervals } = ws;
        let n = band.poses.len();
        self.terms(band, list);
        let terms = &list.terms;
        if n < 3 {
            return self.cost_of(terms, band);
        }
        let nv = pose_vars(n) + (n - 1);
        // Banded where every term reads consecutive poses and times only (the pedestrian
        // times fixed, or the times cumulative): the order that makes it so.
        let cumulative = self.p.time_variables == TimeVariables::Cumulative;
        let banded = cumulative || self.p.fix_pedestrian_times;
        if banded {
            order.clear();
            order.extend((0..nv).map(|v| band_position(n, v)));
        }
        let mut lambda = 1e-2;
        let mut cost = self.cost_of(terms, band);
        for _ in 0..iterations {
            // Normal equations JᵀJ δ = −Jᵀr: the lower triangle accumulated densely (153 × 153
            // at the default 40 poses) and handed to `NormalSolver`.
            hess.clear();
            hess.resize(nv * nv, 0.0);
            grad.clear();
            grad.resize(nv, 0.0);
            let mut r0 = [0.0; 2];
            let mut band_width = 0;
            for (t, range) in terms {
                let m = self.eval(t, band, &mut r0);
                // An inactive hinge (zero residual) adds nothing to the Gauss–Newton model.
                if t.is_hinge() && r0[..m].iter().all(|r| *r == 0.0) {
                    continue;
                }
                jac.clear();
                match self.p.derivatives {
                    Derivatives::CentralDifferences => {
                        self.central_differences(t, &list.vars[range.clone()], band, DIFFERENCE_STEP, jac)
                    }
                    Derivatives::Analytic => self.jacobian(t, band, jac),
                }
                if cumulative {
                    by_cumulative_times(n, jac, intervals);
                }
                if banded {
                    // The term's entries of the matrix pair its variables: its span in the order.
                    let places = jac.iter().map(|(v, _)| order[*v]);
                    let (lo, hi) = places.fold((usize::MAX, 0), |(lo, hi), p| (lo.min(p), hi.max(p)));
                    band_width = band_width.max(hi.saturating_sub(lo));
                }
                for (a, (va, da)) in jac.iter().enumerate() {
                    for row in 0..m {
                        grad[*va] += da[row] * r0[row];
                    }
                    for (vb, db) in &jac[..=a] {
                        let s: f64 = (0..m).map(|row| da[row] * db[row]).sum();
                        let (i, j) = if va >= vb { (*va, *vb) } else { (*vb, *va) };
                        hess[i * nv + j] += s;
                    }
                }
            }
            let mut accepted = false;
            // The pattern is the same for every λ tried: the diagonal is always stored.
            if banded {
                solver.set_banded_pattern(nv, order, band_width);
            } else {
                solver.set_pattern(hess, nv);
            }
            for _ in 0..12 {
                step.clear();
                step.extend(grad.iter().map(|g| -g));
                let damped = |diag: f64| diag + lambda * (diag + 1e-6) + 1e-9;
                let rhs = MatMut::from_column_major_slice_mut(step, nv, 1);
                if solver.solve(hess, nv, damped, rhs).is_err() {
                    lambda *= 10.0;
                    continue;
                }
                trial.clone_from(band);
                let stepped = if cumulative { pose_vars(n) } else { nv };
                for (v, &s) in step[..stepped].iter().enumerate() {
                    if s.is_finite() {
                        let x = get(trial, v);
                        set(trial, v, x + s);
                    }
                }
                if cumulative {
                    step_intervals(n, step, trial);
                }
                for dt in &mut trial.dts {
                    *dt = dt.clamp(0.02, 5.0);
                }
                for pose in &mut trial.poses {
                    pose.theta_rad = normalize_angle(pose.theta_rad);
                }
                let c = self.cost_of(terms, trial);
                if c.is_finite() && c < cost {
                    band.clone_from(trial);
                    cost = c;
                    lambda = (lambda / 3.0).max(1e-7);
                    accepted = true;
                    break;
                }
                lambda *= 4.0;
            }
            if !accepted {
                break;
            }
        }
        cost
    }
}
