//! Social demonstrations from real people: in ETH/UCY, each pedestrian in turn is the "robot".
//!
//! For a walker at frame `j` of a recording (present at `j − 1` and at the 12 frames after `j`):
//! its frame is its position with +x along its last displacement (towards its goal when it
//! stands still); its goal is where its track ends (at least `min_goal_m` away, else the sample
//! is skipped); its path is its positions over the next 4.8 s (13 points, `t = k/12`), in that
//! frame. The CNP is conditioned on where the walker was 0.4 s before (t = −1/12, its velocity),
//! the start (t = 0) and the goal; where the walker is at
//! t = 1 is what it learns, so how people bend around each other on the way to a goal is in the
//! data (with the goal 4.8 s ahead, the maneuver would already be in the goal). Everybody else
//! present at `j` is drawn into the image where they are (channel 1) and, with `forecasts`, at
//! their constant-velocity forecasts over 4.8 s with fading intensity (channel 2). The walker's
//! own constant-velocity path is kept, to score the CNP against it.

use std::collections::HashMap;

use socnav_core::Vec2;
use socnav_datasets::{Recording, PRED_LEN, STEP_S};
use socnav_social_cnp::image::{fade, render, EgoFrame, ImageGeometry, Mark, CHANNELS};

/// Points per social path: now and the 12 frames after.
pub const POINTS: usize = PRED_LEN + 1;
/// Time the path spans, s.
pub const HORIZON_S: f64 = PRED_LEN as f64 * STEP_S;
/// Radius drawn for ETH/UCY people (not in the data), m.
pub const PERSON_RADIUS_M: f64 = 0.3;
/// People in the vector variant's input (the nearest first).
pub const NEAREST_PEOPLE: usize = 8;

/// One walker's demonstration.
#[derive(Clone, Debug)]
pub struct SocialDemo {
    /// The CNP image.
    pub image: Vec<f32>,
    /// Its path in its own frame, `POINTS` points, m.
    pub path: Vec<[f64; 2]>,
    /// Where its track ends, in its frame, m.
    pub goal: [f64; 2],
    /// Where it was one frame (0.4 s) before, in its frame, m: its velocity, as a context point.
    pub previous: [f64; 2],
    /// Constant velocity's path in the same frame, m.
    pub cv_path: Vec<[f64; 2]>,
    /// The vector variant's input: the `NEAREST_PEOPLE` nearest others, `(x, y, vx, vy, 1)` in
    /// the walker's frame (m, m/s), zeros where there are fewer.
    pub people: Vec<f32>,
}

/// Per pedestrian: `(frame index, position)` in frame order.
fn tracks(rec: &Recording) -> HashMap<u64, Vec<(usize, Vec2)>> {
    let mut out: HashMap<u64, Vec<(usize, Vec2)>> = HashMap::new();
    for (j, rows) in rec.frames().iter().enumerate() {
        for &(ped, [x, y]) in rows {
            out.entry(ped).or_default().push((j, Vec2::new(x, y)));
        }
    }
    out
}

/// The frame of a walker at `now` that moved from `prev`, heading for `goal`.
pub fn walker_frame(prev: Vec2, now: Vec2, goal: Vec2) -> EgoFrame {
    let (v, to_goal) = (now - prev, goal - now);
    let heading = if v.norm() > 0.02 {
        v.y.atan2(v.x)
    } else if to_goal.norm() > 0.02 {
        to_goal.y.atan2(to_goal.x)
    } else {
        0.0
    };
    EgoFrame::new(now, heading)
}

/// Every `stride`-th walker-instant of `rec` (in pedestrian-id, then frame order).
pub fn demos(
    rec: &Recording,
    geometry: &ImageGeometry,
    forecasts: bool,
    stride: usize,
    min_goal_m: f64,
) -> Vec<SocialDemo> {
    let tracks = tracks(rec);
    let mut ids: Vec<u64> = tracks.keys().copied().collect();
    ids.sort_unstable();
    // Position of every pedestrian at each frame index, for drawing the others.
    let position_at = |ped: u64, j: usize| -> Option<Vec2> {
        let t = &tracks[&ped];
        t.binary_search_by_key(&j, |(k, _)| *k).ok().map(|i| t[i].1)
    };
    let mut out = Vec::new();
    let mut counter = 0usize;
    for &id in &ids {
        let track = &tracks[&id];
        let goal_world = track.last().expect("tracks are not empty").1;
        for i in 1..track.len().saturating_sub(PRED_LEN) {
            // Consecutive frame indices from i − 1 to i + 12.
            if track[i + PRED_LEN].0 != track[i - 1].0 + PRED_LEN + 1 {
                continue;
            }
            let (j, now) = track[i];
            if now.distance(goal_world) < min_goal_m {
                continue;
            }
            counter += 1;
            if (counter - 1) % stride != 0 {
                continue;
            }
            let prev = track[i - 1].1;
            let frame = walker_frame(prev, now, goal_world);
            let to = |p: Vec2| {
                let q = frame.to_ego(p);
                [q.x, q.y]
            };
            let path = (0..POINTS).map(|k| to(track[i + k].1)).collect();
            let v = now - prev;
            let cv_path = (0..POINTS).map(|k| to(now + v * k as f64)).collect();
            let others: Vec<(Vec2, Vec2)> = rec.frames()[j]
                .iter()
                .filter(|(ped, _)| *ped != id)
                .map(|&(ped, [x, y])| {
                    let p = Vec2::new(x, y);
                    let v = if j > 0 {
                        position_at(ped, j - 1).map_or(Vec2::ZERO, |q| p - q)
                    } else {
                        Vec2::ZERO
                    };
                    (p, v)
                })
                .collect();
            let people =
                others.iter().map(|(p, _)| Mark { position: *p, radius_m: PERSON_RADIUS_M, intensity: 1.0 });
            let predicted: Vec<Mark> = if forecasts {
                others
                    .iter()
                    .flat_map(|(p, v)| {
                        (1..=PRED_LEN).map(move |k| Mark {
                            position: *p + *v * k as f64,
                            radius_m: PERSON_RADIUS_M,
                            intensity: fade(k as f64 * STEP_S, HORIZON_S),
                        })
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let mut image = vec![0.0; CHANNELS * geometry.side * geometry.side];
            render(geometry, &frame, None, people, predicted, &mut image);
            let mut nearest: Vec<&(Vec2, Vec2)> = others.iter().collect();
            nearest.sort_by(|a, b| a.0.distance(now).total_cmp(&b.0.distance(now)));
            let mut people = vec![0.0f32; 5 * NEAREST_PEOPLE];
            for (slot, (p, v)) in people.chunks_exact_mut(5).zip(nearest) {
                let (q, w) = (frame.to_ego(*p), frame.to_ego(now + *v / STEP_S));
                slot.copy_from_slice(&[q.x as f32, q.y as f32, w.x as f32, w.y as f32, 1.0]);
            }
            out.push(SocialDemo { image, path, goal: to(goal_world), previous: to(prev), cv_path, people });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn a_walker_sees_its_path_its_goal_and_the_others() {
        // Ped 1 walks +x at 0.5 m per frame for 30 frames; ped 2 stands 1 m ahead of it,
        // 2 m to its left, at frame 7.
        let mut text = String::new();
        for f in 0..30 {
            text.push_str(&format!("{}\t1\t{}\t0.0\n", f * 10, 0.5 * f as f64));
            text.push_str(&format!("{}\t2\t4.5\t2.0\n", f * 10));
        }
        let rec = Recording::parse(&text, Path::new("t.txt")).unwrap();
        let all = demos(&rec, &ImageGeometry::default(), true, 1, 1.0);
        // Ped 1: frames 1..=17 have a previous frame and 12 after; ped 2 stands at its goal.
        assert_eq!(all.len(), 17);
        let d = &all[6]; // now = frame 7, at x = 3.5
        assert_eq!(d.path[0], [0.0, 0.0]);
        assert!((d.path[12][0] - 6.0).abs() < 1e-9 && d.path[12][1].abs() < 1e-9);
        assert!((d.goal[0] - (14.5 - 3.5)).abs() < 1e-9);
        assert!((d.previous[0] + 0.5).abs() < 1e-9 && d.previous[1].abs() < 1e-9);
        // The one other person, 1 m ahead, 2 m left, standing; then zeros.
        assert_eq!(&d.people[..5], &[1.0, 2.0, 0.0, 0.0, 1.0]);
        assert!(d.people[5..].iter().all(|v| *v == 0.0));
        assert_eq!(d.path, d.cv_path);
        let n = 32;
        let now_plane = &d.image[n * n..2 * n * n];
        assert!((0..n).any(|ix| now_plane[20 * n + ix] == 1.0), "the other person, 2 m to the left");
        // Standing still: its forecast is drawn where it stands.
        assert!(d.image[2 * n * n..].iter().sum::<f32>() > 0.0);
        assert_eq!(
            demos(&rec, &ImageGeometry::default(), false, 1, 1.0)[6].image[2 * n * n..].iter().sum::<f32>(),
            0.0
        );
        assert_eq!(demos(&rec, &ImageGeometry::default(), true, 4, 1.0).len(), 5);
    }
}
