//! Per-track position history, resampled to the model's step.
//!
//! Each tick appends the track's position; [`TrackHistory::resample`] reads the positions at
//! `now − (n−1−k)·step_s` for `k = 0…n−1` by linear interpolation between ticks, so a model
//! trained at 0.4 s works at any tick rate. A history covers `n − 1` steps plus one tick; older
//! samples are dropped. A track unseen for longer than `forget_after_s` starts over.

use std::collections::VecDeque;

use socnav_core::Vec2;

/// The recent positions of one track.
#[derive(Clone, Debug)]
pub struct TrackHistory {
    samples: VecDeque<(f64, Vec2)>,
    /// Last tick this track was seen.
    pub last_seen_s: f64,
}

impl Default for TrackHistory {
    /// An empty history without room (allocates nothing).
    fn default() -> Self {
        Self::with_capacity(0)
    }
}

impl TrackHistory {
    /// An empty history with room for `capacity` ticks.
    pub fn with_capacity(capacity: usize) -> Self {
        Self { samples: VecDeque::with_capacity(capacity), last_seen_s: f64::NEG_INFINITY }
    }

    /// Empties the history, keeping its buffer (for another track).
    pub fn clear(&mut self) {
        self.samples.clear();
        self.last_seen_s = f64::NEG_INFINITY;
    }

    /// Appends a tick, dropping samples older than `span_s` before it (keeping one older
    /// sample so that the oldest resampled instant can be interpolated).
    pub fn push(&mut self, time_s: f64, position: Vec2, span_s: f64) {
        if self.samples.back().is_some_and(|&(t, _)| time_s <= t) {
            // Same or older stamp (a repeated tick): replace the latest.
            self.samples.pop_back();
        }
        self.samples.push_back((time_s, position));
        self.last_seen_s = time_s;
        let oldest_needed_s = time_s - span_s;
        while self.samples.len() > 2 && self.samples[1].0 <= oldest_needed_s {
            self.samples.pop_front();
        }
    }

    /// Seconds of history held.
    pub fn span_s(&self) -> f64 {
        match (self.samples.front(), self.samples.back()) {
            (Some(a), Some(b)) => b.0 - a.0,
            _ => 0.0,
        }
    }

    /// Whether `n` points `step_s` apart ending now can be read (with a tolerance of 1 ms for
    /// tick jitter).
    pub fn covers(&self, n: usize, step_s: f64) -> bool {
        !self.samples.is_empty() && self.span_s() + 1e-3 >= (n - 1) as f64 * step_s
    }

    /// Writes `out.len()` positions `step_s` apart, the last at the latest sample. Instants
    /// before the first sample take the first sample's position.
    pub fn resample(&self, step_s: f64, out: &mut [Vec2]) {
        let Some(&(now_s, _)) = self.samples.back() else { return };
        let n = out.len();
        let mut j = 0; // samples[j].0 <= t < samples[j + 1].0
        for (k, slot) in out.iter_mut().enumerate() {
            let t = now_s - (n - 1 - k) as f64 * step_s;
            while j + 1 < self.samples.len() && self.samples[j + 1].0 <= t {
                j += 1;
            }
            let (t0, p0) = self.samples[j];
            *slot = match self.samples.get(j + 1) {
                Some(&(t1, p1)) if t > t0 => p0 + (p1 - p0) * ((t - t0) / (t1 - t0)),
                _ => p0,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resamples_a_10_hz_walk_at_0_4_s() {
        let mut h = TrackHistory::with_capacity(40);
        for i in 0..=40 {
            let t = i as f64 * 0.1;
            h.push(t, Vec2::new(2.0 * t, 1.0), 2.8);
        }
        assert!(h.covers(8, 0.4));
        let mut out = [Vec2::ZERO; 8];
        h.resample(0.4, &mut out);
        for (k, p) in out.iter().enumerate() {
            let t = 4.0 - (7 - k) as f64 * 0.4;
            assert!((p.x - 2.0 * t).abs() < 1e-9 && (p.y - 1.0).abs() < 1e-12, "{k}: {p:?}");
        }
        // 2.8 s of span (plus one older sample), not the whole walk.
        assert!(h.span_s() < 3.0 && h.span_s() >= 2.8 - 1e-9);
    }

    #[test]
    fn short_history_does_not_cover() {
        let mut h = TrackHistory::with_capacity(8);
        for i in 0..20 {
            h.push(i as f64 * 0.1, Vec2::ZERO, 2.8);
        }
        assert!(!h.covers(8, 0.4), "1.9 s of history cannot give 8 points 0.4 s apart");
    }

    #[test]
    fn interpolates_between_uneven_ticks() {
        let mut h = TrackHistory::with_capacity(8);
        h.push(0.0, Vec2::new(0.0, 0.0), 10.0);
        h.push(0.3, Vec2::new(3.0, 0.0), 10.0);
        h.push(1.0, Vec2::new(3.0, 7.0), 10.0);
        let mut out = [Vec2::ZERO; 3];
        h.resample(0.4, &mut out); // t = 0.2, 0.6, 1.0
        assert!((out[0] - Vec2::new(2.0, 0.0)).norm() < 1e-9);
        assert!((out[1] - Vec2::new(3.0, 3.0)).norm() < 1e-9);
        assert_eq!(out[2], Vec2::new(3.0, 7.0));
    }
}
