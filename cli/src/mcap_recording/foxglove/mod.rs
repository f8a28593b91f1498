//! Foxglove's messages for the MCAP writer: the JSON Schemas under Foxglove's schema names
//! (what Foxglove matches to draw a channel), and the messages themselves as typed structs —
//! the scene, the forecasts, the plan, the laser scan, paths and transforms — built from a
//! recording's frames. Their `Serialize` impls say what each message's JSON is; the writer
//! writes that JSON with [`json`]'s faster writer, which the tests hold to `serde_json`'s output
//! of those impls byte for byte.
//!
//! Over 400 lines: one concern, Foxglove's wire format. The message structs keep their fields
//! private to this module so that only the builders below can make them (every field at the
//! viewer's default is left out, every number rounded once); split across files, each field
//! would have to be opened to the whole writer.

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::{json, Value};
use socnav_sim::recording::{Frame, RecordingHeader};
use socnav_sim::scenario::ObstacleSpec;
use socnav_sim::stage_frame::{ForecastFrame, ScanFrame};

mod json;
pub(super) use json::WriteJson;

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

/// A point or a size, in whole millimetres: the viewer channels carry positions to 1 mm (the
/// lossless `/socnav/frame` keeps the recording's digits). In the JSON a component is the `f32`
/// nearest its millimetres, as `serde_json` prints it (the shortest digits that read back as
/// that `f32`, which below 2^23 mm are the millimetres' own: [`json`] prints them from the
/// integer). A component at zero is left out: the viewer reads an absent component as 0
/// (Foxglove's and Lichtblick's `normalizeVector3`), and most points lie on the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Vector3 {
    pub(super) x_mm: i32,
    pub(super) y_mm: i32,
    pub(super) z_mm: i32,
}

impl Vector3 {
    /// The components as the JSON holds them.
    fn components(&self) -> [(&'static str, i32); 3] {
        [("x", self.x_mm), ("y", self.y_mm), ("z", self.z_mm)]
    }
}

/// The `f32` a component of `mm` millimetres is written as.
fn mm_f32(mm: i32) -> f32 {
    (f64::from(mm) / 1e3) as f32
}

impl Serialize for Vector3 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut out = s.serialize_struct("Vector3", 3)?;
        for (key, mm) in self.components() {
            if mm == 0 {
                out.skip_field(key)?;
            } else {
                out.serialize_field(key, &mm_f32(mm))?;
            }
        }
        out.end()
    }
}

/// A rotation. `x`, `y` and `z` at zero are left out (read as 0), `w` never: the viewer reads
/// a quaternion that is there with no `w` as `w` = 0, and only an absent one as the identity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Quaternion {
    x: f32,
    y: f32,
    z: f32,
    w: f32,
}

impl Quaternion {
    fn is_identity(&self) -> bool {
        *self == UNTURNED
    }
}

impl Serialize for Quaternion {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut out = s.serialize_struct("Quaternion", 4)?;
        for (key, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if v == 0.0 {
                out.skip_field(key)?;
            } else {
                out.serialize_field(key, &v)?;
            }
        }
        out.serialize_field("w", &self.w)?;
        out.end()
    }
}

/// A position and an orientation. An unturned orientation is left out (the viewer reads an
/// absent one as the identity), and a primitive's pose at the origin, unturned, altogether.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub(super) struct Pose {
    position: Vector3,
    #[serde(skip_serializing_if = "Quaternion::is_identity")]
    orientation: Quaternion,
}

impl Pose {
    fn is_origin(&self) -> bool {
        *self == ORIGIN
    }
}

/// The unturned pose at the origin, which the viewer assumes where a pose is absent.
const ORIGIN: Pose = Pose { position: Vector3 { x_mm: 0, y_mm: 0, z_mm: 0 }, orientation: UNTURNED };

/// The identity rotation.
const UNTURNED: Quaternion = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };

/// A constant piece of JSON, written as it is (checked once, on first use).
#[derive(Debug)]
struct Fragment {
    text: &'static str,
    raw: std::sync::OnceLock<Box<serde_json::value::RawValue>>,
}

impl Fragment {
    const fn new(text: &'static str) -> Self {
        Fragment { text, raw: std::sync::OnceLock::new() }
    }
}

impl Serialize for Fragment {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let raw = self.raw.get_or_init(|| {
            serde_json::value::RawValue::from_string(self.text.to_owned())
                .expect("a constant fragment is JSON")
        });
        raw.serialize(s)
    }
}

/// A colour of the fixed palette below, as Foxglove's `Color` object (r, g, b, a in 0..=1).
#[derive(Clone, Copy, Debug, Serialize)]
struct Color(&'static Fragment);

static MAP_DISC_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.4,"g":0.4,"b":0.4,"a":1.0}"#);
const MAP_DISC: Color = Color(&MAP_DISC_FRAGMENT);
static MAP_WALL_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.3,"g":0.3,"b":0.3,"a":1.0}"#);
const MAP_WALL: Color = Color(&MAP_WALL_FRAGMENT);
static GOAL_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.9,"g":0.1,"b":0.1,"a":0.6}"#);
const GOAL: Color = Color(&GOAL_FRAGMENT);
static PERSON_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.2,"g":0.5,"b":0.9,"a":0.8}"#);
const PERSON: Color = Color(&PERSON_FRAGMENT);
/// A person who does not react to the robot (see `PedestrianFrame::sees_robot`).
static PERSON_UNAWARE_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.95,"g":0.55,"b":0.1,"a":0.8}"#);
const PERSON_UNAWARE: Color = Color(&PERSON_UNAWARE_FRAGMENT);
static LABEL_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.0,"g":0.0,"b":0.0,"a":1.0}"#);
const LABEL: Color = Color(&LABEL_FRAGMENT);
static ROBOT_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.1,"g":0.7,"b":0.2,"a":0.9}"#);
const ROBOT: Color = Color(&ROBOT_FRAGMENT);
static HEADING_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.0,"g":0.3,"b":0.0,"a":1.0}"#);
const HEADING: Color = Color(&HEADING_FRAGMENT);
static FORECAST_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.2,"g":0.5,"b":0.9,"a":0.9}"#);
const FORECAST: Color = Color(&FORECAST_FRAGMENT);
static FORECAST_SIGMA_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.2,"g":0.5,"b":0.9,"a":0.12}"#);
const FORECAST_SIGMA: Color = Color(&FORECAST_SIGMA_FRAGMENT);
static PLAN_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.1,"g":0.7,"b":0.2,"a":1.0}"#);
const PLAN: Color = Color(&PLAN_FRAGMENT);
static PLAN_SIGMA_FRAGMENT: Fragment = Fragment::new(r#"{"r":0.1,"g":0.7,"b":0.2,"a":0.15}"#);
const PLAN_SIGMA: Color = Color(&PLAN_SIGMA_FRAGMENT);
/// Every colour, for the test that checks them.
#[cfg(test)]
const PALETTE: [Color; 12] = [
    MAP_DISC,
    MAP_WALL,
    GOAL,
    PERSON,
    PERSON_UNAWARE,
    LABEL,
    ROBOT,
    HEADING,
    FORECAST,
    FORECAST_SIGMA,
    PLAN,
    PLAN_SIGMA,
];

/// A cylinder (`bottom_scale` and `top_scale` left at the viewer's default, 1: a straight one).
#[derive(Debug, Serialize)]
struct Cylinder {
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    size: Vector3,
    color: Color,
}

#[derive(Debug, Serialize)]
struct Sphere {
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    size: Vector3,
    color: Color,
}

#[derive(Debug, Serialize)]
struct Arrow {
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    shaft_length: f64,
    shaft_diameter: f64,
    head_length: f64,
    head_diameter: f64,
    color: Color,
}

/// `type`: 0 line strip, 2 line list (one colour, every point in order: `colors` and
/// `indices` left out, as is `scale_invariant`, false).
#[derive(Debug, Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    thickness: f64,
    points: Vec<Vector3>,
    color: Color,
}

#[derive(Debug, Serialize)]
struct Text {
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: String,
}

/// A triangle list (`TrianglePrimitive`): each three of `indices` a triangle of `points`.
#[derive(Debug, Serialize)]
struct Triangles {
    #[serde(skip_serializing_if = "Pose::is_origin")]
    pose: Pose,
    points: Vec<Vector3>,
    color: Color,
    indices: Vec<u32>,
}

/// `foxglove.SceneEntity`. Fields at the viewer's default are left out (Foxglove and
/// Lichtblick read a partial message, an absent list as empty, `frame_locked` as false), which
/// keeps every tick's messages short: an eval that records pays for its bytes.
#[derive(Debug, Serialize)]
/// `lifetime` is left at its default (0: until replaced or deleted).
struct Entity {
    timestamp: Time,
    frame_id: Cow<'static, str>,
    id: String,
    /// Drawn in its frame as that frame moves (the robot's footprint, in `robot`).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    frame_locked: bool,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    arrows: Vec<Arrow>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    spheres: Vec<Sphere>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    cylinders: Vec<Cylinder>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    lines: Vec<Line>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    triangles: Vec<Triangles>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    texts: Vec<Text>,
}

/// `foxglove.SceneEntityDeletion`; `type` 0 deletes the entity `id`, 1 every entity.
#[derive(Debug, Serialize)]
struct Deletion {
    timestamp: Time,
    #[serde(rename = "type")]
    kind: u8,
    id: String,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Serialize)]
pub(super) struct SceneUpdate {
    #[serde(skip_serializing_if = "Vec::is_empty")]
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
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: &'a str,
    translation: Vector3,
    #[serde(skip_serializing_if = "Quaternion::is_identity")]
    rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Serialize)]
pub(super) struct FrameTransforms<'a> {
    transforms: Vec<FrameTransform<'a>>,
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

/// `x` rounded to `1 / scale`: the viewer channels carry rotations to 1e-5 (a heading to
/// 2e-5 rad), as positions to 1 mm, so that their JSON stays short (the lossless `/socnav/frame`
/// keeps the recording's digits).
fn rounded(x: f64, scale: f64) -> f32 {
    ((x * scale).round() / scale) as f32
}

/// `x` m in whole millimetres (NaN as 0, which is also how the viewer read the `null` that a
/// NaN used to be written as).
fn mm(x: f64) -> i32 {
    (x * 1e3).round() as i32
}

pub(super) fn point(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x_mm: mm(x), y_mm: mm(y), z_mm: mm(z) }
}

pub(super) fn yaw(theta: f64) -> Quaternion {
    Quaternion { x: 0.0, y: 0.0, z: rounded((theta / 2.0).sin(), 1e5), w: rounded((theta / 2.0).cos(), 1e5) }
}

/// A pose on the floor at (x, y), heading `theta`.
pub(super) fn pose(x: f64, y: f64, theta: f64) -> Pose {
    Pose { position: point(x, y, 0.0), orientation: yaw(theta) }
}

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: point(x, y, z), orientation: UNTURNED }
}

fn entity(id: String, t_s: f64) -> Entity {
    Entity {
        timestamp: stamp(t_s),
        frame_id: Cow::Borrowed("world"),
        id,
        frame_locked: false,
        arrows: Vec::new(),
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: Vec::new(),
        triangles: Vec::new(),
        texts: Vec::new(),
    }
}

fn cylinder(x: f64, y: f64, radius_m: f64, height_m: f64, c: Color) -> Cylinder {
    Cylinder {
        pose: at(x, y, height_m / 2.0),
        size: point(2.0 * radius_m, 2.0 * radius_m, height_m),
        color: c,
    }
}

fn line(kind: u8, thickness: f64, points: Vec<Vector3>, c: Color) -> Line {
    Line { kind, pose: at(0.0, 0.0, 0.0), thickness, points, color: c }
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
                e.cylinders.push(cylinder(center[0], center[1], *radius_m, 0.5, MAP_DISC))
            }
        }
    }
    e.lines.push(line(2, 0.05, points, MAP_WALL));
    e
}

fn person_id(id: u32) -> String {
    format!("person-{id}")
}

/// The people on the viewer's scene: after [`scene`] on a frame, exactly that frame's people.
/// A person's cylinder and label are sent once, in their own frame and locked to it, and
/// again only when their colour changes; `/tf` moves them every step (a transform is a third
/// of the bytes of a cylinder and a label, and `/scene` was the largest viewer channel).
#[derive(Debug, Default)]
pub(super) struct PeopleDrawn {
    drawn: BTreeMap<u32, Drawn>,
}

/// One person on the viewer's scene.
#[derive(Debug)]
struct Drawn {
    /// Their entity id and frame name, `person-<id>` (kept: `/tf` names it every step).
    frame: String,
    /// Whether they were last drawn as reacting to the robot.
    sees_robot: bool,
}

/// `/scene`: the map, the goal and the robot (locked to the `robot` frame, which `/tf` moves)
/// in the first message; each person when they first appear and whenever their colour
/// (whether they react to the robot) changes, locked to their own frame, which `/tf` moves;
/// the people drawn before and not in `f` are deleted (an entity lives until it is replaced
/// or deleted). A step with nothing new is an empty update.
pub(super) fn scene(
    header: &RecordingHeader,
    f: &Frame,
    first: bool,
    people: &mut PeopleDrawn,
) -> SceneUpdate {
    let mut entities = Vec::new();
    if first {
        entities.push(map_entity(&header.obstacles));
        let mut goal = entity("goal".into(), f.t_s);
        let d = 2.0 * header.goal_tolerance_m;
        goal.spheres.push(Sphere {
            pose: at(header.goal[0], header.goal[1], 0.05),
            size: point(d, d, 0.1),
            color: GOAL,
        });
        entities.push(goal);
    }
    let mut deletions = Vec::new();
    people.drawn.retain(|id, drawn| {
        let here = f.pedestrians.iter().any(|p| p.id == *id);
        if !here {
            deletions.push(Deletion {
                timestamp: stamp(f.t_s),
                kind: 0,
                id: std::mem::take(&mut drawn.frame),
            });
        }
        here
    });
    for p in &f.pedestrians {
        let drawn = people
            .drawn
            .entry(p.id)
            .or_insert_with(|| Drawn { frame: person_id(p.id), sees_robot: !p.sees_robot });
        if drawn.sees_robot == p.sees_robot {
            continue;
        }
        drawn.sees_robot = p.sees_robot;
        let mut e = entity(drawn.frame.clone(), f.t_s);
        e.frame_id = Cow::Owned(drawn.frame.clone());
        e.frame_locked = true;
        let colour = if p.sees_robot { PERSON } else { PERSON_UNAWARE };
        e.cylinders.push(cylinder(0.0, 0.0, p.radius_m, 1.7, colour));
        e.texts.push(Text {
            pose: at(0.0, 0.0, 1.9),
            billboard: true,
            font_size: 12.0,
            scale_invariant: true,
            color: LABEL,
            text: p.id.to_string(),
        });
        entities.push(e);
    }
    if first {
        entities.push(robot_entity(header, f.t_s));
    }
    SceneUpdate { deletions, entities }
}

/// The robot's footprint and heading arrow, once: in the `robot` frame and locked to it, so
/// the viewer moves it with `/tf` instead of every `/scene` message carrying it again.
fn robot_entity(header: &RecordingHeader, t_s: f64) -> Entity {
    let mut robot = entity("robot".into(), t_s);
    robot.frame_id = Cow::Borrowed("robot");
    robot.frame_locked = true;
    robot.cylinders.push(cylinder(0.0, 0.0, header.robot_radius_m, 0.4, ROBOT));
    robot.arrows.push(Arrow {
        pose: at(0.0, 0.0, 0.45),
        shaft_length: header.robot_radius_m,
        shaft_diameter: 0.05,
        head_length: 0.15,
        head_diameter: 0.12,
        color: HEADING,
    });
    robot
}

/// How far a drawn forecast or plan may stray from its points, m: its centre line and the
/// edges of its σ band keep only the points they need to pass within this of every point
/// ([`simplified`]), so a straight constant-velocity forecast whose σ grows linearly is drawn
/// from its two ends instead of its dozen points.
pub(super) const LINE_TOLERANCE_M: f64 = 0.005;

/// The indices of `points` ([t, x, y, σ]) a drawing keeps (Ramer–Douglas–Peucker, the first
/// and last always, in order): between two kept points, every point lies within `tolerance_m`
/// of the segment joining them, and its σ within `tolerance_m` of the σ interpolated there.
pub(super) fn simplified(points: &[[f64; 4]], tolerance_m: f64) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut spans = vec![(0, n - 1)];
    while let Some((a, b)) = spans.pop() {
        let (pa, pb) = (points[a], points[b]);
        let (dx, dy) = (pb[1] - pa[1], pb[2] - pa[2]);
        let length2 = dx * dx + dy * dy;
        let off = |k: usize| {
            let p = points[k];
            let (ex, ey) = (p[1] - pa[1], p[2] - pa[2]);
            let along = if length2 > 0.0 { ((ex * dx + ey * dy) / length2).clamp(0.0, 1.0) } else { 0.0 };
            // √(x² + y²) rather than `hypot`, whose overflow-safe exactness a drawing to the
            // millimetre does not need, at a fraction of its cost (every point, every tick).
            let (sx, sy) = (ex - along * dx, ey - along * dy);
            let sideways = (sx * sx + sy * sy).sqrt();
            let share = (k - a) as f64 / (b - a) as f64;
            sideways.max((p[3] - (pa[3] + share * (pb[3] - pa[3]))).abs())
        };
        let farthest = (a + 1..b).map(|k| (k, off(k))).max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((k, _)) = farthest.filter(|(_, d)| *d > tolerance_m) {
            keep[k] = true;
            spans.push((a, k));
            spans.push((k, b));
        }
    }
    (0..n).filter(|k| keep[*k]).collect()
}

/// Heights of a drawn path's centre line and of its σ band over the floor, m: given once, in
/// their primitive's pose, rather than with every point.
const CENTRE_Z_M: f64 = 0.05;
const BAND_Z_M: f64 = 0.02;

/// Lines and σ bands of several paths, drawn as one entity: the centre lines as one line list,
/// the bands (a strip of ±σ either side of the centre line, two triangles a segment, vertices
/// shared by index) as one triangle list.
#[derive(Default)]
struct Bands {
    centre: Vec<Vector3>,
    band: Vec<Vector3>,
    indices: Vec<u32>,
}

impl Bands {
    /// Room for paths of `points` points in all (at most what they draw), so that adding them
    /// grows nothing.
    fn with_room(points: usize) -> Self {
        Bands {
            centre: Vec::with_capacity(2 * points),
            band: Vec::with_capacity(2 * points),
            indices: Vec::with_capacity(6 * points),
        }
    }

    /// Adds the path through `points` ([t, x, y, σ]).
    fn add(&mut self, points: &[[f64; 4]]) {
        let kept: Vec<[f64; 4]> =
            simplified(points, LINE_TOLERANCE_M).into_iter().map(|k| points[k]).collect();
        for w in kept.windows(2) {
            self.centre.extend([point(w[0][1], w[0][2], 0.0), point(w[1][1], w[1][2], 0.0)]);
        }
        if kept.len() < 2 {
            return;
        }
        let first = self.band.len() as u32;
        for (k, p) in kept.iter().enumerate() {
            // The normal at a point: of the direction from its neighbour before to its neighbour after.
            let (before, after) = (kept[k.saturating_sub(1)], kept[(k + 1).min(kept.len() - 1)]);
            let (dx, dy) = (after[1] - before[1], after[2] - before[2]);
            let norm = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if norm > 1e-12 { (-dy / norm, dx / norm) } else { (0.0, 0.0) };
            let s = p[3].max(0.0);
            self.band
                .extend([point(p[1] + nx * s, p[2] + ny * s, 0.0), point(p[1] - nx * s, p[2] - ny * s, 0.0)]);
        }
        for k in 0..kept.len() as u32 - 1 {
            let (l0, r0, l1, r1) = (first + 2 * k, first + 2 * k + 1, first + 2 * k + 2, first + 2 * k + 3);
            self.indices.extend([l0, r0, l1, r0, r1, l1]);
        }
    }

    fn entity(self, id: &str, t_s: f64, line_colour: Color, band_colour: Color) -> Entity {
        let mut e = entity(id.into(), t_s);
        e.triangles.push(Triangles {
            pose: at(0.0, 0.0, BAND_Z_M),
            points: self.band,
            color: band_colour,
            indices: self.indices,
        });
        let mut centre = line(2, 0.04, self.centre, line_colour);
        centre.pose = at(0.0, 0.0, CENTRE_Z_M);
        e.lines.push(centre);
        e
    }
}

/// An update that replaces the entity `id` (an entity lives until one with its id replaces it,
/// so no deletion is needed): with `bands`, or with nothing drawn when there are none.
fn replacing(id: &str, t_s: f64, bands: Bands, line_colour: Color, band_colour: Color) -> SceneUpdate {
    let entity = if bands.centre.is_empty() {
        entity(id.into(), t_s)
    } else {
        bands.entity(id, t_s, line_colour, band_colour)
    };
    SceneUpdate { deletions: Vec::new(), entities: vec![entity] }
}

/// `/forecast`: every person's forecast — a line each and its ±σ band — as one entity,
/// `forecasts`, replacing the last tick's.
pub(super) fn forecast(t_s: f64, people: &[ForecastFrame]) -> SceneUpdate {
    let mut bands = Bands::with_room(people.iter().map(|p| p.points.len()).sum());
    for p in people {
        bands.add(&p.points);
    }
    replacing("forecasts", t_s, bands, FORECAST, FORECAST_SIGMA)
}

/// `/plan`: the local plan, a line and its ±σ band, as the entity `plan`, replacing the last tick's.
pub(super) fn plan(t_s: f64, points: &[[f64; 4]]) -> SceneUpdate {
    let mut bands = Bands::with_room(points.len());
    bands.add(points);
    replacing("plan", t_s, bands, PLAN, PLAN_SIGMA)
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

/// `/tf`: `world` → `robot`, and `world` → `person-<id>` for each person of the frame (drawn
/// by [`scene`] first: call it before this on the same frame).
pub(super) fn transforms<'a>(f: &Frame, people: &'a PeopleDrawn) -> FrameTransforms<'a> {
    let t = stamp(f.t_s);
    let mut transforms = Vec::with_capacity(1 + f.pedestrians.len());
    transforms.push(FrameTransform {
        timestamp: t,
        parent_frame_id: "world",
        child_frame_id: "robot",
        translation: point(f.robot.x, f.robot.y, 0.0),
        rotation: yaw(f.robot.theta),
    });
    for p in &f.pedestrians {
        let Some(drawn) = people.drawn.get(&p.id) else { continue };
        transforms.push(FrameTransform {
            timestamp: t,
            parent_frame_id: "world",
            child_frame_id: &drawn.frame,
            translation: point(p.x, p.y, 0.0),
            rotation: UNTURNED,
        });
    }
    FrameTransforms { transforms }
}

#[cfg(test)]
mod tests;
