//! Replayed people: pedestrians that follow recorded ETH/UCY tracks (`frame ped x y`, frames
//! 0.4 s apart, metres), interpolated linearly to the simulator's step — the robot among real
//! people, as SocNavBench does.
//!
//! `[pedestrians.replay]` names the file (relative to the scenario file). Each episode starts at
//! a time of the recording drawn from its seed; everyone whose track overlaps the episode walks
//! it, appearing where their track begins and leaving where it ends. Pure replay ignores the
//! robot (people walk through it, as in every replay benchmark); with `reactive_within_m > 0` a
//! person who comes that close to a visible robot hands over to the crowd model (ORCA or SFM)
//! and walks on to where their track ends, at their recorded mean speed ("reactive replay").
//! With `robot_across` (the default) the robot's start and goal are drawn across the recorded
//! scene per seed: opposite ends of the people's extent along its longer side.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use socnav_core::Vec2;

/// Time between the recording's frames, s.
pub const FRAME_S: f64 = socnav_datasets::eth_ucy::STEP_S;

/// `[pedestrians.replay]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReplaySpec {
    /// The ETH/UCY file, relative to the scenario file.
    pub data: String,
    /// 0: people follow their tracks whatever the robot does; > 0: within this distance of a
    /// visible robot a person switches to the crowd model, m.
    #[serde(default)]
    pub reactive_within_m: f64,
    /// Draw the robot's start and goal across the recorded scene per seed (else `[robot]`'s).
    #[serde(default = "yes")]
    pub robot_across: bool,
    /// The tracks, read when the scenario is loaded (not a TOML key).
    #[serde(skip)]
    pub tracks: LoadedTracks,
}

fn yes() -> bool {
    true
}

/// The tracks of a replay file, shared by every episode (its `Debug` prints a summary).
#[derive(Clone, Default, PartialEq)]
pub struct LoadedTracks(pub Option<Arc<ReplayTracks>>);

impl std::fmt::Debug for LoadedTracks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(t) => {
                write!(f, "{} tracks over {:.1} s from {}", t.tracks.len(), t.duration_s, t.file.display())
            }
            None => f.write_str("not loaded"),
        }
    }
}

/// One recorded person: `(t_s, position)`, in time order, at least two points.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// `(time from the recording's first frame, position)`.
    pub points: Vec<(f64, Vec2)>,
}

impl Track {
    /// First and last time, s.
    pub fn span_s(&self) -> (f64, f64) {
        (self.points[0].0, self.points[self.points.len() - 1].0)
    }

    /// Where the person is at `t_s`, clamped to the track's ends.
    pub fn position_at(&self, t_s: f64) -> Vec2 {
        let k = self.points.partition_point(|(t, _)| *t <= t_s);
        if k == 0 {
            return self.points[0].1;
        }
        if k == self.points.len() {
            return self.points[k - 1].1;
        }
        let ((t0, p0), (t1, p1)) = (self.points[k - 1], self.points[k]);
        p0 + (p1 - p0) * ((t_s - t0) / (t1 - t0))
    }

    /// Mean speed over the track, m/s.
    pub fn mean_speed_mps(&self) -> f64 {
        let length: f64 = self.points.windows(2).map(|w| w[0].1.distance(w[1].1)).sum();
        let (t0, t1) = self.span_s();
        length / (t1 - t0).max(1e-9)
    }
}

/// Every track of one recording.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayTracks {
    /// The file they came from.
    pub file: PathBuf,
    /// People with at least two frames.
    pub tracks: Vec<Track>,
    /// Time from the first to the last frame, s.
    pub duration_s: f64,
    /// Lower-left and upper-right corners of every recorded position, m.
    pub extent: (Vec2, Vec2),
    /// Most people in one frame.
    pub most_at_once: usize,
}

impl ReplayTracks {
    /// Reads `file`: a clear message naming it when it is missing or malformed.
    pub fn read(file: &Path) -> Result<Self, String> {
        let recording = socnav_datasets::Recording::read(file).map_err(|e| {
            format!("{e} (the replay data: ETH/UCY as in ../shared/data/eth_ucy, `frame ped x y` per line)")
        })?;
        let mut by_person: std::collections::BTreeMap<u64, Vec<(f64, Vec2)>> = Default::default();
        let mut most_at_once = 0;
        for (k, frame) in recording.frames().iter().enumerate() {
            most_at_once = most_at_once.max(frame.len());
            for &(person, [x, y]) in frame {
                by_person.entry(person).or_default().push((k as f64 * FRAME_S, Vec2::new(x, y)));
            }
        }
        let tracks: Vec<Track> =
            by_person.into_values().filter(|p| p.len() >= 2).map(|points| Track { points }).collect();
        if tracks.is_empty() {
            return Err(format!("{}: no person has two frames to replay", file.display()));
        }
        let all = tracks.iter().flat_map(|t| t.points.iter().map(|(_, p)| *p));
        let (mut lo, mut hi) =
            (Vec2::new(f64::INFINITY, f64::INFINITY), Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for p in all {
            (lo.x, lo.y, hi.x, hi.y) = (lo.x.min(p.x), lo.y.min(p.y), hi.x.max(p.x), hi.y.max(p.y));
        }
        let duration_s = recording.frame_count().saturating_sub(1) as f64 * FRAME_S;
        Ok(Self { file: file.to_owned(), tracks, duration_s, extent: (lo, hi), most_at_once })
    }

    /// The recording's time at which an episode of `duration_s` starts, drawn from `rng`.
    pub fn episode_start_s(&self, duration_s: f64, rng: &mut ChaCha8Rng) -> f64 {
        let latest = (self.duration_s - duration_s).max(0.0);
        if latest > 0.0 {
            rng.random_range(0.0..=latest)
        } else {
            0.0
        }
    }

    /// A start and goal across the scene: opposite ends (10 % and 90 %) of the extent's longer
    /// side, each at a lateral position drawn from its middle 60 %, the direction drawn too.
    pub fn robot_route(&self, rng: &mut ChaCha8Rng) -> (Vec2, Vec2) {
        let (lo, hi) = self.extent;
        let size = hi - lo;
        let lateral = |rng: &mut ChaCha8Rng, lo: f64, span: f64| lo + span * rng.random_range(0.2..=0.8);
        let (mut start, mut goal) = if size.x >= size.y {
            (
                Vec2::new(lo.x + 0.1 * size.x, lateral(rng, lo.y, size.y)),
                Vec2::new(lo.x + 0.9 * size.x, lateral(rng, lo.y, size.y)),
            )
        } else {
            (
                Vec2::new(lateral(rng, lo.x, size.x), lo.y + 0.1 * size.y),
                Vec2::new(lateral(rng, lo.x, size.x), lo.y + 0.9 * size.y),
            )
        };
        if rng.random::<bool>() {
            std::mem::swap(&mut start, &mut goal);
        }
        (start, goal)
    }
}

/// A pedestrian following a recorded track.
#[derive(Clone, Debug, PartialEq)]
pub struct Follow {
    /// The recording.
    pub tracks: Arc<ReplayTracks>,
    /// Which track.
    pub index: usize,
    /// The recording's time at the episode's start, s.
    pub start_s: f64,
}

impl Follow {
    /// The track.
    pub fn track(&self) -> &Track {
        &self.tracks.tracks[self.index]
    }

    /// Where the person is at episode time `time_s`.
    pub fn position_at(&self, time_s: f64) -> Vec2 {
        self.track().position_at(self.start_s + time_s)
    }

    /// Whether the track has ended by episode time `time_s`.
    pub fn ended(&self, time_s: f64) -> bool {
        self.start_s + time_s > self.track().span_s().1 + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track() -> Track {
        Track {
            points: vec![(0.0, Vec2::new(0.0, 0.0)), (0.4, Vec2::new(0.4, 0.0)), (0.8, Vec2::new(0.4, 0.4))],
        }
    }

    #[test]
    fn positions_are_interpolated_between_frames_and_clamped_at_the_ends() {
        let t = track();
        assert!((t.position_at(0.2) - Vec2::new(0.2, 0.0)).norm() < 1e-12);
        assert!((t.position_at(0.6) - Vec2::new(0.4, 0.2)).norm() < 1e-12);
        assert_eq!(t.position_at(-1.0), Vec2::new(0.0, 0.0));
        assert_eq!(t.position_at(5.0), Vec2::new(0.4, 0.4));
        assert!((t.mean_speed_mps() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_missing_file_is_named_in_the_error() {
        let err = ReplayTracks::read(Path::new("/nonexistent/crowds_zara01.txt")).unwrap_err();
        assert!(err.contains("/nonexistent/crowds_zara01.txt"), "{err}");
    }

    fn scenario_in(
        dir: &Path,
        data: &str,
        reactive_m: f64,
    ) -> Result<crate::Scenario, socnav_core::ConfigError> {
        let text = format!(
            "[scenario]\nname = \"r\"\nduration_s = 2.0\ndt_s = 0.1\nrobot_visible = true\n\n[robot]\nstart = [0.0, 5.0]\ngoal = [4.0, 5.0]\n\n\
             [pedestrians]\nmodel = \"orca\"\n\n[pedestrians.replay]\ndata = \"{data}\"\nreactive_within_m = {reactive_m}\nrobot_across = false\n"
        );
        crate::Scenario::parse(&dir.join("r.toml"), &text)
    }

    #[test]
    fn replayed_people_walk_their_tracks_exactly_and_leave_where_they_end() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        // Person 7 walks +x at 1 m/s for 0.8 s (frames 0.4 s apart), far from the robot.
        std::fs::write(dir.join("walk.txt"), "0 7 0.0 0.0\n10 7 0.4 0.0\n20 7 0.8 0.0\n").unwrap();
        let s = scenario_in(dir, "walk.txt", 0.0).unwrap();
        let mut world = crate::World::new(&s, 3).unwrap();
        assert_eq!(world.crowd.pedestrians.len(), 1);
        for k in 1..=8 {
            world.step(&socnav_core::VelocityCmd::ZERO);
            let p = &world.crowd.pedestrians[0];
            assert!(
                (p.position - Vec2::new(0.1 * k as f64, 0.0)).norm() < 1e-9,
                "step {k}: {:?}",
                p.position
            );
            assert!((p.velocity - Vec2::new(1.0, 0.0)).norm() < 1e-9);
        }
        world.step(&socnav_core::VelocityCmd::ZERO);
        assert!(!world.crowd.pedestrians[0].active, "the track ended: they left");
        world.step(&socnav_core::VelocityCmd::ZERO);
        assert!(!world.crowd.pedestrians[0].active, "and stay gone");
        // Missing data: the scenario does not load, and the message names the file.
        let err = scenario_in(dir, "absent.txt", 0.0).unwrap_err().to_string();
        assert!(err.contains("absent.txt") && err.contains("pedestrians.replay.data"), "{err}");
    }

    #[test]
    fn reactive_replay_hands_a_person_near_the_robot_to_the_model() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        // Walking straight through where the robot stands (0, 5).
        std::fs::write(
            dir.join("through.txt"),
            "0 1 -1.0 5.0\n10 1 -0.6 5.0\n20 1 -0.2 5.0\n30 1 0.2 5.0\n40 1 0.6 5.0\n",
        )
        .unwrap();
        let pure = scenario_in(dir, "through.txt", 0.0).unwrap();
        let reactive = scenario_in(dir, "through.txt", 1.5).unwrap();
        let walk = |s: &crate::Scenario| {
            let mut world = crate::World::new(s, 1).unwrap();
            for _ in 0..12 {
                world.step(&socnav_core::VelocityCmd::ZERO);
            }
            world.crowd.pedestrians[0].clone()
        };
        let (p, r) = (walk(&pure), walk(&reactive));
        assert!(p.replay.is_some() && r.replay.is_none(), "only the reactive one switched");
        // The recorded person walks through the robot's disc; the reacting one (ORCA) keeps
        // out of it.
        assert!(p.position.distance(Vec2::new(0.0, 5.0)) < 0.3, "{:?}", p.position);
        assert!(r.position.distance(Vec2::new(0.0, 5.0)) > 0.55, "{:?}", r.position);
    }

    #[test]
    fn a_recording_is_read_into_tracks_with_its_extent() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let file = dir.join("tiny.txt");
        // Person 1 walks 3 frames; person 2 appears once (not replayable).
        std::fs::write(&file, "0\t1\t0.0\t0.0\n0\t2\t5.0\t5.0\n10\t1\t0.4\t0.0\n20\t1\t0.8\t0.0\n").unwrap();
        let r = ReplayTracks::read(&file).unwrap();
        assert_eq!(r.tracks.len(), 1);
        assert!((r.duration_s - 0.8).abs() < 1e-12);
        assert_eq!(r.most_at_once, 2);
        assert_eq!(r.extent, (Vec2::new(0.0, 0.0), Vec2::new(0.8, 0.0)));
    }
}
