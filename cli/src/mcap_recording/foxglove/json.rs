//! The Foxglove messages written as JSON straight into the message buffer ([`WriteJson`]): the
//! very bytes `serde_json` writes for them from their `Serialize` impls (the tests hold every
//! kind of message to that, byte for byte), without going through a serializer for every key
//! and number. A recorded evaluation writes about sixty points a tick, and `serde_json` spent
//! about 700 instructions on each (`valgrind --tool=callgrind`, `socnav convert` of an episode),
//! most of them writing keys; here a key is a constant copied in, a number still printed by
//! `zmij` and `itoa`, the crates `serde_json` itself prints numbers with.

use super::{
    Arrow, Color, Cylinder, Deletion, Entity, FrameTransform, FrameTransforms, LaserScan, Line, Pose,
    PosesInFrame, Quaternion, SceneUpdate, Sphere, Text, Time, Triangles, Vector3,
};

/// A message that writes itself as JSON.
pub(in crate::mcap_recording) trait WriteJson {
    /// Appends the JSON text to `out`.
    fn write_json(&self, out: &mut Vec<u8>);
}

/// An object being written: its keys and values in order, a comma between each two.
struct Object<'a> {
    out: &'a mut Vec<u8>,
    empty: bool,
}

impl<'a> Object<'a> {
    fn open(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Object { out, empty: true }
    }

    /// Starts the entry `key` (a plain name, nothing in it to escape) and returns where its
    /// value goes.
    fn key(&mut self, key: &str) -> &mut Vec<u8> {
        if !self.empty {
            self.out.push(b',');
        }
        self.empty = false;
        self.out.push(b'"');
        self.out.extend_from_slice(key.as_bytes());
        self.out.extend_from_slice(b"\":");
        self.out
    }

    fn field<T: WriteJson + ?Sized>(&mut self, key: &str, value: &T) {
        value.write_json(self.key(key));
    }

    /// The entry, unless `items` is empty (the messages leave empty lists out).
    fn list_unless_empty<T: WriteJson>(&mut self, key: &str, items: &[T]) {
        if !items.is_empty() {
            self.field(key, items);
        }
    }

    fn close(self) {
        self.out.push(b'}');
    }
}

impl WriteJson for f32 {
    fn write_json(&self, out: &mut Vec<u8>) {
        if self.is_finite() {
            out.extend_from_slice(zmij::Buffer::new().format_finite(*self).as_bytes());
        } else {
            out.extend_from_slice(b"null");
        }
    }
}

impl WriteJson for f64 {
    fn write_json(&self, out: &mut Vec<u8>) {
        if self.is_finite() {
            out.extend_from_slice(zmij::Buffer::new().format_finite(*self).as_bytes());
        } else {
            out.extend_from_slice(b"null");
        }
    }
}

impl WriteJson for u64 {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(itoa::Buffer::new().format(*self).as_bytes());
    }
}

impl WriteJson for u32 {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(itoa::Buffer::new().format(*self).as_bytes());
    }
}

impl WriteJson for u8 {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(itoa::Buffer::new().format(*self).as_bytes());
    }
}

impl WriteJson for bool {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(if *self { b"true" } else { b"false" });
    }
}

impl WriteJson for str {
    fn write_json(&self, out: &mut Vec<u8>) {
        // Ids and frame names, but escaped as any string would be.
        serde_json::to_writer(out, self).expect("a string is always JSON");
    }
}

impl<T: WriteJson> WriteJson for Option<T> {
    fn write_json(&self, out: &mut Vec<u8>) {
        match self {
            Some(v) => v.write_json(out),
            None => out.extend_from_slice(b"null"),
        }
    }
}

impl<T: WriteJson> WriteJson for [T] {
    fn write_json(&self, out: &mut Vec<u8>) {
        out.push(b'[');
        for (k, item) in self.iter().enumerate() {
            if k > 0 {
                out.push(b',');
            }
            item.write_json(out);
        }
        out.push(b']');
    }
}

impl WriteJson for Time {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("sec", &self.sec);
        o.field("nsec", &self.nsec);
        o.close();
    }
}

impl WriteJson for Vector3 {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        for (key, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if v != 0.0 {
                o.field(key, &v);
            }
        }
        o.close();
    }
}

impl WriteJson for Quaternion {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        for (key, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if v != 0.0 {
                o.field(key, &v);
            }
        }
        o.field("w", &self.w);
        o.close();
    }
}

impl WriteJson for Pose {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("position", &self.position);
        if !self.orientation.is_identity() {
            o.field("orientation", &self.orientation);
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
        o.field("pose", pose);
    }
}

impl WriteJson for Cylinder {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field("size", &self.size);
        o.field("color", &self.color);
        o.close();
    }
}

impl WriteJson for Sphere {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field("size", &self.size);
        o.field("color", &self.color);
        o.close();
    }
}

impl WriteJson for Arrow {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field("shaft_length", &self.shaft_length);
        o.field("shaft_diameter", &self.shaft_diameter);
        o.field("head_length", &self.head_length);
        o.field("head_diameter", &self.head_diameter);
        o.field("color", &self.color);
        o.close();
    }
}

impl WriteJson for Line {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("type", &self.kind);
        pose_unless_origin(&mut o, &self.pose);
        o.field("thickness", &self.thickness);
        o.field("points", &self.points[..]);
        o.field("color", &self.color);
        o.close();
    }
}

impl WriteJson for Text {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field("billboard", &self.billboard);
        o.field("font_size", &self.font_size);
        o.field("scale_invariant", &self.scale_invariant);
        o.field("color", &self.color);
        o.field("text", &self.text[..]);
        o.close();
    }
}

impl WriteJson for Triangles {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        pose_unless_origin(&mut o, &self.pose);
        o.field("points", &self.points[..]);
        o.field("color", &self.color);
        o.field("indices", &self.indices[..]);
        o.close();
    }
}

impl WriteJson for Entity {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("timestamp", &self.timestamp);
        o.field("frame_id", &self.frame_id[..]);
        o.field("id", &self.id[..]);
        if self.frame_locked {
            o.field("frame_locked", &true);
        }
        o.list_unless_empty("arrows", &self.arrows);
        o.list_unless_empty("spheres", &self.spheres);
        o.list_unless_empty("cylinders", &self.cylinders);
        o.list_unless_empty("lines", &self.lines);
        o.list_unless_empty("triangles", &self.triangles);
        o.list_unless_empty("texts", &self.texts);
        o.close();
    }
}

impl WriteJson for Deletion {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("timestamp", &self.timestamp);
        o.field("type", &self.kind);
        o.field("id", &self.id[..]);
        o.close();
    }
}

impl WriteJson for SceneUpdate {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.list_unless_empty("deletions", &self.deletions);
        o.field("entities", &self.entities[..]);
        o.close();
    }
}

impl WriteJson for PosesInFrame<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("timestamp", &self.timestamp);
        o.field("frame_id", self.frame_id);
        o.field("poses", self.poses);
        o.close();
    }
}

impl WriteJson for FrameTransform<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("timestamp", &self.timestamp);
        o.field("parent_frame_id", self.parent_frame_id);
        o.field("child_frame_id", self.child_frame_id);
        o.field("translation", &self.translation);
        if !self.rotation.is_identity() {
            o.field("rotation", &self.rotation);
        }
        o.close();
    }
}

impl WriteJson for FrameTransforms<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("transforms", &self.transforms[..]);
        o.close();
    }
}

impl WriteJson for LaserScan<'_> {
    fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = Object::open(out);
        o.field("timestamp", &self.timestamp);
        o.field("frame_id", self.frame_id);
        o.field("pose", &self.pose);
        o.field("start_angle", &self.start_angle);
        o.field("end_angle", &self.end_angle);
        o.field("ranges", self.ranges);
        o.field("intensities", &[0u8; 0][..]);
        o.close();
    }
}
