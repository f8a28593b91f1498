//! The forecasts' and the plan's points in `/socnav/frame` as whole numbers of the units the
//! recording keeps them in ([`KeptPath`]: 1 ns, 1 mm), second differences in zigzag varints in
//! one CBOR byte string — for a path whose every value is such a number, so that reading back
//! gives the very same `f64`s; [`super::lossless`] writes any other path as floats.

use serde::{Deserialize, Serialize};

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
    pub(super) fn of(points: &[[f64; 4]]) -> Option<Self> {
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
    pub(super) fn points(bytes: &[u8]) -> Result<Vec<[f64; 4]>, String> {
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
pub(super) fn push_varint(out: &mut Vec<u8>, v: i64) {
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
pub(super) struct KeptBytes(pub(super) Vec<u8>);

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
