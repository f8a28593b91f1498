//! Each term's derivatives by central differences over the few variables it reads (the
//! default, [`Derivatives::CentralDifferences`]): every Francis-suite figure of TEB was
//! measured with them. The analytic Jacobian ([`super::jacobian`]) is the faster choice, and
//! its tests use these as the reference.
//!
//! [`Derivatives::CentralDifferences`]: crate::params::Derivatives::CentralDifferences

use socnav_core::Vec2;

use super::{kinematics_residuals, travel_heading, Scene, Term};
use crate::band::Band;
use crate::variables::{get, pose_var, pose_vars, set};

/// The relative step the optimiser differences with (`step · max(|x|, 1)`).
pub(super) const DIFFERENCE_STEP: f64 = 1e-5;

impl Scene<'_> {
    /// Appends to `jac` term `t`'s derivatives with respect to `vars` (its variables) where
    /// not zero, each a central difference of relative step `step`; `band` is restored exactly.
    /// (A pedestrian term's first interval stands for every interval before its segment:
    /// [`super::shared_start`].)
    pub(super) fn central_differences(
        &self,
        t: &Term,
        vars: &[usize],
        band: &mut Band,
        step: f64,
        jac: &mut Vec<(usize, [f64; 2])>,
    ) {
        match *t {
            Term::Kinematics(k) => return self.kinematics_differences(k, vars, band, step, jac),
            Term::Velocity(_) | Term::Acceleration(_) | Term::StartAcceleration => {
                return self.motion_differences(t, vars, band, step, jac)
            }
            Term::Pedestrian(k, j, start_s) => {
                return self.pedestrian_differences(k, j, start_s, vars, band, step, jac)
            }
            _ => {}
        }
        differences_each(vars, band, step, jac, |band, _| {
            let mut r = [0.0; 2];
            self.eval(t, band, &mut r);
            r
        });
    }
}

/// For each variable `v` of `vars`, the central difference of `residuals(band, v)` with `v`
/// stepped by `± step · max(|x|, 1)`, appended to `jac` where not zero; `band` is restored
/// exactly.
fn differences_each(
    vars: &[usize],
    band: &mut Band,
    step: f64,
    jac: &mut Vec<(usize, [f64; 2])>,
    mut residuals: impl FnMut(&Band, usize) -> [f64; 2],
) {
    for &v in vars {
        let x = get(band, v);
        let h = step * x.abs().max(1.0);
        set(band, v, x + h);
        let rp = residuals(band, v);
        set(band, v, x - h);
        let rm = residuals(band, v);
        set(band, v, x);
        let d = [(rp[0] - rm[0]) / (2.0 * h), (rp[1] - rm[1]) / (2.0 * h)];
        if d[0] != 0.0 || d[1] != 0.0 {
            jac.push((v, d));
        }
    }
}

impl Scene<'_> {
    /// [`Scene::central_differences`] of the kinematics term on segment `k`, the same
    /// differences bit for bit with fewer sines: a heading's `(sin, cos)` is computed anew
    /// only where its own angle is the variable stepped.
    fn kinematics_differences(
        &self,
        k: usize,
        vars: &[usize],
        band: &mut Band,
        step: f64,
        jac: &mut Vec<(usize, [f64; 2])>,
    ) {
        let n = band.poses.len();
        let trig = |band: &Band, i: usize| band.poses[i].theta_rad.sin_cos();
        let (start, end) = (trig(band, k), trig(band, k + 1));
        let heading_of = |i: usize| pose_var(n, i, 2);
        differences_each(vars, band, step, jac, |band, v| {
            let a_trig = if heading_of(k) == Some(v) { trig(band, k) } else { start };
            let c_trig = if heading_of(k + 1) == Some(v) { trig(band, k + 1) } else { end };
            kinematics_residuals(self.p, band.poses[k], band.poses[k + 1], a_trig, c_trig)
        });
    }

    /// [`Scene::central_differences`] of a speed or acceleration term, the same differences
    /// bit for bit with fewer sines: a segment's travel heading is computed anew only where
    /// its own angle is the variable stepped.
    fn motion_differences(
        &self,
        t: &Term,
        vars: &[usize],
        band: &mut Band,
        step: f64,
        jac: &mut Vec<(usize, [f64; 2])>,
    ) {
        let n = band.poses.len();
        let first = match *t {
            Term::Velocity(k) | Term::Acceleration(k) => k,
            _ => 0,
        };
        let heading_at = |band: &Band, i: usize| travel_heading(band.poses[i], self.holonomic);
        let cached = [heading_at(band, first), heading_at(band, (first + 1).min(n - 1))];
        differences_each(vars, band, step, jac, |band, v| {
            let heading = |i: usize| {
                if pose_var(n, i, 2) == Some(v) {
                    heading_at(band, i)
                } else {
                    cached[i - first]
                }
            };
            let mut r = [0.0; 2];
            self.motion_residuals(t, band, heading, &mut r);
            r
        });
    }

    /// [`Scene::central_differences`] of a pedestrian term, the same differences bit for bit
    /// with fewer forecast readings: a step in a position leaves the segment's times, and so
    /// where the person is forecast then, as they are.
    #[allow(clippy::too_many_arguments)]
    fn pedestrian_differences(
        &self,
        k: usize,
        j: usize,
        start_s: Option<f64>,
        vars: &[usize],
        band: &mut Band,
        step: f64,
        jac: &mut Vec<(usize, [f64; 2])>,
    ) {
        let n = band.poses.len();
        let mut at_start: Option<(Vec2, Vec2)> = None;
        differences_each(vars, band, step, jac, |band, v| {
            let (a0, a1) = (band.poses[k].position, band.poses[k + 1].position);
            let fresh = || self.forecast_over(k, j, start_s, band);
            let r = if v >= pose_vars(n) {
                self.pedestrian_residual(j, a0, a1, fresh)
            } else {
                self.pedestrian_residual(j, a0, a1, || *at_start.get_or_insert_with(fresh))
            };
            [r, 0.0]
        });
    }
}
