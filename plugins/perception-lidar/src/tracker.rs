//! Multi-target tracking of person detections: a constant-velocity Kalman filter per track,
//! global-nearest-neighbour association inside a gate, and a track lifecycle — born
//! tentative, confirmed after `confirm_hits` hits, coasting on its prediction while missed,
//! deleted after `max_missed` consecutive misses — or after `max_missed_hidden` while its
//! predicted place is hidden from the lidar (someone or something nearer blocks every beam
//! to it, [`crate::occlusion`]): a person walking behind another is still there, and the
//! filter's covariance grows with every coasted tick, so the forecaster is told how unsure
//! the track has become.
//!
//! Association: every (track, detection) pair whose predicted distance is inside the track's
//! gate — `gate_m`, widened to 3σ of its predicted position up to `max_gate_m`, so a track
//! that coasted through an occlusion is found again where it reappears — is a candidate;
//! pairs are taken cheapest first (ties by index), each track and detection at most once
//! (global nearest neighbour). Unmatched detections start tentative tracks.

use socnav_algorithms::kalman::CvKalman;
use socnav_core::{TrackedAgent, Tracks, MAX_AGENTS};

use crate::params::LidarParams;
use crate::segmentation::Detection;

/// One track's filter and bookkeeping.
#[derive(Clone, Copy, Debug)]
pub struct Track {
    /// Identity.
    pub id: u32,
    /// The filter.
    pub filter: CvKalman,
    /// Hits so far.
    pub hits: u32,
    /// Consecutive misses.
    pub missed: u32,
    /// Confirmed (reported).
    pub confirmed: bool,
}

/// The tracker.
pub struct Tracker {
    tracks: Vec<Track>,
    next_id: u32,
    last_time_s: Option<f64>,
    pairs: Vec<(f64, usize, usize)>,
    detection_used: Vec<bool>,
    track_used: Vec<bool>,
}

impl Default for Tracker {
    fn default() -> Self {
        Self {
            tracks: Vec::with_capacity(2 * MAX_AGENTS),
            next_id: 1,
            last_time_s: None,
            pairs: Vec::with_capacity(4 * MAX_AGENTS * MAX_AGENTS),
            detection_used: Vec::with_capacity(4 * MAX_AGENTS),
            track_used: Vec::with_capacity(2 * MAX_AGENTS),
        }
    }
}

impl Tracker {
    /// Forgets every track.
    pub fn reset(&mut self) {
        self.tracks.clear();
        self.next_id = 1;
        self.last_time_s = None;
    }

    /// The live tracks (tentative ones included).
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Advances every track to `time_s`, associates `detections`, and writes the confirmed
    /// tracks into `out`. `hidden(q)` says whether a person at `q` would be hidden from this
    /// scan (see [`crate::occlusion::hidden`]).
    pub fn step(
        &mut self,
        p: &LidarParams,
        time_s: f64,
        detections: &[Detection],
        hidden: impl Fn(socnav_core::Vec2) -> bool,
        out: &mut Tracks,
    ) {
        let dt = self.last_time_s.map_or(0.0, |t| (time_s - t).max(0.0));
        self.last_time_s = Some(time_s);
        let q = p.accel_std_mps2 * p.accel_std_mps2;
        let r = p.measurement_std_m * p.measurement_std_m;
        if dt > 0.0 {
            for t in &mut self.tracks {
                t.filter.predict(dt, q);
            }
        }
        // Global nearest neighbour inside the gate.
        self.pairs.clear();
        for (ti, t) in self.tracks.iter().enumerate() {
            let gate = p.gate_m.max((3.0 * t.filter.position_sigma()).min(p.max_gate_m));
            for (di, d) in detections.iter().enumerate() {
                let dist = d.position.distance(t.filter.position());
                if dist <= gate {
                    self.pairs.push((dist, ti, di));
                }
            }
        }
        self.pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        self.track_used.clear();
        self.track_used.resize(self.tracks.len(), false);
        self.detection_used.clear();
        self.detection_used.resize(detections.len(), false);
        for &(_, ti, di) in &self.pairs {
            if self.track_used[ti] || self.detection_used[di] {
                continue;
            }
            self.track_used[ti] = true;
            self.detection_used[di] = true;
            let t = &mut self.tracks[ti];
            t.filter.update(detections[di].position, r);
            t.hits += 1;
            t.missed = 0;
            if t.hits >= p.confirm_hits {
                t.confirmed = true;
            }
        }
        for (ti, t) in self.tracks.iter_mut().enumerate() {
            if !self.track_used[ti] {
                t.missed += 1;
            }
        }
        // Tentative tracks die at their first miss; confirmed ones coast up to max_missed, or
        // up to max_missed_hidden while their predicted place is hidden.
        self.tracks.retain(|t| {
            if !t.confirmed {
                t.missed == 0
            } else {
                t.missed <= p.max_missed || (t.missed <= p.max_missed_hidden && hidden(t.filter.position()))
            }
        });
        for (di, d) in detections.iter().enumerate() {
            if self.detection_used[di] || self.tracks.len() >= 2 * MAX_AGENTS {
                continue;
            }
            let v0 = 1.0; // prior velocity variance, (m/s)²
            self.tracks.push(Track {
                id: self.next_id,
                filter: CvKalman::new(d.position, socnav_core::Vec2::ZERO, r, v0),
                hits: 1,
                missed: 0,
                confirmed: p.confirm_hits <= 1,
            });
            self.next_id += 1;
        }
        out.clear();
        out.time_s = time_s;
        for t in self.tracks.iter().filter(|t| t.confirmed) {
            let agent = TrackedAgent {
                id: t.id,
                _reserved: 0,
                position: t.filter.position(),
                velocity: t.filter.velocity(),
                radius_m: p.person_radius_m,
                position_cov_m2: t.filter.position_cov(),
            };
            if out.push(agent).is_err() {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::Vec2;

    #[test]
    fn a_walker_is_confirmed_and_its_velocity_estimated() {
        let p = LidarParams::default();
        let mut tr = Tracker::default();
        let mut out = Tracks::EMPTY;
        for k in 0..30 {
            let t = k as f64 * 0.1;
            tr.step(
                &p,
                t,
                &[Detection { position: Vec2::new(t * 1.2, 1.0), points: 5 }],
                |_| false,
                &mut out,
            );
            if k < 2 {
                assert!(out.is_empty(), "tentative tracks are not reported");
            }
        }
        assert_eq!(out.len(), 1);
        let a = out.as_slice()[0];
        assert!((a.velocity.x - 1.2).abs() < 0.1 && a.velocity.y.abs() < 0.1, "{a:?}");
        assert!(a.position_cov_m2[0] > 0.0 && a.position_cov_m2[0] < 0.05);
    }

    #[test]
    fn an_occluded_track_coasts_then_dies_and_ids_are_kept() {
        let p = LidarParams::default();
        let mut tr = Tracker::default();
        let mut out = Tracks::EMPTY;
        let det = |t: f64| [Detection { position: Vec2::new(t, 0.0), points: 4 }];
        for k in 0..10 {
            tr.step(&p, k as f64 * 0.1, &det(k as f64 * 0.1), |_| false, &mut out);
        }
        let id = out.as_slice()[0].id;
        for k in 10..13 {
            tr.step(&p, k as f64 * 0.1, &[], |_| false, &mut out);
            assert_eq!(out.len(), 1, "coasting through a short occlusion");
        }
        tr.step(&p, 1.3, &det(1.3), |_| false, &mut out);
        assert_eq!(out.as_slice()[0].id, id, "same identity after the occlusion");
        for k in 14..30 {
            tr.step(&p, k as f64 * 0.1, &[], |_| false, &mut out);
        }
        assert!(out.is_empty(), "deleted after max_missed");
    }

    #[test]
    fn a_hidden_track_coasts_longer_with_growing_sigma_and_is_found_again_far_off() {
        let p = LidarParams::default();
        let mut tr = Tracker::default();
        let mut out = Tracks::EMPTY;
        let det = |t: f64| [Detection { position: Vec2::new(t, 0.0), points: 4 }];
        for k in 0..10 {
            tr.step(&p, k as f64 * 0.1, &det(k as f64 * 0.1), |_| false, &mut out);
        }
        let id = out.as_slice()[0].id;
        let sigma = |out: &Tracks| out.as_slice()[0].position_cov_m2[0].sqrt();
        let before = sigma(&out);
        // Walking on at 1 m/s behind someone for 2 s: seen nowhere, hidden throughout.
        for k in 10..30 {
            tr.step(&p, k as f64 * 0.1, &[], |_| true, &mut out);
            assert_eq!(out.len(), 1, "coasting while hidden, tick {k}");
        }
        assert!(sigma(&out) > 3.0 * before, "{} vs {before}", sigma(&out));
        // It reappears 1.3 m from where it was hidden, a little off its prediction.
        tr.step(&p, 3.0, &[Detection { position: Vec2::new(3.2, 0.3), points: 4 }], |_| false, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out.as_slice()[0].id, id, "the same person, re-identified");
        // Missed where it could have been seen: gone after max_missed, hidden or not before.
        for k in 31..31 + p.max_missed as usize + 1 {
            tr.step(&p, k as f64 * 0.1, &[], |_| false, &mut out);
        }
        assert!(out.is_empty());
    }
}
