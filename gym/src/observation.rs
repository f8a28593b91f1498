//! What the agent sees: the layouts of the four observation kinds, and their filling.
//!
//! Every vector is in the robot's frame (x ahead, y to its left), metres and seconds:
//! - `robot` (8): goal dx, goal dy, goal distance, velocity x, velocity y, turn rate, radius,
//!   preferred (largest) speed.
//! - `people` (N × 5) and `mask` (N): the N nearest people (by centre distance, then id):
//!   position x, y, velocity x, y, radius; rows past the people present are zero with mask 0.
//! - `crowdnav` (N × 13): CrowdNav's joint state, rotated into the robot-to-goal frame as its
//!   `rotate()` does: `dg, v_pref, theta, radius, vx, vy, px1, py1, vx1, vy1, radius1, da,
//!   radius_sum`, one row per person, nearest first, zero rows past the people present.
//! - `image` (2 × H × W, u8): the ego-centred, world-aligned image — channel 0 the static map
//!   (255 occupied), channel 1 the people as discs (255).
//! - `scan` (B): the lidar's ranges, m (a beam that returns nothing reads the maximum range).
//! - `plan` (12 × 2), when the agent is the kinematic planner: the first 12 waypoints of the
//!   pipeline's plan relative to the robot (the last repeated when it has fewer; zero when
//!   empty).
//!
//! People come from the oracle without a pipeline and from the pipeline's perception with
//! one, so a lidar pipeline's agent sees what its lidar tracker reports.

use socnav_core::{LaserScan, LocalPlan, OccupancyImage, RobotState, TrackedAgent, Tracks, Vec2};

use crate::spec::ObservationKind;

/// Waypoints of the pipeline's plan in the `plan` part.
pub const PLAN_POINTS: usize = 12;
/// Values per row of the `people` part.
pub const PERSON_VALUES: usize = 5;
/// Values of the `robot` part.
pub const ROBOT_VALUES: usize = 8;
/// Values per row of the `crowdnav` part.
pub const CROWDNAV_VALUES: usize = 13;

/// The element type of a part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// 32-bit float, unbounded.
    F32,
    /// Byte image, 0–255.
    U8,
    /// 0 or 1.
    Mask,
}

/// One named array of an observation.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Its key in the observation dictionary.
    pub name: &'static str,
    /// Its shape.
    pub shape: Vec<usize>,
    /// Its element type.
    pub dtype: Dtype,
}

impl Part {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether it holds no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The parts of one observation kind; `crowdnav` is one array, the others a dictionary.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The parts, in order.
    pub parts: Vec<Part>,
    /// The observation is its only part's array rather than a dictionary.
    pub single_array: bool,
}

/// One observation's values: floats and bytes of every part, in layout order, each part's
/// slice in its own dtype's buffer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObservationData {
    /// The f32 parts, concatenated.
    pub floats: Vec<f32>,
    /// The u8 and mask parts, concatenated.
    pub bytes: Vec<u8>,
}

/// Builds one kind's observation.
#[derive(Clone, Debug)]
pub struct Observer {
    kind: ObservationKind,
    max_people: usize,
    layout: Layout,
    nearest: Vec<(f64, u32, usize)>,
}

/// What an observation is made from, this step.
pub struct Sources<'a> {
    /// The robot.
    pub robot: &'a RobotState,
    /// Its preferred (largest) speed, m/s.
    pub v_pref_mps: f64,
    /// The people it knows of.
    pub people: &'a Tracks,
    /// The ego image of the static map.
    pub image: &'a OccupancyImage,
    /// The lidar scan.
    pub scan: &'a LaserScan,
    /// The pipeline's plan, when the agent tracks one.
    pub plan: Option<&'a LocalPlan>,
}

impl Observer {
    /// The observer of `kind` with `max_people` rows, an image of `image_side` cells, a scan
    /// of `beams` and, when `with_plan`, the pipeline's plan.
    pub fn new(
        kind: ObservationKind,
        max_people: usize,
        image_side: usize,
        beams: usize,
        with_plan: bool,
    ) -> Self {
        let robot = Part { name: "robot", shape: vec![ROBOT_VALUES], dtype: Dtype::F32 };
        let mut parts = match kind {
            ObservationKind::Tracks => vec![
                robot,
                Part { name: "people", shape: vec![max_people, PERSON_VALUES], dtype: Dtype::F32 },
                Part { name: "mask", shape: vec![max_people], dtype: Dtype::Mask },
            ],
            ObservationKind::CrowdNav => {
                vec![Part { name: "crowdnav", shape: vec![max_people, CROWDNAV_VALUES], dtype: Dtype::F32 }]
            }
            ObservationKind::Image => {
                vec![robot, Part { name: "image", shape: vec![2, image_side, image_side], dtype: Dtype::U8 }]
            }
            ObservationKind::Scan => {
                vec![robot, Part { name: "scan", shape: vec![beams], dtype: Dtype::F32 }]
            }
        };
        let single_array = kind == ObservationKind::CrowdNav && !with_plan;
        if with_plan {
            parts.push(Part { name: "plan", shape: vec![PLAN_POINTS, 2], dtype: Dtype::F32 });
        }
        Self { kind, max_people, layout: Layout { parts, single_array }, nearest: Vec::new() }
    }

    /// The layout it fills.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Fills `out` (resized to the layout) from `src`.
    pub fn fill(&mut self, src: &Sources<'_>, out: &mut ObservationData) {
        out.floats.clear();
        out.bytes.clear();
        self.sort_people(src.robot, src.people);
        let frame = RobotFrame::of(src.robot);
        match self.kind {
            ObservationKind::Tracks => {
                robot_part(src, &frame, &mut out.floats);
                self.people_part(src.people, &frame, out);
            }
            ObservationKind::CrowdNav => self.crowdnav_part(src, &mut out.floats),
            ObservationKind::Image => {
                robot_part(src, &frame, &mut out.floats);
                image_part(src.image, src.people, &mut out.bytes);
            }
            ObservationKind::Scan => {
                robot_part(src, &frame, &mut out.floats);
                let n = src.scan.count as usize;
                let max = src.scan.range_max_m as f32;
                out.floats
                    .extend(src.scan.ranges_m[..n].iter().map(|r| if r.is_finite() { *r } else { max }));
                let beams = self.layout.parts[1].len();
                out.floats.resize(ROBOT_VALUES + beams, max);
            }
        }
        if let Some(plan) = src.plan {
            plan_part(plan, &frame, &mut out.floats);
        }
    }

    fn sort_people(&mut self, robot: &RobotState, people: &Tracks) {
        self.nearest.clear();
        let p = robot.pose.position;
        self.nearest
            .extend(people.as_slice().iter().enumerate().map(|(k, a)| (a.position.distance(p), a.id, k)));
        self.nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        self.nearest.truncate(self.max_people);
    }

    fn people_part(&self, people: &Tracks, frame: &RobotFrame, out: &mut ObservationData) {
        for &(_, _, k) in &self.nearest {
            let a = &people.as_slice()[k];
            let (p, v) = (frame.point(a.position), frame.vector(a.velocity));
            out.floats.extend([p.x, p.y, v.x, v.y, a.radius_m].map(|x| x as f32));
        }
        let shown = self.nearest.len();
        out.floats.resize(ROBOT_VALUES + self.max_people * PERSON_VALUES, 0.0);
        out.bytes.extend((0..self.max_people).map(|k| u8::from(k < shown)));
    }

    fn crowdnav_part(&self, src: &Sources<'_>, out: &mut Vec<f32>) {
        let r = src.robot;
        let (p, v) = (r.pose.position, r.velocity);
        let to_goal = r.goal - p;
        let rot = to_goal.y.atan2(to_goal.x);
        let (c, s) = (rot.cos(), rot.sin());
        let turn = |x: Vec2| Vec2::new(x.x * c + x.y * s, x.y * c - x.x * s);
        let theta = match r.kinematics {
            socnav_core::Kinematics::Unicycle => r.pose.theta_rad - rot,
            socnav_core::Kinematics::Holonomic => 0.0,
        };
        let own = turn(v);
        for &(_, _, k) in &self.nearest {
            let a: &TrackedAgent = &src.people.as_slice()[k];
            let (rel, vel) = (turn(a.position - p), turn(a.velocity));
            out.extend(
                [
                    to_goal.norm(),
                    src.v_pref_mps,
                    theta,
                    r.radius_m,
                    own.x,
                    own.y,
                    rel.x,
                    rel.y,
                    vel.x,
                    vel.y,
                    a.radius_m,
                    p.distance(a.position),
                    r.radius_m + a.radius_m,
                ]
                .map(|x| x as f32),
            );
        }
        out.resize(self.max_people * CROWDNAV_VALUES, 0.0);
    }
}

/// The robot's frame: world points and vectors into it.
struct RobotFrame {
    origin: Vec2,
    theta_rad: f64,
}

impl RobotFrame {
    fn of(robot: &RobotState) -> Self {
        Self { origin: robot.pose.position, theta_rad: robot.pose.theta_rad }
    }
    fn point(&self, p: Vec2) -> Vec2 {
        (p - self.origin).rotated(-self.theta_rad)
    }
    fn vector(&self, v: Vec2) -> Vec2 {
        v.rotated(-self.theta_rad)
    }
}

fn robot_part(src: &Sources<'_>, frame: &RobotFrame, out: &mut Vec<f32>) {
    let r = src.robot;
    let (goal, v) = (frame.point(r.goal), frame.vector(r.velocity));
    out.extend(
        [goal.x, goal.y, goal.norm(), v.x, v.y, r.omega_rad_s, r.radius_m, src.v_pref_mps].map(|x| x as f32),
    );
}

fn plan_part(plan: &LocalPlan, frame: &RobotFrame, out: &mut Vec<f32>) {
    let points = plan.as_slice();
    for k in 0..PLAN_POINTS {
        let p = points.get(k).or(points.last()).map_or(Vec2::ZERO, |w| frame.point(w.position));
        out.extend([p.x as f32, p.y as f32]);
    }
}

/// The static map and the people as discs, two channels of the image's grid.
fn image_part(image: &OccupancyImage, people: &Tracks, out: &mut Vec<u8>) {
    let (w, h) = (image.columns(), image.rows());
    out.extend_from_slice(image.data());
    let start = out.len();
    out.resize(start + w * h, 0);
    let res = image.resolution_m;
    if res <= 0.0 {
        return;
    }
    let people_channel = &mut out[start..];
    for a in people.as_slice() {
        let c = (a.position - image.origin) * (1.0 / res);
        let r = a.radius_m / res;
        let (x0, x1) = ((c.x - r).floor().max(0.0) as usize, ((c.x + r).ceil().max(0.0) as usize).min(w));
        let (y0, y1) = ((c.y - r).floor().max(0.0) as usize, ((c.y + r).ceil().max(0.0) as usize).min(h));
        for iy in y0..y1 {
            for ix in x0..x1 {
                let centre = Vec2::new(ix as f64 + 0.5, iy as f64 + 0.5);
                if centre.distance(c) <= r {
                    people_channel[iy * w + ix] = 255;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::Pose2;

    fn people(list: &[(u32, f64, f64)]) -> Tracks {
        let mut t = Tracks::EMPTY;
        for &(id, x, y) in list {
            t.push(TrackedAgent {
                id,
                position: Vec2::new(x, y),
                velocity: Vec2::new(1.0, 0.0),
                radius_m: 0.3,
                ..TrackedAgent::default()
            })
            .unwrap();
        }
        t
    }

    fn robot() -> RobotState {
        RobotState {
            pose: Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2),
            goal: Vec2::new(1.0, 5.0),
            radius_m: 0.3,
            ..RobotState::default()
        }
    }

    fn fill(kind: ObservationKind, tracks: &Tracks, image: &OccupancyImage) -> (Observer, ObservationData) {
        let mut o = Observer::new(kind, 2, image.columns(), 4, false);
        let mut scan = LaserScan { count: 3, range_max_m: 10.0, ..LaserScan::default() };
        scan.ranges_m[..3].copy_from_slice(&[1.0, f32::NAN, 2.0]);
        let src =
            Sources { robot: &robot(), v_pref_mps: 1.0, people: tracks, image, scan: &scan, plan: None };
        let mut out = ObservationData::default();
        o.fill(&src, &mut out);
        (o, out)
    }

    #[test]
    fn tracks_are_the_nearest_people_in_the_robot_frame_padded_and_masked() {
        // Robot at (1, 0) facing +y: a person at (1, 2) is 2 m ahead; one at (0, 0) 1 m to
        // its left; the third, farthest, is left out (two rows).
        let (o, out) = fill(
            ObservationKind::Tracks,
            &people(&[(7, 1.0, 9.0), (3, 1.0, 2.0), (4, 0.0, 0.0)]),
            &OccupancyImage::EMPTY,
        );
        let sizes: Vec<usize> = o.layout().parts.iter().map(Part::len).collect();
        assert_eq!(sizes, [8, 10, 2]);
        assert_eq!(out.floats.len(), 18);
        let close = |a: f32, b: f64| (a as f64 - b).abs() < 1e-6;
        // Goal 5 m ahead.
        assert!(close(out.floats[0], 5.0) && close(out.floats[1], 0.0) && close(out.floats[2], 5.0));
        // Nearest first: id 4 at 1 m to the left (y = +1), moving +x world = −y robot frame.
        assert!(close(out.floats[8], 0.0) && close(out.floats[9], 1.0), "{:?}", &out.floats[8..13]);
        assert!(close(out.floats[10], 0.0) && close(out.floats[11], -1.0));
        assert!(close(out.floats[13], 2.0) && close(out.floats[14], 0.0));
        assert_eq!(out.bytes, [1, 1]);
        let (_, out) = fill(ObservationKind::Tracks, &people(&[(3, 1.0, 2.0)]), &OccupancyImage::EMPTY);
        assert_eq!(out.bytes, [1, 0]);
        assert!(out.floats[13..18].iter().all(|x| *x == 0.0));
    }

    #[test]
    fn crowdnav_rows_are_its_rotated_joint_state() {
        let (_, out) = fill(ObservationKind::CrowdNav, &people(&[(3, 1.0, 2.0)]), &OccupancyImage::EMPTY);
        assert_eq!(out.floats.len(), 26);
        // The goal is straight along +y, so the rotated frame is the robot's own here.
        let row = &out.floats[..13];
        let want = [5.0, 1.0, 0.0, 0.3, 0.0, 0.0, 2.0, 0.0, 0.0, -1.0, 0.3, 2.0, 0.6];
        for (k, (a, b)) in row.iter().zip(want).enumerate() {
            assert!((*a as f64 - b).abs() < 1e-6, "column {k}: {a} vs {b}");
        }
        assert!(out.floats[13..].iter().all(|x| *x == 0.0));
    }

    #[test]
    fn the_image_has_the_map_and_the_people_and_the_scan_its_ranges() {
        let mut image = OccupancyImage::EMPTY;
        image.reshape(10, 10, 0.1, Vec2::new(0.5, 0.0)).unwrap();
        image.data_mut()[0] = 255;
        let (o, out) = fill(ObservationKind::Image, &people(&[(3, 1.0, 0.5)]), &image);
        assert_eq!(o.layout().parts[1].shape, [2, 10, 10]);
        assert_eq!(out.bytes.len(), 200);
        assert_eq!(out.bytes[0], 255);
        // The person's centre (1.0, 0.5) is cell (5, 5) of the people channel.
        assert_eq!(out.bytes[100 + 5 * 10 + 5], 255);
        assert_eq!(out.bytes[100], 0);
        let (_, out) = fill(ObservationKind::Scan, &people(&[]), &image);
        assert_eq!(&out.floats[8..], [1.0, 10.0, 2.0, 10.0]);
    }
}
