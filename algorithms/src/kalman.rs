//! A constant-velocity Kalman filter in the plane (state `[x, y, vx, vy]`, white-noise
//! acceleration process model, position measurements): the estimator under track-based
//! perception and forecasting. Plain data, no allocation.

use socnav_core::Vec2;

/// 4 × 4 matrix, row-major.
pub type Mat4 = [[f64; 4]; 4];

/// Mean and covariance of one target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CvKalman {
    /// State `[x, y, vx, vy]` (m, m/s).
    pub x: [f64; 4],
    /// Covariance.
    pub p: Mat4,
}

impl CvKalman {
    /// A filter at `position` with `velocity`, position variance `pos_var_m2` and velocity
    /// variance `vel_var_m2_s2`.
    pub fn new(position: Vec2, velocity: Vec2, pos_var_m2: f64, vel_var_m2_s2: f64) -> Self {
        let mut p = [[0.0; 4]; 4];
        p[0][0] = pos_var_m2;
        p[1][1] = pos_var_m2;
        p[2][2] = vel_var_m2_s2;
        p[3][3] = vel_var_m2_s2;
        Self { x: [position.x, position.y, velocity.x, velocity.y], p }
    }

    /// Position estimate.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x[0], self.x[1])
    }

    /// Velocity estimate.
    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.x[2], self.x[3])
    }

    /// Position covariance, row-major 2 × 2.
    pub fn position_cov(&self) -> [f64; 4] {
        [self.p[0][0], self.p[0][1], self.p[1][0], self.p[1][1]]
    }

    /// √(largest eigenvalue) of the position covariance, m.
    pub fn position_sigma(&self) -> f64 {
        let (a, b, c) = (self.p[0][0], self.p[0][1], self.p[1][1]);
        let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        (0.5 * (a + c) + spread).max(0.0).sqrt()
    }

    /// Predicts `dt_s` ahead with acceleration noise of spectral density `q` ((m/s²)²).
    pub fn predict(&mut self, dt_s: f64, q: f64) {
        let dt = dt_s;
        let x = self.x;
        self.x = [x[0] + dt * x[2], x[1] + dt * x[3], x[2], x[3]];
        // P = F P Fᵀ + Q with F = [I dt·I; 0 I].
        let p = self.p;
        let mut fp = [[0.0; 4]; 4];
        for j in 0..4 {
            fp[0][j] = p[0][j] + dt * p[2][j];
            fp[1][j] = p[1][j] + dt * p[3][j];
            fp[2][j] = p[2][j];
            fp[3][j] = p[3][j];
        }
        let mut n = [[0.0; 4]; 4];
        for (i, row) in fp.iter().enumerate() {
            n[i][0] = row[0] + dt * row[2];
            n[i][1] = row[1] + dt * row[3];
            n[i][2] = row[2];
            n[i][3] = row[3];
        }
        let (dt2, dt3, dt4) = (dt * dt, dt * dt * dt, dt * dt * dt * dt);
        for a in 0..2 {
            n[a][a] += q * dt4 / 4.0;
            n[a][a + 2] += q * dt3 / 2.0;
            n[a + 2][a] += q * dt3 / 2.0;
            n[a + 2][a + 2] += q * dt2;
        }
        self.p = n;
    }

    /// Updates with a position measurement `z` of variance `r` (m²).
    pub fn update(&mut self, z: Vec2, r: f64) {
        let p = self.p;
        let s = [[p[0][0] + r, p[0][1]], [p[1][0], p[1][1] + r]];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        if det.abs() < 1e-12 {
            return;
        }
        let si = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
        let mut k = [[0.0; 2]; 4];
        for (i, row) in k.iter_mut().enumerate() {
            for (j, kij) in row.iter_mut().enumerate() {
                *kij = p[i][0] * si[0][j] + p[i][1] * si[1][j];
            }
        }
        let innovation = [z.x - self.x[0], z.y - self.x[1]];
        for (i, row) in k.iter().enumerate() {
            self.x[i] += row[0] * innovation[0] + row[1] * innovation[1];
        }
        let mut n = p;
        for i in 0..4 {
            for j in 0..4 {
                n[i][j] -= k[i][0] * p[0][j] + k[i][1] * p[1][j];
            }
        }
        self.p = n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_on_a_constant_velocity_target() {
        let mut f = CvKalman::new(Vec2::ZERO, Vec2::ZERO, 0.01, 1.0);
        for k in 1..=50 {
            f.predict(0.1, 0.25);
            f.update(Vec2::new(0.1 * k as f64 * 1.5, 0.0), 0.01);
        }
        assert!((f.velocity().x - 1.5).abs() < 0.05 && f.velocity().y.abs() < 0.05, "{f:?}");
        let before = f.position_sigma();
        f.predict(2.0, 0.25);
        assert!(f.position_sigma() > before, "uncertainty grows without measurements");
    }
}
