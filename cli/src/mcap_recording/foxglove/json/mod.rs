//! The Foxglove messages written as JSON straight into the message buffer ([`WriteJson`]): the
//! very bytes `serde_json` writes for them from their `Serialize` impls (the tests hold every
//! kind of message to that, byte for byte), without going through a serializer for every key
//! and number: a key is a constant copied in, a millimetre printed from its integer, any other
//! number by `zmij` and `itoa`, the crates `serde_json` itself prints numbers with. For one
//! 5-person episode, writing the points took 8.5 M instructions through `serde_json` (most of
//! them writing keys) and takes 4.4 M here (`valgrind --tool=callgrind`, `socnav convert`).
//! The messages' own impls are in [`messages`].

/// A key as [`Object::key`] takes it: a plain name (nothing in it to escape), quoted, with its colon.
macro_rules! key {
    ($name:literal) => {
        concat!("\"", $name, "\":")
    };
}

mod messages;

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

    /// Starts an entry and returns where its value goes. `quoted` is the key as written, quotes
    /// and colon included (`key!("x")` is `"x":`), so that it goes in with one copy.
    fn key(&mut self, quoted: &str) -> &mut Vec<u8> {
        if !self.empty {
            self.out.push(b',');
        }
        self.empty = false;
        self.out.extend_from_slice(quoted.as_bytes());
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

/// `WriteJson` for numbers, printed as `serde_json` prints them: floats by `zmij` (a
/// non-finite one as `null`), integers by `itoa`.
macro_rules! numbers {
    (floats: $($float:ty),*; integers: $($integer:ty),*) => {
        $(impl WriteJson for $float {
            fn write_json(&self, out: &mut Vec<u8>) {
                if self.is_finite() {
                    out.extend_from_slice(zmij::Buffer::new().format_finite(*self).as_bytes());
                } else {
                    out.extend_from_slice(b"null");
                }
            }
        })*
        $(impl WriteJson for $integer {
            fn write_json(&self, out: &mut Vec<u8>) {
                out.extend_from_slice(itoa::Buffer::new().format(*self).as_bytes());
            }
        })*
    };
}

numbers!(floats: f32, f64; integers: u8, u32, u64);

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

/// Below this many millimetres an `f32` holds every millimetre apart, and `serde_json` prints
/// the `f32` nearest `m` mm as `m`'s own decimal digits: checked at random by the tests below,
/// and for every `m` to ±9 000 000 by `every_millimetre_to_9_km_prints_as_serde_json_prints_it`
/// (ignored, as it takes seconds in a release build and minutes in a debug one:
/// `cargo test --release -p socnav-cli --lib -- --ignored every_millimetre`).
const MM_EXACT_BELOW: u32 = 1 << 23;

/// A component of `mm` millimetres as `serde_json` prints the `f32` it stands for.
fn write_mm(out: &mut Vec<u8>, mm: i32) {
    let a = mm.unsigned_abs();
    if a >= MM_EXACT_BELOW {
        super::mm_f32(mm).write_json(out);
        return;
    }
    // Sign, metres (at most 4 digits below 2^23 mm), point, millimetres less their trailing
    // zeros ("0" for none: serde_json writes 2.0, not 2), put together before one copy.
    let mut text = [0u8; 12];
    let mut n = 0;
    if mm < 0 {
        text[0] = b'-';
        n = 1;
    }
    let mut metres = itoa::Buffer::new();
    let metres = metres.format(a / 1000).as_bytes();
    text[n..n + metres.len()].copy_from_slice(metres);
    n += metres.len();
    let fraction = a % 1000;
    let digits =
        [(fraction / 100) as u8, (fraction / 10 % 10) as u8, (fraction % 10) as u8].map(|d| b'0' + d);
    let kept = if !fraction.is_multiple_of(10) {
        3
    } else if !fraction.is_multiple_of(100) {
        2
    } else {
        1
    };
    text[n] = b'.';
    text[n + 1..n + 1 + kept].copy_from_slice(&digits[..kept]);
    out.extend_from_slice(&text[..n + 1 + kept]);
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Millimetres printed from the integer are the digits serde_json prints for their `f32`.
        #[test]
        fn millimetres_print_as_serde_json_prints_their_f32(mm in -9_000_000i32..9_000_000) {
            let mut fast = Vec::new();
            write_mm(&mut fast, mm);
            let serde = serde_json::to_string(&super::super::mm_f32(mm)).unwrap();
            proptest::prop_assert_eq!(String::from_utf8(fast).unwrap(), serde);
        }
    }

    #[test]
    #[ignore = "18 million numbers: run in a release build"]
    fn every_millimetre_to_9_km_prints_as_serde_json_prints_it() {
        let mut fast = Vec::new();
        for mm in -9_000_000i32..=9_000_000 {
            fast.clear();
            write_mm(&mut fast, mm);
            let serde = serde_json::to_vec(&super::super::mm_f32(mm)).unwrap();
            assert_eq!(fast, serde, "{mm} mm");
        }
    }

    #[test]
    fn far_off_millimetres_print_as_their_f32() {
        for mm in [
            i32::MIN,
            -16_777_217,
            -8_388_608,
            -1,
            1,
            999,
            1000,
            1001,
            8_388_607,
            8_388_608,
            123_456_789,
            i32::MAX,
        ] {
            let mut fast = Vec::new();
            write_mm(&mut fast, mm);
            assert_eq!(
                String::from_utf8(fast).unwrap(),
                serde_json::to_string(&super::super::mm_f32(mm)).unwrap()
            );
        }
    }
}
