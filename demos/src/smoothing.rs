//! Cubic smoothing splines (Reinsch 1967; Green & Silverman 1994, §2.3).
//!
//! Fits `g` minimising `Σ wᵢ (yᵢ − g(uᵢ))² + λ ∫ g''²`, with λ found by bisection so that the
//! weighted residual sum of squares equals `s` — the smoothing condition of scipy's
//! `UnivariateSpline(u, y, s=s)`. Repeated abscissae (allowed there) are merged into their mean
//! with the count as weight, which leaves the condition unchanged up to the within-group sum of
//! squares, subtracted from `s`. (FITPACK reaches that condition with adaptively placed knots;
//! the natural smoothing spline reaches it with a knot at every point. The two curves are close,
//! not identical.) When even a straight line has RSS ≤ s the line is returned.

/// The fitted values `g(uᵢ)` and second derivatives `γᵢ` at the knots (natural: γ₀ = γₙ₋₁ = 0).
#[derive(Clone, Debug)]
pub struct SmoothingSpline {
    knots: Vec<f64>,
    values: Vec<f64>,
    second: Vec<f64>,
}

impl SmoothingSpline {
    /// Fits `y` over non-decreasing `u` (at least 3 distinct values) to residual sum of squares `s`.
    pub fn fit(u: &[f64], y: &[f64], s: f64) -> Self {
        assert!(u.len() == y.len(), "as many u as y");
        // Merge repeated abscissae.
        let (mut uu, mut yy, mut ww) = (Vec::new(), Vec::new(), Vec::<f64>::new());
        let mut within = 0.0;
        let mut i = 0;
        while i < u.len() {
            let mut j = i;
            while j < u.len() && u[j] == u[i] {
                j += 1;
            }
            let mean = y[i..j].iter().sum::<f64>() / (j - i) as f64;
            within += y[i..j].iter().map(|v| (v - mean).powi(2)).sum::<f64>();
            uu.push(u[i]);
            yy.push(mean);
            ww.push((j - i) as f64);
            i = j;
        }
        assert!(uu.len() >= 3 && uu.windows(2).all(|w| w[0] < w[1]), "need ≥ 3 distinct, sorted abscissae");
        let (u, y, w, s) = (&uu[..], &yy[..], &ww[..], (s - within).max(0.0));
        let rss = |lambda: f64| {
            let (g, _) = solve(u, y, w, lambda);
            g.iter().zip(y).zip(w).map(|((a, b), wi)| wi * (a - b).powi(2)).sum::<f64>()
        };
        // RSS grows with λ from 0 (interpolation) towards the straight line's.
        let (mut lo, mut hi) = (-30.0f64, 30.0f64); // log10 λ
        if rss(10f64.powf(hi)) <= s {
            lo = hi;
        } else {
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if rss(10f64.powf(mid)) < s {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo < 1e-6 {
                    break;
                }
            }
        }
        let (values, second) = solve(u, y, w, 10f64.powf(lo));
        Self { knots: u.to_vec(), values, second }
    }

    /// Value at `t` (clamped to the knots' range).
    pub fn eval(&self, t: f64) -> f64 {
        let u = &self.knots;
        let n = u.len();
        let t = t.clamp(u[0], u[n - 1]);
        let i = match u.partition_point(|&k| k <= t) {
            0 => 0,
            p => (p - 1).min(n - 2),
        };
        let h = u[i + 1] - u[i];
        let (a, b) = (t - u[i], u[i + 1] - t);
        (b * self.values[i] + a * self.values[i + 1]) / h
            - a * b / 6.0 * ((1.0 + a / h) * self.second[i + 1] + (1.0 + b / h) * self.second[i])
    }

    /// Fitted values at the knots.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// `(g, γ)` for one λ: `(R + λ QᵀW⁻¹Q) γ = Qᵀ y`, `g = y − λ W⁻¹ Q γ` (a banded SPD system).
fn solve(u: &[f64], y: &[f64], w: &[f64], lambda: f64) -> (Vec<f64>, Vec<f64>) {
    let n = u.len();
    let m = n - 2;
    let h: Vec<f64> = u.windows(2).map(|w| w[1] - w[0]).collect();
    // Column j of Q (j = 0..m) has entries at rows j, j+1, j+2.
    let q = |j: usize| [1.0 / h[j], -1.0 / h[j] - 1.0 / h[j + 1], 1.0 / h[j + 1]];
    // Band of A = R + λ QᵀQ: diagonal, first and second super-diagonals.
    let mut d0 = vec![0.0; m];
    let mut d1 = vec![0.0; m];
    let mut d2 = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    for j in 0..m {
        let qj = q(j);
        d0[j] = (h[j] + h[j + 1]) / 3.0 + lambda * (0..3).map(|r| qj[r] * qj[r] / w[j + r]).sum::<f64>();
        rhs[j] = qj[0] * y[j] + qj[1] * y[j + 1] + qj[2] * y[j + 2];
        if j + 1 < m {
            let qk = q(j + 1);
            d1[j] = h[j + 1] / 6.0 + lambda * (qj[1] * qk[0] / w[j + 1] + qj[2] * qk[1] / w[j + 2]);
        }
        if j + 2 < m {
            let qk = q(j + 2);
            d2[j] = lambda * qj[2] * qk[0] / w[j + 2];
        }
    }
    let gamma_inner = banded_solve(&d0, &d1, &d2, &rhs);
    let mut second = vec![0.0; n];
    second[1..n - 1].copy_from_slice(&gamma_inner);
    let mut g = y.to_vec();
    for (j, gj) in gamma_inner.iter().enumerate() {
        for (r, qv) in q(j).iter().enumerate() {
            g[j + r] -= lambda * qv * gj / w[j + r];
        }
    }
    (g, second)
}

/// Solves a symmetric positive-definite pentadiagonal system by LDLᵀ.
fn banded_solve(d0: &[f64], d1: &[f64], d2: &[f64], b: &[f64]) -> Vec<f64> {
    let m = d0.len();
    let (mut d, mut l1, mut l2) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for i in 0..m {
        let mut di = d0[i];
        if i >= 1 {
            di -= l1[i - 1] * l1[i - 1] * d[i - 1];
        }
        if i >= 2 {
            di -= l2[i - 2] * l2[i - 2] * d[i - 2];
        }
        d[i] = di;
        if i + 1 < m {
            let mut v = d1[i];
            if i >= 1 {
                v -= l1[i - 1] * l2[i - 1] * d[i - 1];
            }
            l1[i] = v / di;
        }
        if i + 2 < m {
            l2[i] = d2[i] / di;
        }
    }
    let mut z = b.to_vec();
    for i in 0..m {
        if i >= 1 {
            z[i] -= l1[i - 1] * z[i - 1];
        }
        if i >= 2 {
            z[i] -= l2[i - 2] * z[i - 2];
        }
    }
    for i in 0..m {
        z[i] /= d[i];
    }
    for i in (0..m).rev() {
        if i + 1 < m {
            z[i] -= l1[i] * z[i + 1];
        }
        if i + 2 < m {
            z[i] -= l2[i] * z[i + 2];
        }
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_smoothing_interpolates_and_large_smoothing_is_a_line() {
        let u: Vec<f64> = (0..9).map(|i| i as f64).collect();
        let y: Vec<f64> = u.iter().map(|x| (x * 0.9).sin() * 3.0).collect();
        let exact = SmoothingSpline::fit(&u, &y, 1e-12);
        for (a, b) in exact.values().iter().zip(&y) {
            assert!((a - b).abs() < 1e-4);
        }
        let line_y: Vec<f64> = u.iter().map(|x| 2.0 * x - 1.0).collect();
        let line = SmoothingSpline::fit(&u, &line_y, 0.5);
        assert!((line.eval(3.5) - 6.0).abs() < 1e-6, "a line is its own smoothing spline");
    }

    #[test]
    fn meets_the_smoothing_condition() {
        let u: Vec<f64> = (0..40).map(|i| i as f64 / 39.0).collect();
        let y: Vec<f64> = (0..40).map(|i| if i < 20 { 0.0 } else { 5.0 }).collect();
        let s = 40.0;
        let fit = SmoothingSpline::fit(&u, &y, s);
        let rss: f64 = fit.values().iter().zip(&y).map(|(a, b)| (a - b).powi(2)).sum();
        assert!((rss - s).abs() < 1e-3 * s, "rss {rss}");
        // Smooth and monotone-ish across the step, within the data's range.
        assert!(fit.eval(0.0) > -1.0 && fit.eval(1.0) < 6.0);
        assert!(fit.eval(0.25) < fit.eval(0.5) && fit.eval(0.5) < fit.eval(0.75));
    }

    #[test]
    fn repeated_abscissae_are_merged_with_weights() {
        let u = [0.0, 1.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, 1.0, 3.0, 2.0, 3.0, 4.0];
        // Interpolating (s → within-group SS = 2): passes through the mean 2.0 at u = 1.
        let fit = SmoothingSpline::fit(&u, &y, 2.0 + 1e-12);
        assert!((fit.eval(1.0) - 2.0).abs() < 1e-4);
    }

    #[test]
    fn evaluates_the_natural_cubic_through_the_knots() {
        let u = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 1.0, 0.0, 1.0];
        let fit = SmoothingSpline::fit(&u, &y, 1e-12);
        for (x, v) in u.iter().zip(&y) {
            assert!((fit.eval(*x) - v).abs() < 1e-4);
        }
    }
}
