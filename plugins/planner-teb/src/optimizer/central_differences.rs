//! Each term's derivatives by central differences over the few variables it reads (the
//! default, [`Derivatives::CentralDifferences`]): every Francis-suite figure of TEB was
//! measured with them. The analytic Jacobian ([`super::jacobian`]) is the faster choice, and
//! its tests use these as the reference.
//!
//! [`Derivatives::CentralDifferences`]: crate::params::Derivatives::CentralDifferences

use super::{kinematics_residuals, Scene, Term};
use crate::band::Band;
use crate::variables::{get, pose_var, set};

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
        if let Term::Kinematics(k) = *t {
            return self.kinematics_differences(k, vars, band, step, jac);
        }
        let (mut rp, mut rm) = ([0.0; 2], [0.0; 2]);
        for &v in vars {
            let x = get(band, v);
            let h = step * x.abs().max(1.0);
            set(band, v, x + h);
            self.eval(t, band, &mut rp);
            set(band, v, x - h);
            self.eval(t, band, &mut rm);
            set(band, v, x);
            let d = [(rp[0] - rm[0]) / (2.0 * h), (rp[1] - rm[1]) / (2.0 * h)];
            if d[0] != 0.0 || d[1] != 0.0 {
                jac.push((v, d));
            }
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
        for &v in vars {
            let x = get(band, v);
            let h = step * x.abs().max(1.0);
            let at = |band: &mut Band, value: f64| {
                set(band, v, value);
                let a_trig = if heading_of(k) == Some(v) { trig(band, k) } else { start };
                let c_trig = if heading_of(k + 1) == Some(v) { trig(band, k + 1) } else { end };
                kinematics_residuals(self.p, band.poses[k], band.poses[k + 1], a_trig, c_trig)
            };
            let rp = at(band, x + h);
            let rm = at(band, x - h);
            set(band, v, x);
            let d = [(rp[0] - rm[0]) / (2.0 * h), (rp[1] - rm[1]) / (2.0 * h)];
            if d[0] != 0.0 || d[1] != 0.0 {
                jac.push((v, d));
            }
        }
    }
}
