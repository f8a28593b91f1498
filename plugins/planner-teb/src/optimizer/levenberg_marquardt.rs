//! [`Scene::optimize`]: Levenberg–Marquardt on the band's normal equations, built from each
//! term's derivatives (central differences or analytic), by the intervals or by the cumulative
//! times ([`super::cumulative_times`]), and solved banded ([`crate::normal_solver`]). The
//! step is by the intervals unless `time_variables = "cumulative"`; by the cumulative times it
//! is solved in either case unless the pedestrian times are fixed, because only then is the
//! matrix by the intervals banded.

use socnav_core::normalize_angle;

use super::central_differences::DIFFERENCE_STEP;
use super::cumulative_times::{
    by_cumulative_times, shared_start_by_cumulative_times, step_intervals, write_out_shared_start,
};
use super::{is_far, shared_start, Scene, Scratch, TermList, Workspace};

use crate::band::Band;
use crate::normal_solver::{Accumulate, BandedMatrix};
use crate::params::{Derivatives, TimeVariables};
use crate::variables::{band_position, get, pose_vars, set};

/// The buffers [`Scene::normal_equations`] fills: the matrix into `matrix`.
struct NormalEquations<'a, A> {
    jac: &'a mut Vec<(usize, [f64; 2])>,
    scratch: &'a mut Scratch,
    intervals: &'a mut Vec<(usize, [f64; 2])>,
    grad: &'a mut Vec<f64>,
    matrix: &'a mut A,
}

impl Scene<'_> {
    /// Runs `iterations` Levenberg–Marquardt steps on `band` with `ws`'s buffers; returns the
    /// final cost.
    pub fn optimize(&self, band: &mut Band, iterations: usize, ws: &mut Workspace) -> f64 {
        let Workspace { list, jac, grad, matrix, solver, step, trial, intervals, interval_diagonal, scratch } =
            ws;
        let n = band.poses.len();
        self.terms(band, list);
        if n < 3 {
            return self.cost_of(&list.terms, band, scratch);
        }
        let nv = pose_vars(n) + (n - 1);
        // Every term reads consecutive poses and times only, so the matrix is banded in the
        // order that puts each time beside its poses: by the intervals when the pedestrian
        // times are fixed, else by the cumulative times. By the intervals with the pedestrian
        // times read from the band (the default), a term on segment k reads every interval
        // before it and the matrix is dense; its step is then solved by the cumulative times,
        // damped as by the intervals (`damping_by_intervals`), which is the same step.
        let cumulative = self.p.time_variables == TimeVariables::Cumulative;
        let by_times = cumulative || !self.p.fix_pedestrian_times;
        let damped_by_intervals = by_times && !cumulative;
        matrix.set_order(nv, |v| band_position(n, v));
        let mut lambda = 1e-2;
        let mut cost = self.cost_of(&list.terms, band, scratch);
        for _ in 0..iterations {
            let mut band_width = self.normal_equations(
                band,
                list,
                by_times,
                NormalEquations { jac, scratch, intervals, grad, matrix },
            );
            let mut accepted = false;
            if damped_by_intervals {
                intervals_diagonal(matrix, n, interval_diagonal);
                // The damping couples consecutive times, 4 apart in the order.
                band_width = band_width.max(4);
            }
            for _ in 0..12 {
                step.clear();
                step.extend(grad.iter().map(|g| -g));
                let damped = |diag: f64| diag + lambda * (diag + 1e-6) + 1e-9;
                let solved = if damped_by_intervals {
                    let (diagonal, coupling) = damping_by_intervals(n, lambda, interval_diagonal);
                    solver.solve(matrix, band_width, diagonal, coupling, step)
                } else {
                    solver.solve(matrix, band_width, |_, d| damped(d), [], step)
                };
                if solved.is_err() {
                    lambda *= 10.0;
                    continue;
                }
                trial.clone_from(band);
                let stepped = if by_times { pose_vars(n) } else { nv };
                for (v, &s) in step[..stepped].iter().enumerate() {
                    if s.is_finite() {
                        let x = get(trial, v);
                        set(trial, v, x + s);
                    }
                }
                if by_times {
                    step_intervals(n, step, trial);
                }
                for dt in &mut trial.dts {
                    *dt = dt.clamp(0.02, 5.0);
                }
                for pose in &mut trial.poses {
                    pose.theta_rad = normalize_angle(pose.theta_rad);
                }
                // Only a cheaper trial is taken: the sum stops where it reaches the cost.
                let c = self.cost_below(&list.terms, trial, cost, scratch).unwrap_or(f64::INFINITY);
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

    /// The Gauss–Newton model of `list`'s terms at `band`: `JᵀJ` into `eq.matrix` and `Jᵀr`
    /// into `eq.grad`, by the intervals or, `by_times`, by the cumulative times. Returns the
    /// matrix's half-width in [`band_position`]'s order.
    fn normal_equations<A: Accumulate>(
        &self,
        band: &mut Band,
        list: &TermList,
        by_times: bool,
        eq: NormalEquations<'_, A>,
    ) -> usize {
        let NormalEquations { jac, scratch, intervals, grad, matrix } = eq;
        let Scratch { far, headings } = scratch;
        let n = band.poses.len();
        let nv = pose_vars(n) + (n - 1);
        matrix.reset(nv);
        grad.clear();
        grad.resize(nv, 0.0);
        self.far_people(band, far);
        self.headings(band, headings);
        let mut r0 = [0.0; 2];
        let mut band_width = 0;
        for (t, range) in &list.terms {
            if is_far(t, far) {
                continue; // a zero hinge, as below
            }
            let m = self.eval_with(t, band, |i| headings[i], &mut r0);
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
            match (shared_start(t), by_times) {
                (Some(k), true) => shared_start_by_cumulative_times(n, k, jac),
                (Some(k), false) => write_out_shared_start(n, k, jac),
                (None, true) => by_cumulative_times(n, jac, intervals),
                (None, false) => {}
            }
            // The term's entries of the matrix pair its variables: its span in the order.
            let places = jac.iter().map(|(v, _)| band_position(n, *v));
            let (lo, hi) = places.fold((usize::MAX, 0), |(lo, hi), p| (lo.min(p), hi.max(p)));
            band_width = band_width.max(hi.saturating_sub(lo));
            for (a, (va, da)) in jac.iter().enumerate() {
                for row in 0..m {
                    grad[*va] += da[row] * r0[row];
                }
                for (vb, db) in &jac[..=a] {
                    let s: f64 = (0..m).map(|row| da[row] * db[row]).sum();
                    matrix.add(*va, *vb, s);
                }
            }
        }
        band_width
    }
}

/// The diagonal of `JᵀJ` by the intervals, from `matrix`, by the cumulative times of an
/// `n`-pose band: interval `m` moves every time from `T_m` on, so its column of `J` is the sum
/// of theirs and its diagonal entry the sum of the matrix over the times `T_m ..= T_{n−2}` in
/// both indices (within the band, times at most two apart). Summed from the last interval back.
fn intervals_diagonal(matrix: &BandedMatrix, n: usize, out: &mut Vec<f64>) {
    let (first, times) = (pose_vars(n), n - 1);
    out.clear();
    out.resize(times, 0.0);
    let mut sum = 0.0;
    for m in (0..times).rev() {
        let a = first + m;
        let later: f64 = (m + 1..times.min(m + 3)).map(|q| matrix.get(first + q, a)).sum();
        sum += matrix.get(a, a) + 2.0 * later;
        out[m] = sum.max(0.0);
    }
}

/// Levenberg–Marquardt's damping by the intervals, `Λ = diag(λ·(d_m + 10⁻⁶) + 10⁻⁹)` over each
/// interval's diagonal entry `d_m` (and over the poses' own), written for the system by the
/// cumulative times: with `ΔT = D·δT` (`D` the differences, `ΔT_m = T_m − T_{m−1}`) the
/// damped system `(JᵀJ + Λ)·δΔT = −Jᵀr` by the intervals is `(J_TᵀJ_T + DᵀΛD)·δT = −J_Tᵀr`
/// by the times, and `DᵀΛD` is tridiagonal: `Λ_q + Λ_{q+1}` on `T_q`'s diagonal, `−Λ_{q+1}`
/// between `T_q` and `T_{q+1}`. So the step is the same and the matrix banded. Returns the
/// banded solver's diagonal map and couplings.
fn damping_by_intervals(
    n: usize,
    lambda: f64,
    interval_diagonal: &[f64],
) -> (impl Fn(usize, f64) -> f64 + '_, impl Iterator<Item = (usize, usize, f64)> + '_) {
    let (first, times) = (pose_vars(n), n - 1);
    let damping = move |diag: f64| lambda * (diag + 1e-6) + 1e-9;
    let of_interval = move |m: usize| damping(interval_diagonal[m]);
    let diagonal = move |v: usize, entry: f64| {
        if v < first {
            entry + damping(entry)
        } else {
            let q = v - first;
            entry + of_interval(q) + if q + 1 < times { of_interval(q + 1) } else { 0.0 }
        }
    };
    let couplings = (1..times).map(move |q| (first + q - 1, first + q, -of_interval(q)));
    (diagonal, couplings)
}

#[cfg(test)]
mod tests;
