//! Recordings as MCAP (zstd chunks, JSON messages with JSON-schema encoding), the file robotics
//! users open in Foxglove, Lichtblick or Rerun. Written by `--record episode.mcap` (the
//! extension chooses; `.jsonl` stays socnav's JSON Lines) and read back by `socnav render` and
//! `socnav convert`.
//!
//! Channels, in world time (the episode's `t_s`):
//! - `/scene` (`foxglove.SceneUpdate`): the static map (walls as lines, discs as cylinders), each
//!   person as a cylinder with an id label, the robot's footprint with a heading arrow, the goal;
//! - `/robot/path` (`foxglove.PosesInFrame`): the robot's path so far, once a second and at the
//!   end;
//! - `/tf` (`foxglove.FrameTransforms`): `world` → `robot`;
//! - `/cmd_vel` (`socnav.VelocityCmd`), `/metrics` (`socnav.TickMetrics` each step: distance to
//!   the nearest person; `socnav.EpisodeMetrics` at the end), `/faults` (`socnav.Fault`);
//! - `/socnav/header` and `/socnav/frame`: the recording itself, losslessly, so that reading
//!   an MCAP back gives the very recording that was written.
//!
//! Attachments: the pipeline and scenario files when known; metadata `socnav`: seed, scenario,
//! pipeline, git commit. The Foxglove schemas are JSON Schemas of the fields written here,
//! under Foxglove's schema names, which is what Foxglove matches to draw them.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use serde_json::{json, Value};
use socnav_sim::metrics::SocialMetrics;
use socnav_sim::recording::{Frame, RecordingHeader};
use socnav_sim::scenario::ObstacleSpec;
use socnav_sim::Recording;

/// Why an MCAP recording could not be written or read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct McapError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// The topics written, with their schema names.
pub const CHANNELS: [(&str, &str); 8] = [
    ("/scene", "foxglove.SceneUpdate"),
    ("/robot/path", "foxglove.PosesInFrame"),
    ("/tf", "foxglove.FrameTransforms"),
    ("/cmd_vel", "socnav.VelocityCmd"),
    ("/metrics", "socnav.Metrics"),
    ("/faults", "socnav.Fault"),
    ("/socnav/header", "socnav.RecordingHeader"),
    ("/socnav/frame", "socnav.Frame"),
];

fn schema(name: &str) -> Value {
    let vec3 = json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}});
    let quat = json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}});
    let time =
        json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}});
    let pose = json!({"type": "object", "properties": {"position": vec3, "orientation": quat}});
    let body = match name {
        "foxglove.SceneUpdate" => {
            json!({"deletions": {"type": "array"}, "entities": {"type": "array", "items": {"type": "object",
            "properties": {"timestamp": time, "frame_id": {"type": "string"}, "id": {"type": "string"}, "lifetime": time,
            "frame_locked": {"type": "boolean"}, "metadata": {"type": "array"}, "arrows": {"type": "array"}, "cubes": {"type": "array"},
            "spheres": {"type": "array"}, "cylinders": {"type": "array"}, "lines": {"type": "array"}, "triangles": {"type": "array"},
            "texts": {"type": "array"}, "models": {"type": "array"}}}}})
        }
        "foxglove.PosesInFrame" => {
            json!({"timestamp": time, "frame_id": {"type": "string"}, "poses": {"type": "array", "items": pose}})
        }
        "foxglove.FrameTransforms" => {
            json!({"transforms": {"type": "array", "items": {"type": "object", "properties": {
            "timestamp": time, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
            "translation": vec3, "rotation": quat}}}})
        }
        "socnav.VelocityCmd" => {
            json!({"vx_mps": {"type": "number"}, "vy_mps": {"type": "number"}, "omega_rad_s": {"type": "number"}})
        }
        _ => json!({}),
    };
    json!({"title": name, "type": "object", "properties": body})
}

fn stamp(t_s: f64) -> Value {
    let ns = ns(t_s);
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

fn point(x: f64, y: f64, z: f64) -> Value {
    json!({"x": x, "y": y, "z": z})
}

fn yaw(theta: f64) -> Value {
    json!({"x": 0.0, "y": 0.0, "z": (theta / 2.0).sin(), "w": (theta / 2.0).cos()})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

fn entity(id: &str, t_s: f64, parts: Value) -> Value {
    let mut e = json!({"timestamp": stamp(t_s), "frame_id": "world", "id": id, "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": false, "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": []});
    if let (Some(e), Some(p)) = (e.as_object_mut(), parts.as_object()) {
        for (k, v) in p {
            e.insert(k.clone(), v.clone());
        }
    }
    e
}

fn cylinder(x: f64, y: f64, radius_m: f64, height_m: f64, c: Value) -> Value {
    json!({"pose": {"position": point(x, y, height_m / 2.0), "orientation": yaw(0.0)},
        "size": point(2.0 * radius_m, 2.0 * radius_m, height_m), "bottom_scale": 1.0, "top_scale": 1.0, "color": c})
}

/// The static map as one entity: walls as a line list, discs as cylinders.
fn map_entity(obstacles: &[ObstacleSpec]) -> Value {
    let mut points = Vec::new();
    let mut discs = Vec::new();
    for o in obstacles {
        match o {
            ObstacleSpec::Segment { a, b } => points.extend([point(a[0], a[1], 0.0), point(b[0], b[1], 0.0)]),
            ObstacleSpec::Polygon { points: p } => {
                for k in 0..p.len() {
                    let (a, b) = (p[k], p[(k + 1) % p.len()]);
                    points.extend([point(a[0], a[1], 0.0), point(b[0], b[1], 0.0)]);
                }
            }
            ObstacleSpec::Circle { center, radius_m } => {
                discs.push(cylinder(center[0], center[1], *radius_m, 0.5, color(0.4, 0.4, 0.4, 1.0)))
            }
        }
    }
    let lines = json!([{"type": 2, "pose": {"position": point(0.0, 0.0, 0.0), "orientation": yaw(0.0)}, "thickness": 0.05,
        "scale_invariant": false, "points": points, "color": color(0.3, 0.3, 0.3, 1.0), "colors": [], "indices": []}]);
    entity("map", 0.0, json!({"lines": lines, "cylinders": discs}))
}

fn scene(header: &RecordingHeader, f: &Frame, first: bool) -> Value {
    let mut entities = Vec::new();
    if first {
        entities.push(map_entity(&header.obstacles));
        entities.push(entity(
            "goal",
            f.t_s,
            json!({"spheres": [{"pose": {"position": point(header.goal[0], header.goal[1], 0.05), "orientation": yaw(0.0)},
                "size": point(2.0 * header.goal_tolerance_m, 2.0 * header.goal_tolerance_m, 0.1), "color": color(0.9, 0.1, 0.1, 0.6)}]}),
        ));
    }
    for p in &f.pedestrians {
        entities.push(entity(
            &format!("person-{}", p.id),
            f.t_s,
            json!({"cylinders": [cylinder(p.x, p.y, p.radius_m, 1.7, color(0.2, 0.5, 0.9, 0.8))],
                "texts": [{"pose": {"position": point(p.x, p.y, 1.9), "orientation": yaw(0.0)}, "billboard": true,
                    "font_size": 12.0, "scale_invariant": true, "color": color(0.0, 0.0, 0.0, 1.0), "text": p.id.to_string()}]}),
        ));
    }
    let r = &f.robot;
    entities.push(entity(
        "robot",
        f.t_s,
        json!({"cylinders": [cylinder(r.x, r.y, header.robot_radius_m, 0.4, color(0.1, 0.7, 0.2, 0.9))],
            "arrows": [{"pose": {"position": point(r.x, r.y, 0.45), "orientation": yaw(r.theta)}, "shaft_length": header.robot_radius_m,
                "shaft_diameter": 0.05, "head_length": 0.15, "head_diameter": 0.12, "color": color(0.0, 0.3, 0.0, 1.0)}]}),
    ));
    // People who left the scene are deleted by id: entities live until replaced or deleted.
    json!({"deletions": [], "entities": entities})
}

/// Writes `rec` (and `attachments`: (name, text)) as MCAP at `path`.
pub fn write_mcap(rec: &Recording, attachments: &[(String, String)], path: &Path) -> Result<(), McapError> {
    let err = |m: String| McapError { path: path.display().to_string(), message: m };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .create(BufWriter::new(file))
        .map_err(|e| err(e.to_string()))?;
    let mut ids = BTreeMap::new();
    for (topic, name) in CHANNELS {
        let data = serde_json::to_vec(&schema(name)).map_err(|e| err(e.to_string()))?;
        let schema_id = w.add_schema(name, "jsonschema", &data).map_err(|e| err(e.to_string()))?;
        let channel =
            w.add_channel(schema_id, topic, "json", &BTreeMap::new()).map_err(|e| err(e.to_string()))?;
        ids.insert(topic, channel);
    }
    let mut sequence = 0u32;
    let mut put =
        |w: &mut mcap::Writer<_>, topic: &str, t_s: f64, message: &Value| -> Result<(), McapError> {
            sequence += 1;
            let header = mcap::records::MessageHeader {
                channel_id: ids[topic],
                sequence,
                log_time: ns(t_s),
                publish_time: ns(t_s),
            };
            let data = serde_json::to_vec(message).map_err(|e| err(e.to_string()))?;
            w.write_to_known_channel(&header, &data).map_err(|e| err(e.to_string()))
        };
    let h = &rec.header;
    put(&mut w, "/socnav/header", 0.0, &serde_json::to_value(h).map_err(|e| err(e.to_string()))?)?;
    let mut path_poses = Vec::new();
    let every_s = 1.0;
    let mut next_path_s = 0.0;
    for (k, f) in rec.frames.iter().enumerate() {
        put(&mut w, "/socnav/frame", f.t_s, &serde_json::to_value(f).map_err(|e| err(e.to_string()))?)?;
        put(&mut w, "/scene", f.t_s, &scene(h, f, k == 0))?;
        let r = &f.robot;
        put(
            &mut w,
            "/tf",
            f.t_s,
            &json!({"transforms": [{"timestamp": stamp(f.t_s), "parent_frame_id": "world",
            "child_frame_id": "robot", "translation": point(r.x, r.y, 0.0), "rotation": yaw(r.theta)}]}),
        )?;
        put(
            &mut w,
            "/cmd_vel",
            f.t_s,
            &json!({"vx_mps": f.cmd[0], "vy_mps": f.cmd[1], "omega_rad_s": f.cmd[2]}),
        )?;
        let nearest = f
            .pedestrians
            .iter()
            .map(|p| (p.x - r.x).hypot(p.y - r.y) - p.radius_m - h.robot_radius_m)
            .fold(f64::INFINITY, f64::min);
        let speed = r.vx.hypot(r.vy);
        put(
            &mut w,
            "/metrics",
            f.t_s,
            &json!({"kind": "tick", "speed_mps": speed,
            "min_dist_to_human_m": if nearest.is_finite() { Some(nearest) } else { None }}),
        )?;
        if let Some(fault) = &f.fault {
            put(&mut w, "/faults", f.t_s, &json!({"message": fault}))?;
        }
        path_poses.push(json!({"position": point(r.x, r.y, 0.0), "orientation": yaw(r.theta)}));
        let last = k + 1 == rec.frames.len();
        if f.t_s + 1e-9 >= next_path_s || last {
            put(
                &mut w,
                "/robot/path",
                f.t_s,
                &json!({"timestamp": stamp(f.t_s), "frame_id": "world", "poses": path_poses}),
            )?;
            next_path_s += every_s;
        }
    }
    let end_s = rec.frames.last().map_or(0.0, |f| f.t_s);
    let metrics = SocialMetrics::compute(rec);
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

/// Reads the recording back from an MCAP socnav wrote (`/socnav/header`, `/socnav/frame`).
pub fn read_mcap(path: &Path) -> Result<Recording, McapError> {
    let err = |m: String| McapError { path: path.display().to_string(), message: m };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(err("not an MCAP file (it does not start with MCAP's magic bytes)".into()));
    }
    let mut header: Option<RecordingHeader> = None;
    let mut frames = Vec::new();
    for message in mcap::MessageStream::new(&bytes).map_err(|e| err(format!("not an MCAP file: {e}")))? {
        let message = message.map_err(|e| err(format!("damaged MCAP: {e}")))?;
        match message.channel.topic.as_str() {
            "/socnav/header" => {
                header = Some(
                    serde_json::from_slice(&message.data).map_err(|e| err(format!("/socnav/header: {e}")))?,
                )
            }
            "/socnav/frame" => frames
                .push(serde_json::from_slice(&message.data).map_err(|e| err(format!("/socnav/frame: {e}")))?),
            _ => {}
        }
    }
    let header =
        header.ok_or_else(|| err("no /socnav/header channel: not a recording socnav wrote".into()))?;
    if frames.is_empty() {
        return Err(err("no /socnav/frame messages".into()));
    }
    Ok(Recording { header, frames })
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
