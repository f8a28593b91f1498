//! `/socnav/frame`, the lossless copy of each frame inside an MCAP (CBOR): the frame exactly as
//! JSON Lines writes it, except in two ways that read back to the very same numbers.
//! - A scan's ranges are left out, because `/scan` (Foxglove's `LaserScan`, written for the
//!   same frame) already carries them, the very same `f32` numbers; reading back puts them in
//!   again ([`ScanRanges::fill`]).
//! - The forecasts' and the plan's points, which the recording keeps to the nanosecond and the
//!   millimetre ([`socnav_sim::stage_frame`]), are written as those whole numbers, each the
//!   change from the point before ([`KeptPath`]: a point of a forecast takes about 10 bytes
//!   instead of 37 as four `f64`, and the forecasts were three quarters of the frame). A path
//!   with a value that is not such a whole number (a recording from elsewhere, a `-0.0`) is
//!   written as floats, as before.
//!
//! So an MCAP still gives back the very recording that was written. [`FrameRecord`] is a
//! borrowed view of a [`Frame`] for writing, [`FrameWire`] what reads it (and the frames of
//! older files) back; the tests below hold both to `Frame`, field for field.

use serde::{Deserialize, Serialize};
use socnav_sim::recording::{Frame, PedestrianFrame, RobotFrame};
use socnav_sim::stage_frame::{ForecastFrame, ScanFrame, StageFrame};

/// A frame as `/socnav/frame` holds it.
#[derive(Serialize)]
pub(super) struct FrameRecord<'a> {
    t_s: f64,
    robot: &'a RobotFrame,
    cmd: &'a [f64; 3],
    /// Each person as an array, `[id, x, y, vx, vy, radius_m, sees_robot]`: a fifth fewer
    /// bytes than a map of those names.
    pedestrians_packed: Packed<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<&'a String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stages: Option<StagesRecord<'a>>,
}

#[derive(Serialize)]
struct StagesRecord<'a> {
    #[serde(skip_serializing_if = "Forecasts::is_empty")]
    forecast: Forecasts<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<&'a [[f64; 4]]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan_kept: Option<KeptPath>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scan: Option<ScanHeader>,
}

/// A scan without its ranges (they are on `/scan`).
#[derive(Serialize)]
struct ScanHeader {
    angle_min_rad: f64,
    angle_increment_rad: f64,
    range_min_m: f64,
    range_max_m: f64,
}

/// The people of a frame, each as a [`PackedPerson`].
struct Packed<'a>(&'a [PedestrianFrame]);

/// A person as `/socnav/frame` holds them: `[id, x, y, vx, vy, radius_m, sees_robot]`.
type PackedPerson = (u32, f64, f64, f64, f64, f64, bool);

impl Serialize for Packed<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|p| (p.id, p.x, p.y, p.vx, p.vy, p.radius_m, p.sees_robot)))
    }
}

/// The units a stage point's components are kept in, per unit of the value: t in ns; x, y
/// and σ in mm.
const KEPT_PER_UNIT: [f64; 4] = [1e9, 1e3, 1e3, 1e3];

/// `value` as a whole number of `1 / per_unit` that reads back as the very same `f64`, if it is
/// one. (Rounded half away from zero as `f64::round` does, in two instructions rather than a
/// call: for a value on the grid either rounding gives its number, and off the grid the check
/// fails either way.)
fn kept_units(value: f64, per_unit: f64) -> Option<i64> {
    let y = value * per_unit;
    // Past 2^52 a whole number no longer converts exactly; NaN and infinities are not numbers of units.
    if y.is_nan() || y.abs() >= 4.503_599_627_370_496e15 {
        return None;
    }
    let m = (y + 0.5f64.copysign(y)) as i64;
    ((m as f64 / per_unit).to_bits() == value.to_bits()).then_some(m)
}

/// A path's points (`[t_s, x, y, σ]`) as whole numbers of their kept units, four a point, each
/// written as its second difference along the path (the change from the point before of the
/// change from the point before that; the values before the first point are 0), zigzag-encoded
/// as a little-endian base-128 varint (protobuf's `sint64`), all in one CBOR byte string. A
/// forecast at constant velocity with σ growing linearly has second differences of 0 or ±1 from
/// its third point on: a byte each. Made only for a path whose every value is such a number
/// ([`Self::of`]).
pub(super) struct KeptPath(Vec<u8>);

impl KeptPath {
    /// The path as kept units, or `None` when one of its values is not a whole number of them.
    fn of(points: &[[f64; 4]]) -> Option<Self> {
        let mut bytes = Vec::with_capacity(6 * points.len() + 16);
        let (mut last, mut change) = ([0i64; 4], [0i64; 4]);
        for p in points {
            // A point's four numbers, at most ten bytes each, into a local buffer first.
            let mut buffer = [0u8; 40];
            let mut used = 0;
            for c in 0..4 {
                let m = kept_units(p[c], KEPT_PER_UNIT[c])?;
                // |m| < 2^52, so the differences stay far inside i64.
                let d = m - last[c];
                used += put_varint(&mut buffer[used..], d - change[c]);
                (last[c], change[c]) = (m, d);
            }
            bytes.extend_from_slice(&buffer[..used]);
        }
        Some(KeptPath(bytes))
    }

    /// The points back from the bytes written.
    fn points(bytes: &[u8]) -> Result<Vec<[f64; 4]>, String> {
        let mut values = Vec::with_capacity(bytes.len());
        let mut rest = bytes;
        while !rest.is_empty() {
            values.push(read_varint(&mut rest)?);
        }
        if values.len() % 4 != 0 {
            return Err(format!("{} kept values, not four a point", values.len()));
        }
        let (mut sum, mut change) = ([0i64; 4], [0i64; 4]);
        let overflow = || "a kept value overflows".to_owned();
        values
            .chunks_exact(4)
            .map(|d| {
                let mut p = [0.0; 4];
                for c in 0..4 {
                    change[c] = change[c].checked_add(d[c]).ok_or_else(overflow)?;
                    sum[c] = sum[c].checked_add(change[c]).ok_or_else(overflow)?;
                    p[c] = sum[c] as f64 / KEPT_PER_UNIT[c];
                }
                Ok(p)
            })
            .collect()
    }
}

/// Writes `v` zigzag-encoded (0, -1, 1, -2, … as 0, 1, 2, 3, …) in base-128, low group first,
/// into the front of `out` (at least ten bytes); returns the bytes written.
fn put_varint(out: &mut [u8], v: i64) -> usize {
    let mut z = ((v << 1) ^ (v >> 63)) as u64;
    let mut k = 0;
    while z >= 0x80 {
        out[k] = z as u8 | 0x80;
        z >>= 7;
        k += 1;
    }
    out[k] = z as u8;
    k + 1
}

/// Appends `v` as [`put_varint`] writes it.
#[cfg(test)]
fn push_varint(out: &mut Vec<u8>, v: i64) {
    let mut buffer = [0u8; 10];
    let n = put_varint(&mut buffer, v);
    out.extend_from_slice(&buffer[..n]);
}

/// Reads one [`put_varint`] number off the front of `bytes`.
fn read_varint(bytes: &mut &[u8]) -> Result<i64, String> {
    let mut z = 0u64;
    for (k, b) in bytes.iter().enumerate() {
        if k == 10 {
            break;
        }
        z |= u64::from(b & 0x7f) << (7 * k);
        if b & 0x80 == 0 {
            *bytes = &bytes[k + 1..];
            return Ok((z >> 1) as i64 ^ -((z & 1) as i64));
        }
    }
    Err("the kept bytes end inside a number, or one runs past 64 bits".into())
}

impl Serialize for KeptPath {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(&self.0)
    }
}

/// [`KeptPath`]'s bytes as read.
struct KeptBytes(Vec<u8>);

impl<'de> Deserialize<'de> for KeptBytes {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Bytes;
        impl serde::de::Visitor<'_> for Bytes {
            type Value = KeptBytes;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a byte string of kept points")
            }
            fn visit_bytes<E: serde::de::Error>(self, v: &[u8]) -> Result<KeptBytes, E> {
                Ok(KeptBytes(v.to_vec()))
            }
            fn visit_byte_buf<E: serde::de::Error>(self, v: Vec<u8>) -> Result<KeptBytes, E> {
                Ok(KeptBytes(v))
            }
        }
        d.deserialize_byte_buf(Bytes)
    }
}

/// Every person's forecast, each as `{id, kept}` or, when not kept, `{id, points}`.
struct Forecasts<'a>(&'a [ForecastFrame]);

impl Forecasts<'_> {
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Serialize for Forecasts<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeSeq};
        struct One<'a>(&'a ForecastFrame);
        impl Serialize for One<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut map = s.serialize_map(Some(2))?;
                map.serialize_entry("id", &self.0.id)?;
                match KeptPath::of(&self.0.points) {
                    Some(kept) => map.serialize_entry("kept", &kept)?,
                    None => map.serialize_entry("points", &self.0.points)?,
                }
                map.end()
            }
        }
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for f in self.0 {
            seq.serialize_element(&One(f))?;
        }
        seq.end()
    }
}

impl<'a> FrameRecord<'a> {
    /// The view of `f`.
    pub(super) fn of(f: &'a Frame) -> Self {
        FrameRecord {
            t_s: f.t_s,
            robot: &f.robot,
            cmd: &f.cmd,
            pedestrians_packed: Packed(&f.pedestrians),
            fault: f.fault.as_ref(),
            stages: f.stages.as_deref().map(|s| {
                let plan_kept = if s.plan.is_empty() { None } else { KeptPath::of(&s.plan) };
                StagesRecord {
                    forecast: Forecasts(&s.forecast),
                    plan: (!s.plan.is_empty() && plan_kept.is_none()).then_some(&s.plan[..]),
                    plan_kept,
                    scan: s.scan.as_ref().map(|scan| ScanHeader {
                        angle_min_rad: scan.angle_min_rad,
                        angle_increment_rad: scan.angle_increment_rad,
                        range_min_m: scan.range_min_m,
                        range_max_m: scan.range_max_m,
                    }),
                }
            }),
        }
    }
}

/// A `/socnav/frame` message as read: this file's frames and those of files written before
/// (points as floats, a scan with its ranges).
#[derive(Deserialize)]
pub(super) struct FrameWire {
    t_s: f64,
    robot: RobotFrame,
    cmd: [f64; 3],
    /// Files written before: each person as a map.
    #[serde(default)]
    pedestrians: Vec<PedestrianFrame>,
    #[serde(default)]
    pedestrians_packed: Option<Vec<PackedPerson>>,
    #[serde(default)]
    fault: Option<String>,
    #[serde(default)]
    stages: Option<StagesWire>,
}

#[derive(Deserialize)]
struct StagesWire {
    #[serde(default)]
    forecast: Vec<ForecastWire>,
    #[serde(default)]
    plan: Vec<[f64; 4]>,
    #[serde(default)]
    plan_kept: Option<KeptBytes>,
    #[serde(default)]
    scan: Option<ScanFrame>,
}

#[derive(Deserialize)]
struct ForecastWire {
    id: u32,
    #[serde(default)]
    points: Vec<[f64; 4]>,
    #[serde(default)]
    kept: Option<KeptBytes>,
}

/// `points` as read: the kept integers when written so, else the floats.
fn points_read(points: Vec<[f64; 4]>, kept: Option<KeptBytes>) -> Result<Vec<[f64; 4]>, String> {
    match kept {
        Some(bytes) => KeptPath::points(&bytes.0),
        None => Ok(points),
    }
}

impl FrameWire {
    /// The frame (a scan's ranges still to be filled from `/scan`).
    pub(super) fn into_frame(self) -> Result<Frame, String> {
        let stages = match self.stages {
            None => None,
            Some(s) => Some(Box::new(StageFrame {
                forecast: s
                    .forecast
                    .into_iter()
                    .map(|f| Ok(ForecastFrame { id: f.id, points: points_read(f.points, f.kept)? }))
                    .collect::<Result<_, String>>()?,
                plan: points_read(s.plan, s.plan_kept)?,
                scan: s.scan,
            })),
        };
        Ok(Frame {
            t_s: self.t_s,
            robot: self.robot,
            cmd: self.cmd,
            pedestrians: match self.pedestrians_packed {
                Some(packed) => packed
                    .into_iter()
                    .map(|(id, x, y, vx, vy, radius_m, sees_robot)| PedestrianFrame {
                        id,
                        x,
                        y,
                        vx,
                        vy,
                        radius_m,
                        sees_robot,
                    })
                    .collect(),
                None => self.pedestrians,
            },
            fault: self.fault,
            stages,
        })
    }
}

/// The ranges of a `/scan` message, as read back.
#[derive(serde::Deserialize)]
pub(super) struct ScanRanges {
    ranges: Vec<Option<f32>>,
}

impl ScanRanges {
    /// Puts the ranges into `frame`'s scan when `/socnav/frame` left them out (files written
    /// before this change keep theirs in the frame, and are left as they are).
    pub(super) fn fill(self, frame: &mut Frame) {
        if let Some(scan) = frame.stages.as_mut().and_then(|s| s.scan.as_mut()) {
            if scan.ranges_m.is_empty() {
                scan.ranges_m = self.ranges;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            t_s: 0.30000000000000004,
            robot: RobotFrame { x: 1.0 / 3.0, y: -2.5, theta: 0.1, vx: 0.2, vy: -0.3, omega: 0.05 },
            cmd: [0.5, 0.0, -0.25],
            pedestrians: vec![PedestrianFrame {
                id: 7,
                x: 1.5,
                y: 2.0,
                vx: -0.1,
                vy: 0.7,
                radius_m: 0.3,
                sees_robot: false,
            }],
            fault: Some("social: timed out".into()),
            stages: Some(Box::new(StageFrame {
                forecast: vec![ForecastFrame { id: 7, points: vec![[0.4, 1.46, 2.28, 0.1]] }],
                plan: vec![[0.25, 0.4, -2.4, 0.5]],
                scan: Some(ScanFrame {
                    angle_min_rad: -std::f64::consts::PI,
                    angle_increment_rad: 0.0087,
                    range_min_m: 0.05,
                    range_max_m: 10.0,
                    ranges_m: vec![Some(1.25), None, Some(9.5)],
                }),
            })),
        }
    }

    /// `f` written as `/socnav/frame` (CBOR) and read back, its scan's ranges filled from
    /// `ranges` as `/scan` would give them.
    fn written_and_read(f: &Frame) -> (Vec<u8>, Frame) {
        let mut bytes = Vec::new();
        ciborium::into_writer(&FrameRecord::of(f), &mut bytes).unwrap();
        let wire: FrameWire = ciborium::from_reader(bytes.as_slice()).unwrap();
        let mut back = wire.into_frame().unwrap();
        if let Some(scan) = f.stages.as_ref().and_then(|s| s.scan.as_ref()) {
            assert!(back.stages.as_ref().unwrap().scan.as_ref().unwrap().ranges_m.is_empty());
            ScanRanges { ranges: scan.ranges_m.clone() }.fill(&mut back);
        }
        (bytes, back)
    }

    /// The value under `key` of a CBOR map.
    fn get<'v>(map: &'v ciborium::Value, key: &str) -> &'v ciborium::Value {
        let entries = map.as_map().expect("a map");
        &entries.iter().find(|(k, _)| k.as_text() == Some(key)).unwrap_or_else(|| panic!("no {key}")).1
    }

    /// The keys of a CBOR map.
    fn names(map: &ciborium::Value) -> Vec<String> {
        map.as_map().unwrap().iter().map(|(k, _)| k.as_text().unwrap().to_owned()).collect()
    }

    /// The keys of the stages and of the first forecast, as written.
    fn keys(bytes: &[u8]) -> (Vec<String>, Vec<String>) {
        let v: ciborium::Value = ciborium::from_reader(bytes).unwrap();
        let stages = get(&v, "stages");
        (names(stages), names(&get(stages, "forecast").as_array().unwrap()[0]))
    }

    #[test]
    fn kept_points_are_written_as_whole_units_and_read_back_as_the_frame() {
        let f = frame();
        let (bytes, back) = written_and_read(&f);
        assert_eq!(back, f);
        let (stages, forecast) = keys(&bytes);
        assert_eq!(stages, ["forecast", "plan_kept", "scan"]);
        assert_eq!(forecast, ["id", "kept"]);
        let top: ciborium::Value = ciborium::from_reader(bytes.as_slice()).unwrap();
        assert_eq!(names(&top), ["t_s", "robot", "cmd", "pedestrians_packed", "fault", "stages"]);
        // Smaller than the frame written field for field.
        let mut plain = Vec::new();
        ciborium::into_writer(&f, &mut plain).unwrap();
        assert!(bytes.len() < plain.len(), "{} vs {} bytes", bytes.len(), plain.len());
    }

    #[test]
    fn a_path_not_in_whole_units_is_written_as_floats_and_read_back_exactly() {
        for odd in [1.0 / 3.0, -0.0, f64::NAN, 1e300] {
            let mut f = frame();
            let stages = f.stages.as_mut().unwrap();
            stages.forecast[0].points.push([0.8, odd, 2.0, 0.1]);
            stages.plan.push([0.5, 0.4, odd, 0.5]);
            let (bytes, back) = written_and_read(&f);
            let (stages, forecast) = keys(&bytes);
            assert_eq!(stages, ["forecast", "plan", "scan"], "{odd}");
            assert_eq!(forecast, ["id", "points"], "{odd}");
            // NaN is not equal to itself: compare the printed values (each f64's shortest exact digits).
            let bits = |f: &Frame| format!("{f:?}");
            assert_eq!(bits(&back), bits(&f), "{odd}");
        }
    }

    #[test]
    fn a_frame_written_before_reads_back_too() {
        // Files written before: the frame field for field, points as floats, ranges kept.
        let f = frame();
        let mut bytes = Vec::new();
        ciborium::into_writer(&f, &mut bytes).unwrap();
        let wire: FrameWire = ciborium::from_reader(bytes.as_slice()).unwrap();
        assert_eq!(wire.into_frame().unwrap(), f);
    }

    #[test]
    fn damaged_kept_bytes_are_an_error_not_a_panic() {
        let mut f = frame();
        f.stages.as_mut().unwrap().scan = None;
        let mut bytes = Vec::new();
        ciborium::into_writer(&FrameRecord::of(&f), &mut bytes).unwrap();
        let good: ciborium::Value = ciborium::from_reader(bytes.as_slice()).unwrap();
        let plan = get(get(&good, "stages"), "plan_kept").as_bytes().unwrap().clone();
        // A number cut off (its last byte says more follows), or a point short of a value.
        let mut three = Vec::new();
        for v in [1, 2, 3] {
            push_varint(&mut three, v);
        }
        let damaged = [(plan[..plan.len() - 1].to_vec(), "end inside a number"), (three, "not four a point")];
        for (kept, why) in damaged {
            let mut v = good.clone();
            let stages =
                v.as_map_mut().unwrap().iter_mut().find(|(k, _)| k.as_text() == Some("stages")).unwrap();
            let entry =
                stages.1.as_map_mut().unwrap().iter_mut().find(|(k, _)| k.as_text() == Some("plan_kept"));
            entry.unwrap().1 = ciborium::Value::Bytes(kept);
            let mut bytes = Vec::new();
            ciborium::into_writer(&v, &mut bytes).unwrap();
            let wire: FrameWire = ciborium::from_reader(bytes.as_slice()).unwrap();
            let e = wire.into_frame().unwrap_err();
            assert!(e.contains(why), "{e}");
        }
    }

    #[test]
    fn varints_read_back_across_the_whole_range() {
        for v in [0, 1, -1, 63, -64, 64, 1 << 40, i64::MAX, i64::MIN] {
            let mut bytes = Vec::new();
            push_varint(&mut bytes, v);
            let mut rest = bytes.as_slice();
            assert_eq!(read_varint(&mut rest), Ok(v));
            assert!(rest.is_empty());
        }
        let mut one = Vec::new();
        push_varint(&mut one, -64);
        assert_eq!(one.len(), 1, "a change of under 64 units takes a byte");
    }

    proptest::proptest! {
        /// Any path on the kept grid (as `StageFrame::capture` keeps them) reads back bit for bit.
        #[test]
        fn every_kept_path_reads_back_bit_for_bit(
            raw in proptest::collection::vec((0.0f64..60.0, -500.0f64..500.0, -500.0f64..500.0, 0.0f64..20.0), 0..30)
        ) {
            let kept = |x: f64, per_unit: f64| (x * per_unit).round() / per_unit;
            let points: Vec<[f64; 4]> = raw
                .iter()
                .map(|(t, x, y, s)| [kept(*t, 1e9), kept(*x, 1e3), kept(*y, 1e3), kept(*s, 1e3)])
                .collect();
            let mut f = frame();
            let stages = f.stages.as_mut().unwrap();
            stages.plan = points.clone();
            stages.forecast[0].points = points;
            let (_, back) = written_and_read(&f);
            let bits = |f: &Frame| format!("{f:?}");
            proptest::prop_assert_eq!(bits(&back), bits(&f));
        }
    }

    #[test]
    fn a_frame_that_kept_its_ranges_is_left_alone() {
        let f = frame();
        let mut back = f.clone();
        ScanRanges { ranges: vec![Some(0.0)] }.fill(&mut back);
        assert_eq!(back, f);
    }
}
