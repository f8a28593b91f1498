//! The timed elastic band: poses with time intervals between them, its initialisation along
//! the local plan, homotopy variants, and resizing by `dt_ref` / `dt_hysteresis`.

use socnav_core::{normalize_angle, LocalPlan, Pose2, Vec2};

/// Poses `poses[0..n]` (the first is the robot, the last the local goal) and the time
/// `dts[k]` between poses `k` and `k + 1`.
#[derive(Debug, Default, PartialEq)]
pub struct Band {
    /// The poses.
    pub poses: Vec<Pose2>,
    /// Time intervals, s (`poses.len() − 1` of them).
    pub dts: Vec<f64>,
}

impl Clone for Band {
    fn clone(&self) -> Self {
        Self { poses: self.poses.clone(), dts: self.dts.clone() }
    }

    /// Into this band's memory (the derived `clone_from` would allocate a whole new band: the
    /// optimiser copies its trial band every step).
    fn clone_from(&mut self, source: &Self) {
        self.poses.clone_from(&source.poses);
        self.dts.clone_from(&source.dts);
    }
}

impl Band {
    /// Time from the start to pose `i`, s.
    pub fn time_of(&self, i: usize) -> f64 {
        self.dts[..i].iter().sum()
    }

    /// The whole band's duration, s.
    pub fn duration(&self) -> f64 {
        self.dts.iter().sum()
    }

    /// Makes this band (in its own memory) one through `path` (robot first), one pose every
    /// `ds` metres, timed at `speed`, `min..=max` poses.
    #[allow(clippy::too_many_arguments)]
    pub fn set_along(
        &mut self,
        path: &[Vec2],
        start_heading: f64,
        goal_heading: f64,
        ds: f64,
        speed: f64,
        min: usize,
        max: usize,
    ) {
        let length: f64 = path.windows(2).map(|w| w[0].distance(w[1])).sum();
        let n = ((length / ds).ceil() as usize + 1).clamp(min, max);
        let poses = &mut self.poses;
        poses.clear();
        for k in 0..n {
            let s = length * k as f64 / (n - 1) as f64;
            poses.push(Pose2 { position: point_at(path, s), theta_rad: 0.0 });
        }
        for k in 0..n {
            let heading = if k == 0 {
                start_heading
            } else if k == n - 1 {
                goal_heading
            } else {
                (poses[k + 1].position - poses[k - 1].position).angle()
            };
            poses[k].theta_rad = normalize_angle(heading);
        }
        let seg = (length / (n - 1) as f64).max(1e-3);
        self.dts.clear();
        self.dts.resize(n - 1, (seg / speed).max(0.05));
    }

    /// Writes into `b` (its memory) this band with the poses after the first moved sideways
    /// by up to `offset` (a bump centred at `at`, m along the band), for a band passing on the
    /// other side of something.
    pub fn bent_into(&self, at: f64, offset: f64, width: f64, b: &mut Band) {
        b.clone_from(self);
        let n = b.poses.len();
        let mut s = 0.0;
        for k in 1..n {
            s += self.poses[k].position.distance(self.poses[k - 1].position);
            let dir = (self.poses[k.min(n - 1)].position - self.poses[k - 1].position).normalized_or_zero();
            let w = (-((s - at) / width).powi(2)).exp();
            b.poses[k].position += dir.perp() * (offset * w);
        }
        for k in 1..n - 1 {
            b.poses[k].theta_rad = (b.poses[k + 1].position - b.poses[k - 1].position).angle();
        }
    }

    /// TEB's `autoResize`: splits intervals longer than `dt_ref + hysteresis`, merges those
    /// shorter than `dt_ref − hysteresis`, within `min..=max` poses.
    pub fn resize(&mut self, dt_ref: f64, hysteresis: f64, min: usize, max: usize) {
        let mut k = 0;
        while k < self.dts.len() {
            if self.dts[k] > dt_ref + hysteresis && self.poses.len() < max {
                let (a, b) = (self.poses[k], self.poses[k + 1]);
                let mid = Pose2 {
                    position: a.position.lerp(b.position, 0.5),
                    theta_rad: normalize_angle(
                        a.theta_rad + 0.5 * normalize_angle(b.theta_rad - a.theta_rad),
                    ),
                };
                self.poses.insert(k + 1, mid);
                let half = self.dts[k] * 0.5;
                self.dts[k] = half;
                self.dts.insert(k + 1, half);
                k += 2;
            } else if self.dts[k] < dt_ref - hysteresis && self.poses.len() > min && k + 2 < self.poses.len()
            {
                self.poses.remove(k + 1);
                let merged = self.dts[k] + self.dts[k + 1];
                self.dts[k] = merged;
                self.dts.remove(k + 1);
            } else {
                k += 1;
            }
        }
    }
}

/// The point `s` metres along a polyline (clamped to its ends).
pub fn point_at(path: &[Vec2], s: f64) -> Vec2 {
    let mut left = s.max(0.0);
    for w in path.windows(2) {
        let len = w[0].distance(w[1]);
        if left <= len && len > 0.0 {
            return w[0].lerp(w[1], left / len);
        }
        left -= len;
    }
    *path.last().unwrap_or(&Vec2::ZERO)
}

/// The local plan's path from the robot, cut at `lookahead` metres.
pub fn plan_path(start: Vec2, plan: &LocalPlan, goal: Vec2, lookahead: f64, out: &mut Vec<Vec2>) {
    out.clear();
    out.push(start);
    let mut length = 0.0;
    // The plan's points, or the goal alone when there is no plan (no list built for either).
    let goal_alone = (plan.count == 0).then_some(goal);
    for p in goal_alone.into_iter().chain(plan.as_slice().iter().map(|p| p.position)) {
        let last = *out.last().expect("has the start");
        let d = last.distance(p);
        if d < 1e-6 {
            continue;
        }
        if length + d >= lookahead {
            out.push(last.lerp(p, (lookahead - length) / d));
            return;
        }
        length += d;
        out.push(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_along_a_line_and_resizing() {
        let path = [Vec2::ZERO, Vec2::new(3.0, 0.0)];
        let mut b = Band::default();
        b.set_along(&path, 0.0, 0.0, 0.3, 0.4, 3, 40);
        assert_eq!(b.poses.len(), 11);
        assert!((b.duration() - 7.5).abs() < 1e-9);
        b.dts.iter_mut().for_each(|dt| *dt = 1.0);
        b.resize(0.3, 0.1, 3, 40);
        assert!(b.dts.iter().all(|dt| *dt <= 0.5 + 1e-9) || b.poses.len() == 40);
        let mut c = Band::default();
        c.set_along(&path, 0.0, 0.0, 0.3, 0.4, 3, 40);
        c.dts.iter_mut().for_each(|dt| *dt = 0.05);
        c.resize(0.3, 0.1, 3, 40);
        assert!(c.poses.len() < 11 && c.poses.len() >= 3);
        assert_eq!(c.poses.last().unwrap().position, Vec2::new(3.0, 0.0));
    }
}
