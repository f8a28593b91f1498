//! `/socnav/frame` read back as the frame written: kept points, floats where not kept, frames of older files, damaged bytes.

use super::super::kept::push_varint;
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
        let stages = v.as_map_mut().unwrap().iter_mut().find(|(k, _)| k.as_text() == Some("stages")).unwrap();
        let entry = stages.1.as_map_mut().unwrap().iter_mut().find(|(k, _)| k.as_text() == Some("plan_kept"));
        entry.unwrap().1 = ciborium::Value::Bytes(kept);
        let mut bytes = Vec::new();
        ciborium::into_writer(&v, &mut bytes).unwrap();
        let wire: FrameWire = ciborium::from_reader(bytes.as_slice()).unwrap();
        let e = wire.into_frame().unwrap_err();
        assert!(e.contains(why), "{e}");
    }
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
