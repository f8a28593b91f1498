//! [`WriteJson`] for each Foxglove message and its parts, field for field in the order of the
//! structs' `Serialize` (what the byte-for-byte test compares against), each field at the
//! viewer's default left out as `Serialize` leaves it out.

use super::super::{
    Arrow, Color, Cylinder, Deletion, Entity, FrameTransform, FrameTransforms, LaserScan, Line, Pose,
    PosesInFrame, Quaternion, SceneUpdate, Sphere, Text, Time, Triangles, Vector3,
};
use super::{write_mm, Object, WriteJson};

impl WriteJson for Time {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("sec"), &self.sec);
        o.field(key!("nsec"), &self.nsec);
        o.close();
    }
}

impl WriteJson for Vector3 {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        for (key, mm) in [(key!("x"), self.x_mm), (key!("y"), self.y_mm), (key!("z"), self.z_mm)] {
            if mm != 0 {
                write_mm(o.key(key), mm);
            }
        }
        o.close();
    }
}

impl WriteJson for Quaternion {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        for (key, v) in [(key!("x"), self.x), (key!("y"), self.y), (key!("z"), self.z)] {
            if v != 0.0 {
                o.field(key, &v);
            }
        }
        o.field(key!("w"), &self.w);
        o.close();
    }
}

impl WriteJson for Pose {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("position"), &self.position);
        if !self.orientation.is_identity() {
            o.field(key!("orientation"), &self.orientation);
        }
        o.close();
    }
}

impl WriteJson for Color {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(self.0.text.as_bytes());
    }
}

/// A primitive's pose, left out at the origin.
fn pose_unless_origin(o: &mut Object, pose: &Pose) {
    if !pose.is_origin() {
        o.field(key!("pose"), pose);
    }
}

/// A solid's three fields (a cylinder's scales are left at their default).
fn write_solid(out: &mut Vec<u8>, pose: &Pose, size: &Vector3, color: &Color) {
    let mut o = Object::open(out);
    pose_unless_origin(&mut o, pose);
    o.field(key!("size"), size);
    o.field(key!("color"), color);
    o.close();
}

impl WriteJson for Cylinder {
    fn write_json(&self, out: &mut Vec<u8>) {
        write_solid(out, &self.pose, &self.size, &self.color);
    }
}

impl WriteJson for Sphere {
    fn write_json(&self, out: &mut Vec<u8>) {
        write_solid(out, &self.pose, &self.size, &self.color);
    }
}

impl WriteJson for Arrow {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field(key!("shaft_length"), &self.shaft_length);
        o.field(key!("shaft_diameter"), &self.shaft_diameter);
        o.field(key!("head_length"), &self.head_length);
        o.field(key!("head_diameter"), &self.head_diameter);
        o.field(key!("color"), &self.color);
        o.close();
    }
}

impl WriteJson for Line {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("type"), &self.kind);
        pose_unless_origin(&mut o, &self.pose);
        o.field(key!("thickness"), &self.thickness);
        o.field(key!("points"), &self.points[..]);
        o.field(key!("color"), &self.color);
        o.close();
    }
}

impl WriteJson for Text {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field(key!("billboard"), &self.billboard);
        o.field(key!("font_size"), &self.font_size);
        o.field(key!("scale_invariant"), &self.scale_invariant);
        o.field(key!("color"), &self.color);
        o.field(key!("text"), &self.text[..]);
        o.close();
    }
}

impl WriteJson for Triangles {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field(key!("points"), &self.points[..]);
        o.field(key!("color"), &self.color);
        o.field(key!("indices"), &self.indices[..]);
        o.close();
    }
}

impl WriteJson for Entity {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("timestamp"), &self.timestamp);
        o.field(key!("frame_id"), &self.frame_id[..]);
        o.field(key!("id"), &self.id[..]);
        if self.frame_locked {
            o.field(key!("frame_locked"), &true);
        }
        o.list_unless_empty(key!("arrows"), &self.arrows);
        o.list_unless_empty(key!("spheres"), &self.spheres);
        o.list_unless_empty(key!("cylinders"), &self.cylinders);
        o.list_unless_empty(key!("lines"), &self.lines);
        o.list_unless_empty(key!("triangles"), &self.triangles);
        o.list_unless_empty(key!("texts"), &self.texts);
        o.close();
    }
}

impl WriteJson for Deletion {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("timestamp"), &self.timestamp);
        o.field(key!("type"), &self.kind);
        o.field(key!("id"), &self.id[..]);
        o.close();
    }
}

impl WriteJson for SceneUpdate {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.list_unless_empty(key!("deletions"), &self.deletions);
        o.field(key!("entities"), &self.entities[..]);
        o.close();
    }
}

impl WriteJson for PosesInFrame<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("timestamp"), &self.timestamp);
        o.field(key!("frame_id"), self.frame_id);
        o.field(key!("poses"), self.poses);
        o.close();
    }
}

impl WriteJson for FrameTransform<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("timestamp"), &self.timestamp);
        o.field(key!("parent_frame_id"), self.parent_frame_id);
        o.field(key!("child_frame_id"), self.child_frame_id);
        o.field(key!("translation"), &self.translation);
        if !self.rotation.is_identity() {
            o.field(key!("rotation"), &self.rotation);
        }
        o.close();
    }
}

impl WriteJson for FrameTransforms<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("transforms"), &self.transforms[..]);
        o.close();
    }
}

impl WriteJson for LaserScan<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field(key!("timestamp"), &self.timestamp);
        o.field(key!("frame_id"), self.frame_id);
        o.field(key!("pose"), &self.pose);
        o.field(key!("start_angle"), &self.start_angle);
        o.field(key!("end_angle"), &self.end_angle);
        o.field(key!("ranges"), self.ranges);
        o.field(key!("intensities"), &[0u8; 0][..]);
        o.close();
    }
}
