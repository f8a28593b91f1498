//! Foxglove's messages for the MCAP writer: the JSON Schemas under Foxglove's schema names
//! (what Foxglove matches to draw a channel), and the messages themselves as typed structs
//! serialised straight to JSON — the scene, the forecasts, the plan, the laser scan, paths and
//! transforms — built from a recording's frames.

use serde::Serialize;
use serde_json::{json, Value};
use socnav_sim::recording::{Frame, RecordingHeader};
use socnav_sim::scenario::ObstacleSpec;
use socnav_sim::stage_frame::{ForecastFrame, ScanFrame};

pub(super) fn schema(name: &str) -> Value {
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
        "foxglove.LaserScan" => {
            json!({"timestamp": time, "frame_id": {"type": "string"}, "pose": pose, "start_angle": {"type": "number"},
            "end_angle": {"type": "number"}, "ranges": {"type": "array", "items": {"type": ["number", "null"]}},
            "intensities": {"type": "array", "items": {"type": "number"}}})
        }
        "socnav.VelocityCmd" => {
            json!({"vx_mps": {"type": "number"}, "vy_mps": {"type": "number"}, "omega_rad_s": {"type": "number"}})
        }
        _ => json!({}),
    };
    json!({"title": name, "type": "object", "properties": body})
}

/// `builtin_interfaces/Time`-like stamp.
#[derive(Clone, Copy, Debug, Serialize)]
pub(super) struct Time {
    sec: u64,
    nsec: u64,
}

/// A point or a size.
#[derive(Clone, Copy, Debug, Serialize)]
pub(super) struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

/// A rotation.
#[derive(Clone, Copy, Debug, Serialize)]
pub(super) struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

/// A position and an orientation.
#[derive(Clone, Copy, Debug, Serialize)]
pub(super) struct Pose {
    position: Vector3,
    orientation: Quaternion,
}

#[derive(Clone, Copy, Debug, Serialize)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

#[derive(Debug, Serialize)]
struct Cylinder {
    pose: Pose,
    size: Vector3,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

#[derive(Debug, Serialize)]
struct Sphere {
    pose: Pose,
    size: Vector3,
    color: Color,
}

#[derive(Debug, Serialize)]
struct Arrow {
    pose: Pose,
    shaft_length: f64,
    shaft_diameter: f64,
    head_length: f64,
    head_diameter: f64,
    color: Color,
}

/// `type`: 0 line strip, 2 line list.
#[derive(Debug, Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    pose: Pose,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<Vector3>,
    color: Color,
    colors: [Color; 0],
    indices: [u32; 0],
}

#[derive(Debug, Serialize)]
struct Text {
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: String,
}

/// `foxglove.SceneEntity`.
#[derive(Debug, Serialize)]
struct Entity {
    timestamp: Time,
    frame_id: &'static str,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    metadata: [(); 0],
    arrows: Vec<Arrow>,
    cubes: [(); 0],
    spheres: Vec<Sphere>,
    cylinders: Vec<Cylinder>,
    lines: Vec<Line>,
    triangles: [(); 0],
    texts: Vec<Text>,
    models: [(); 0],
}

/// `foxglove.SceneEntityDeletion`; `type` 1 deletes every entity.
#[derive(Debug, Serialize)]
struct Deletion {
    timestamp: Time,
    #[serde(rename = "type")]
    kind: u8,
    id: &'static str,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Serialize)]
pub(super) struct SceneUpdate {
    deletions: Vec<Deletion>,
    entities: Vec<Entity>,
}

/// `foxglove.PosesInFrame`.
#[derive(Debug, Serialize)]
pub(super) struct PosesInFrame<'a> {
    timestamp: Time,
    frame_id: &'static str,
    poses: &'a [Pose],
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Serialize)]
struct FrameTransform {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: Vector3,
    rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Serialize)]
pub(super) struct FrameTransforms {
    transforms: [FrameTransform; 1],
}

/// `foxglove.LaserScan`.
#[derive(Debug, Serialize)]
pub(super) struct LaserScan<'a> {
    timestamp: Time,
    frame_id: &'static str,
    pose: Pose,
    start_angle: f64,
    end_angle: f64,
    ranges: &'a [Option<f32>],
    intensities: [f64; 0],
}

pub(super) fn stamp(t_s: f64) -> Time {
    let ns = ns(t_s);
    Time { sec: ns / 1_000_000_000, nsec: ns % 1_000_000_000 }
}

pub(super) fn ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

/// `x` rounded to `1 / scale`: the viewer channels carry positions to 0.1 mm and rotations to
/// 1e-6, so that their JSON stays short (the lossless `/socnav/frame` keeps every digit).
fn rounded(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

pub(super) fn point(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x: rounded(x, 1e4), y: rounded(y, 1e4), z: rounded(z, 1e4) }
}

pub(super) fn yaw(theta: f64) -> Quaternion {
    Quaternion { x: 0.0, y: 0.0, z: rounded((theta / 2.0).sin(), 1e6), w: rounded((theta / 2.0).cos(), 1e6) }
}

/// A pose on the floor at (x, y), heading `theta`.
pub(super) fn pose(x: f64, y: f64, theta: f64) -> Pose {
    Pose { position: point(x, y, 0.0), orientation: yaw(theta) }
}

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: point(x, y, z), orientation: yaw(0.0) }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn entity(id: String, t_s: f64) -> Entity {
    Entity {
        timestamp: stamp(t_s),
        frame_id: "world",
        id,
        lifetime: Time { sec: 0, nsec: 0 },
        frame_locked: false,
        metadata: [],
        arrows: Vec::new(),
        cubes: [],
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: Vec::new(),
        triangles: [],
        texts: Vec::new(),
        models: [],
    }
}

fn cylinder(x: f64, y: f64, radius_m: f64, height_m: f64, c: Color) -> Cylinder {
    Cylinder {
        pose: at(x, y, height_m / 2.0),
        size: point(2.0 * radius_m, 2.0 * radius_m, height_m),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: c,
    }
}

fn line(kind: u8, thickness: f64, points: Vec<Vector3>, c: Color) -> Line {
    Line {
        kind,
        pose: at(0.0, 0.0, 0.0),
        thickness,
        scale_invariant: false,
        points,
        color: c,
        colors: [],
        indices: [],
    }
}

/// The static map as one entity: walls as a line list, discs as cylinders.
fn map_entity(obstacles: &[ObstacleSpec]) -> Entity {
    let mut points = Vec::new();
    let mut e = entity("map".into(), 0.0);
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
                e.cylinders.push(cylinder(center[0], center[1], *radius_m, 0.5, color(0.4, 0.4, 0.4, 1.0)))
            }
        }
    }
    e.lines.push(line(2, 0.05, points, color(0.3, 0.3, 0.3, 1.0)));
    e
}

/// `/scene`: the map and the goal in the first message, then the people and the robot.
pub(super) fn scene(header: &RecordingHeader, f: &Frame, first: bool) -> SceneUpdate {
    let mut entities = Vec::new();
    if first {
        entities.push(map_entity(&header.obstacles));
        let mut goal = entity("goal".into(), f.t_s);
        let d = 2.0 * header.goal_tolerance_m;
        goal.spheres.push(Sphere {
            pose: at(header.goal[0], header.goal[1], 0.05),
            size: point(d, d, 0.1),
            color: color(0.9, 0.1, 0.1, 0.6),
        });
        entities.push(goal);
    }
    for p in &f.pedestrians {
        let mut e = entity(format!("person-{}", p.id), f.t_s);
        e.cylinders.push(cylinder(p.x, p.y, p.radius_m, 1.7, color(0.2, 0.5, 0.9, 0.8)));
        e.texts.push(Text {
            pose: at(p.x, p.y, 1.9),
            billboard: true,
            font_size: 12.0,
            scale_invariant: true,
            color: color(0.0, 0.0, 0.0, 1.0),
            text: p.id.to_string(),
        });
        entities.push(e);
    }
    let r = &f.robot;
    let mut robot = entity("robot".into(), f.t_s);
    robot.cylinders.push(cylinder(r.x, r.y, header.robot_radius_m, 0.4, color(0.1, 0.7, 0.2, 0.9)));
    robot.arrows.push(Arrow {
        pose: Pose { position: point(r.x, r.y, 0.45), orientation: yaw(r.theta) },
        shaft_length: header.robot_radius_m,
        shaft_diameter: 0.05,
        head_length: 0.15,
        head_diameter: 0.12,
        color: color(0.0, 0.3, 0.0, 1.0),
    });
    entities.push(robot);
    // People who left the scene are deleted by id: entities live until replaced or deleted.
    SceneUpdate { deletions: Vec::new(), entities }
}

/// A line strip through `points` ([t, x, y, σ]) with a flat disc of radius σ at every
/// `disc_every`-th point and at the last.
fn strip_with_sigma(
    id: String,
    t_s: f64,
    points: &[[f64; 4]],
    disc_every: usize,
    c: Color,
    disc: Color,
) -> Entity {
    let mut e = entity(id, t_s);
    let every = disc_every.max(1);
    let last = points.len().saturating_sub(1);
    e.cylinders = points
        .iter()
        .enumerate()
        .filter(|(k, _)| k % every == every - 1 || *k == last)
        .map(|(_, p)| Cylinder {
            pose: at(p[1], p[2], 0.02),
            size: point(2.0 * p[3], 2.0 * p[3], 0.01),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: disc,
        })
        .collect();
    e.lines.push(line(0, 0.04, points.iter().map(|p| point(p[1], p[2], 0.05)).collect(), c));
    e
}

fn replace_all(t_s: f64, entities: Vec<Entity>) -> SceneUpdate {
    SceneUpdate { deletions: vec![Deletion { timestamp: stamp(t_s), kind: 1, id: "" }], entities }
}

/// `/forecast`: every person's forecast — a line strip each, and σ as a disc at its middle
/// and its end — as one entity replacing the last tick's (a deletion of all first).
pub(super) fn forecast(t_s: f64, people: &[ForecastFrame]) -> SceneUpdate {
    let mut all = entity("forecasts".into(), t_s);
    for p in people {
        let one = strip_with_sigma(
            String::new(),
            t_s,
            &p.points,
            p.points.len().div_ceil(2),
            color(0.2, 0.5, 0.9, 0.9),
            color(0.2, 0.5, 0.9, 0.12),
        );
        all.lines.extend(one.lines);
        all.cylinders.extend(one.cylinders);
    }
    replace_all(t_s, if people.is_empty() { Vec::new() } else { vec![all] })
}

/// `/plan`: the local plan, a disc of radius σ at each waypoint, replacing the last tick's.
pub(super) fn plan(t_s: f64, points: &[[f64; 4]]) -> SceneUpdate {
    let entities = if points.is_empty() {
        Vec::new()
    } else {
        vec![strip_with_sigma(
            "plan".into(),
            t_s,
            points,
            1,
            color(0.1, 0.7, 0.2, 1.0),
            color(0.1, 0.7, 0.2, 0.15),
        )]
    };
    replace_all(t_s, entities)
}

/// `/scan`: the scan in the `robot` frame.
pub(super) fn laser_scan(t_s: f64, scan: &ScanFrame) -> LaserScan<'_> {
    let n = scan.ranges_m.len();
    LaserScan {
        timestamp: stamp(t_s),
        frame_id: "robot",
        pose: at(0.0, 0.0, 0.3),
        start_angle: scan.angle_min_rad,
        end_angle: scan.angle_min_rad + scan.angle_increment_rad * n.saturating_sub(1) as f64,
        ranges: &scan.ranges_m,
        intensities: [],
    }
}

/// A path in the world frame.
pub(super) fn poses_in_world(t_s: f64, poses: &[Pose]) -> PosesInFrame<'_> {
    PosesInFrame { timestamp: stamp(t_s), frame_id: "world", poses }
}

/// `/tf`: `world` → `robot`.
pub(super) fn robot_transform(f: &Frame) -> FrameTransforms {
    FrameTransforms {
        transforms: [FrameTransform {
            timestamp: stamp(f.t_s),
            parent_frame_id: "world",
            child_frame_id: "robot",
            translation: point(f.robot.x, f.robot.y, 0.0),
            rotation: yaw(f.robot.theta),
        }],
    }
}
