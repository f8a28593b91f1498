//! Recordings as MCAP (zstd chunks, JSON messages with JSON-schema encoding), the file robotics
//! users open in Foxglove, Lichtblick or Rerun. Written by `--record episode.mcap` (the
//! extension chooses; `.jsonl` stays socnav's JSON Lines) and read back by `socnav render` and
//! `socnav convert`.
//!
//! Channels, in world time (the episode's `t_s`):
//! - `/scene` (`foxglove.SceneUpdate`): the static map (walls as lines, discs as cylinders), each
//!   person as a cylinder with an id label (blue when the crowd model lets them react to the
//!   robot, orange when not: an invisible robot, a replayed track, behind them), the goal, and
//!   the robot's footprint with a heading arrow. The robot and each person are drawn once,
//!   locked to their own frame (`robot`, `person-<id>`) that `/tf` moves, and a person again
//!   only when their colour changes; a person who leaves is deleted;
//! - `/forecast` (`foxglove.SceneUpdate`): at each pipeline tick, each person's forecast as a
//!   line with its ±σ band (a triangle strip), both within 5 mm of every forecast point; `/plan`
//!   likewise for the local plan (both where the recording kept the stages' outputs);
//! - `/scan` (`foxglove.LaserScan`, in the `robot` frame): the lidar scan at each tick (a beam
//!   that returned nothing is `null`);
//! - `/robot/path` (`foxglove.PosesInFrame`): the robot's path so far (a pose every
//!   [`PATH_STEP_S`], and where it is now), once a second and at the end, thinned to at most
//!   [`PATH_POSES`] poses; `/person/<id>/path`: each person's trail
//!   over the last [`TRAIL_S`] s (a pose every [`TRAIL_STEP_S`]), as often (a file grows linearly);
//! - `/tf` (`foxglove.FrameTransforms`): every step, `world` → `robot` and → each `person-<id>`;
//! - `/cmd_vel` (`socnav.VelocityCmd`), `/metrics` (`socnav.Metrics`: each step the speed, the
//!   distance to the nearest person and the time to collision, `ttc_s`, `null` when none is
//!   coming; at the end every episode metric), `/faults` (`socnav.Fault`);
//! - `/socnav/header` (JSON) and `/socnav/frame` (CBOR, MCAP's well-known `cbor` encoding,
//!   schemaless): the recording itself, losslessly, so that reading an MCAP back gives the very
//!   recording that was written (a scan's ranges are read from `/scan`, which holds the same
//!   numbers; the stages' points as whole units, [`kept`]; see [`lossless`]). CBOR because the
//!   frame is for programs, not eyes: at 20 people printing its ~1 000 full-precision `f64` a
//!   tick as text took 370 ms of a 10 000-frame file's 2.4 s, CBOR 184 ms (`socnav bench
//!   --recording`); older JSON frames read back too.
//!
//! Attachments: the pipeline and scenario files when known; metadata `socnav`: seed, scenario,
//! pipeline, git commit. The Foxglove schemas are JSON Schemas of the fields written here,
//! under Foxglove's schema names, which is what Foxglove matches to draw them.

use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::io::BufWriter;
use std::path::Path;

mod foxglove;
mod kept;
mod lossless;
mod message;
mod read;
mod setup;

pub use read::read_mcap;

use serde_json::{json, Value};
use socnav_core::geometry::hypot;
use socnav_sim::metrics::{time_to_collision, SocialMetrics};
use socnav_sim::Recording;

use foxglove::{ns, pose, Pose};
use message::{Encoding, ErasedMessage, Fast};
use setup::{create_replacing, schema_texts, write_options};

/// Why an MCAP recording could not be written or read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct McapError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// `/cmd_vel`.
#[derive(serde::Serialize)]
struct CmdVel {
    vx_mps: f64,
    vy_mps: f64,
    omega_rad_s: f64,
}

/// `/metrics` at a step.
#[derive(serde::Serialize)]
struct TickMetrics {
    kind: &'static str,
    speed_mps: f64,
    min_dist_to_human_m: Option<f64>,
    ttc_s: Option<f64>,
}

/// Most poses in one `/robot/path` message (a long path is thinned evenly, its end kept).
pub const PATH_POSES: usize = 100;
/// Time between the poses of `/robot/path`, s: 20 cm at a walking pace, finer than the
/// footprint drawn over it (a pose every 0.1 s step made its messages 4.7 kB on average rather
/// than 3.8 kB, the 5-person circle crossing, seed 3).
pub const PATH_STEP_S: f64 = 0.2;
/// The span of a person's trail on `/person/<id>/path`, s.
pub const TRAIL_S: f64 = 10.0;
/// Time between the poses of a person's trail, s.
pub const TRAIL_STEP_S: f64 = 0.5;

/// At most `most` of `poses`, evenly spaced, the last one included.
fn thinned(poses: &[Pose], most: usize) -> Vec<Pose> {
    if poses.len() <= most {
        return poses.to_vec();
    }
    let step = poses.len().div_ceil(most - 1);
    let mut out: Vec<Pose> = poses.iter().step_by(step).copied().collect();
    out.push(poses[poses.len() - 1]);
    out
}

/// zstd's level for the chunks: its fastest regular level, which on socnav's recordings
/// compresses as well as the default (3) at about a fifth less write time (`socnav bench --recording`).
pub const ZSTD_LEVEL: u32 = 1;

/// The JSON topics written, with their schema names (and one `/person/<id>/path`,
/// `foxglove.PosesInFrame`, per person; and [`FRAME_TOPIC`], CBOR without a schema).
pub const CHANNELS: [(&str, &str); 10] = [
    ("/scene", "foxglove.SceneUpdate"),
    ("/forecast", "foxglove.SceneUpdate"),
    ("/plan", "foxglove.SceneUpdate"),
    ("/scan", "foxglove.LaserScan"),
    ("/robot/path", "foxglove.PosesInFrame"),
    ("/tf", "foxglove.FrameTransforms"),
    ("/cmd_vel", "socnav.VelocityCmd"),
    ("/metrics", "socnav.Metrics"),
    ("/faults", "socnav.Fault"),
    ("/socnav/header", "socnav.RecordingHeader"),
];

/// The lossless frames' topic (CBOR, schemaless).
pub const FRAME_TOPIC: &str = "/socnav/frame";

/// Writes `rec` (and `attachments`: (name, text)) as MCAP at `path`, zstd-compressed.
pub fn write_mcap(rec: &Recording, attachments: &[(String, String)], path: &Path) -> Result<(), McapError> {
    write_mcap_compressed(rec, attachments, path, Some(mcap::Compression::Zstd))
}

/// [`write_mcap`] with the episode's metrics already computed (as `socnav eval` has them).
pub fn write_mcap_with_metrics(
    rec: &Recording,
    metrics: &SocialMetrics,
    attachments: &[(String, String)],
    path: &Path,
) -> Result<(), McapError> {
    write_mcap_parts(rec, metrics, attachments, path, Some(mcap::Compression::Zstd))
}

/// [`write_mcap`] with the chunks compressed by `compression` (`None`: not at all).
pub fn write_mcap_compressed(
    rec: &Recording,
    attachments: &[(String, String)],
    path: &Path,
    compression: Option<mcap::Compression>,
) -> Result<(), McapError> {
    write_mcap_parts(rec, &SocialMetrics::compute(rec), attachments, path, compression)
}

fn write_mcap_parts(
    rec: &Recording,
    metrics: &SocialMetrics,
    attachments: &[(String, String)],
    path: &Path,
    compression: Option<mcap::Compression>,
) -> Result<(), McapError> {
    let err = |m: String| McapError { path: path.display().to_string(), message: m };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    let file = create_replacing(path).map_err(|e| err(e.to_string()))?;
    let mut w = write_options()
        .compression(compression)
        .create(BufWriter::new(file))
        .map_err(|e| err(e.to_string()))?;
    let people: BTreeSet<u32> = rec.frames.iter().flat_map(|f| f.pedestrians.iter().map(|p| p.id)).collect();
    let person_topics: BTreeMap<u32, String> =
        people.iter().map(|id| (*id, format!("/person/{id}/path"))).collect();
    let mut ids: BTreeMap<String, (u16, Encoding)> = BTreeMap::new();
    let mut schema_ids: BTreeMap<&str, u16> = BTreeMap::new();
    let topics = CHANNELS.iter().map(|(t, n)| ((*t).to_owned(), *n));
    for (topic, name) in topics.chain(person_topics.values().map(|t| (t.clone(), "foxglove.PosesInFrame"))) {
        let schema_id = match schema_ids.get(name) {
            Some(id) => *id,
            None => {
                let id = w
                    .add_schema(name, "jsonschema", &schema_texts()[name])
                    .map_err(|e| err(e.to_string()))?;
                schema_ids.insert(name, id);
                id
            }
        };
        let channel =
            w.add_channel(schema_id, &topic, "json", &BTreeMap::new()).map_err(|e| err(e.to_string()))?;
        ids.insert(topic, (channel, Encoding::Json));
    }
    let frame_channel = w
        .add_channel(0, FRAME_TOPIC, Encoding::Cbor.name(), &BTreeMap::new())
        .map_err(|e| err(e.to_string()))?;
    ids.insert(FRAME_TOPIC.to_owned(), (frame_channel, Encoding::Cbor));
    let mut sequence = 0u32;
    // Every message is serialised straight from its type, in its channel's encoding.
    let mut put_bytes = |w: &mut mcap::Writer<_>,
                         channel_id: u16,
                         t_s: f64,
                         data: &[u8]|
     -> Result<(), McapError> {
        sequence += 1;
        let header =
            mcap::records::MessageHeader { channel_id, sequence, log_time: ns(t_s), publish_time: ns(t_s) };
        w.write_to_known_channel(&header, data).map_err(|e| err(e.to_string()))
    };
    let mut buffer = Vec::new();
    let mut put = |w: &mut mcap::Writer<_>,
                   topic: &str,
                   t_s: f64,
                   message: &dyn ErasedMessage|
     -> Result<(), McapError> {
        let (channel_id, encoding) = ids[topic];
        buffer.clear();
        message.write(encoding, &mut buffer).map_err(|e| err(format!("{topic}: {e}")))?;
        put_bytes(w, channel_id, t_s, &buffer)
    };
    let h = &rec.header;
    put(&mut w, "/socnav/header", 0.0, h)?;
    let mut path_poses = Vec::new();
    let mut path_last_s: Option<f64> = None;
    let mut person_poses: BTreeMap<u32, std::collections::VecDeque<(f64, Pose)>> = BTreeMap::new();
    let every_s = 1.0;
    let mut next_path_s = 0.0;
    let mut people_drawn = foxglove::PeopleDrawn::default();
    for (k, f) in rec.frames.iter().enumerate() {
        put(&mut w, FRAME_TOPIC, f.t_s, &lossless::FrameRecord::of(f))?;
        put(&mut w, "/scene", f.t_s, &Fast(foxglove::scene(h, f, k == 0, &mut people_drawn)))?;
        if let Some(stages) = &f.stages {
            put(&mut w, "/forecast", f.t_s, &Fast(foxglove::forecast(f.t_s, &stages.forecast)))?;
            put(&mut w, "/plan", f.t_s, &Fast(foxglove::plan(f.t_s, &stages.plan)))?;
            if let Some(scan) = &stages.scan {
                put(&mut w, "/scan", f.t_s, &Fast(foxglove::laser_scan(f.t_s, scan)))?;
            }
        }
        for p in &f.pedestrians {
            let trail = person_poses.entry(p.id).or_default();
            if trail.back().is_some_and(|(t, _)| f.t_s - t < TRAIL_STEP_S - 1e-9) {
                continue;
            }
            trail.push_back((f.t_s, pose(p.x, p.y, p.vy.atan2(p.vx))));
            while trail.front().is_some_and(|(t, _)| *t < f.t_s - TRAIL_S) {
                trail.pop_front();
            }
        }
        let r = &f.robot;
        put(&mut w, "/tf", f.t_s, &Fast(foxglove::transforms(f, &people_drawn)))?;
        put(
            &mut w,
            "/cmd_vel",
            f.t_s,
            &CmdVel { vx_mps: f.cmd[0], vy_mps: f.cmd[1], omega_rad_s: f.cmd[2] },
        )?;
        let nearest = f
            .pedestrians
            .iter()
            .map(|p| hypot(p.x - r.x, p.y - r.y) - p.radius_m - h.robot_radius_m)
            .fold(f64::INFINITY, f64::min);
        let speed = hypot(r.vx, r.vy);
        // The soonest contact if everyone kept their velocity (`socnav eval`'s min_ttc_s rule).
        let ttc = f
            .pedestrians
            .iter()
            .filter_map(|p| {
                time_to_collision(
                    socnav_core::Vec2::new(p.x - r.x, p.y - r.y),
                    socnav_core::Vec2::new(p.vx - r.vx, p.vy - r.vy),
                    p.radius_m + h.robot_radius_m,
                )
            })
            .reduce(f64::min);
        put(
            &mut w,
            "/metrics",
            f.t_s,
            &TickMetrics {
                kind: "tick",
                speed_mps: speed,
                min_dist_to_human_m: nearest.is_finite().then_some(nearest),
                ttc_s: ttc,
            },
        )?;
        if let Some(fault) = &f.fault {
            put(&mut w, "/faults", f.t_s, &json!({"message": fault}))?;
        }
        let now = pose(r.x, r.y, r.theta);
        if path_last_s.is_none_or(|t| f.t_s - t >= PATH_STEP_S - 1e-9) {
            path_poses.push(now);
            path_last_s = Some(f.t_s);
        }
        let last = k + 1 == rec.frames.len();
        if f.t_s + 1e-9 >= next_path_s || last {
            // The path up to the robot where it is now, whether or not this step was sampled.
            let mut poses = thinned(&path_poses, PATH_POSES - 1);
            if path_last_s != Some(f.t_s) {
                poses.push(now);
            }
            put(&mut w, "/robot/path", f.t_s, &Fast(foxglove::poses_in_world(f.t_s, &poses)))?;
            for (id, trail) in &person_poses {
                let poses: Vec<Pose> = trail.iter().map(|(_, pose)| *pose).collect();
                put(&mut w, &person_topics[id], f.t_s, &Fast(foxglove::poses_in_world(f.t_s, &poses)))?;
            }
            next_path_s += every_s;
        }
    }
    let end_s = rec.frames.last().map_or(0.0, |f| f.t_s);
    let values: serde_json::Map<String, Value> = SocialMetrics::NAMES
        .iter()
        .zip(metrics.values())
        .map(|(n, v)| ((*n).to_owned(), if v.is_finite() { json!(v) } else { Value::Null }))
        .collect();
    put(&mut w, "/metrics", end_s, &json!({"kind": "episode", "metrics": values}))?;
    for (name, text) in attachments {
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.clone(),
            media_type: "application/toml".into(),
            data: Cow::Borrowed(text.as_bytes()),
        })
        .map_err(|e| err(e.to_string()))?;
    }
    let metadata = BTreeMap::from([
        ("seed".to_owned(), h.seed.to_string()),
        ("scenario".to_owned(), h.scenario.clone()),
        ("pipeline".to_owned(), h.pipeline.clone()),
        ("git_commit".to_owned(), crate::git::commit()),
        ("format".to_owned(), h.format.clone()),
    ]);
    w.write_metadata(&mcap::records::Metadata { name: "socnav".into(), metadata })
        .map_err(|e| err(e.to_string()))?;
    w.finish().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Why a recording file (either format) could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum RecordingFileError {
    /// MCAP.
    #[error(transparent)]
    Mcap(#[from] McapError),
    /// JSON Lines.
    #[error(transparent)]
    Jsonl(#[from] socnav_sim::recording::RecordingError),
}

/// Reads a recording by extension: `.mcap`, else JSON Lines.
pub fn read_any(path: &Path) -> Result<Recording, RecordingFileError> {
    Ok(if is_mcap(path) { read_mcap(path)? } else { Recording::read_jsonl(path)? })
}

/// Writes a recording by extension: `.mcap`, else JSON Lines.
pub fn write_any(
    rec: &Recording,
    attachments: &[(String, String)],
    path: &Path,
) -> Result<(), RecordingFileError> {
    if is_mcap(path) {
        write_mcap(rec, attachments, path)?;
    } else {
        rec.write_jsonl(path)?;
    }
    Ok(())
}

/// Whether `path` names an MCAP file.
pub fn is_mcap(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

#[cfg(test)]
mod tests;
