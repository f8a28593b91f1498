//! The Foxglove builders: simplification within tolerance, bands, colours, rounding.

use super::*;

#[test]
fn the_constant_fragments_are_foxglove_colours() {
    for c in PALETTE {
        let v: Value = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        for k in ["r", "g", "b", "a"] {
            let x = v[k].as_f64().unwrap_or_else(|| panic!("{}: no {k}", c.0.text));
            assert!((0.0..=1.0).contains(&x), "{}: {k} = {x}", c.0.text);
        }
        assert_eq!(v.as_object().unwrap().len(), 4);
    }
}

/// How the viewer reads a vector (Foxglove's and Lichtblick's `normalizeVector3`): absent, or
/// a component absent, is 0.
fn viewer_vector3(v: Option<&Value>) -> [f64; 3] {
    ["x", "y", "z"].map(|k| v.and_then(|v| v.get(k)).map_or(0.0, |x| x.as_f64().unwrap()))
}

/// How the viewer reads a quaternion (`normalizeQuaternion`): absent, the identity; there,
/// each absent component 0 (`w` too).
fn viewer_quaternion(q: Option<&Value>) -> [f64; 4] {
    match q {
        None => [0.0, 0.0, 0.0, 1.0],
        Some(q) => ["x", "y", "z", "w"].map(|k| q.get(k).map_or(0.0, |x| x.as_f64().unwrap())),
    }
}

/// How the viewer reads a pose (`normalizePose`).
fn viewer_pose(p: Option<&Value>) -> ([f64; 3], [f64; 4]) {
    (
        viewer_vector3(p.and_then(|p| p.get("position"))),
        viewer_quaternion(p.and_then(|p| p.get("orientation"))),
    )
}

/// A 10 s episode's header, the goal at (5, 0), with `obstacles`.
fn header_with(obstacles: Vec<socnav_sim::scenario::ObstacleSpec>) -> RecordingHeader {
    RecordingHeader {
        format: socnav_sim::recording::FORMAT.into(),
        scenario: "s".into(),
        pipeline: "p".into(),
        seed: 1,
        dt_s: 0.1,
        duration_s: 10.0,
        robot_radius_m: 0.3,
        robot_start: [0.0, 0.0],
        goal: [5.0, 0.0],
        goal_tolerance_m: 0.3,
        obstacles,
        scoring: Default::default(),
    }
}

fn assert_close<const N: usize>(got: [f64; N], want: [f64; N], what: &str) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 2e-5, "{what}: {got:?}, not {want:?}");
    }
}

#[test]
fn what_is_left_out_at_the_viewers_default_reads_back_as_the_pose_written() {
    use std::f64::consts::PI;
    for (x, y, theta) in
        [(1.25, -2.5, 0.3), (0.0, 3.0, 0.0), (-1.0, 0.0, PI), (0.0, 0.0, -PI / 2.0), (0.0, 0.0, 0.0)]
    {
        let json = serde_json::to_value(pose(x, y, theta)).unwrap();
        let (position, rotation) = viewer_pose(Some(&json));
        let what = format!("pose({x}, {y}, {theta}) as {json}");
        assert_close(position, [x, y, 0.0], &what);
        assert_close(rotation, [0.0, 0.0, (theta / 2.0).sin(), (theta / 2.0).cos()], &what);
    }
    // `w` is always written: the viewer reads a quaternion that is there without `w` as w = 0.
    let half = serde_json::to_value(yaw(PI)).unwrap();
    assert!(half.get("w").is_some(), "{half}");
    assert!(serde_json::to_value(yaw(0.0)).unwrap().get("w").is_some());

    // A primitive at the origin, unturned, has no pose at all; one raised keeps its height.
    let flat = serde_json::to_value(line(2, 0.05, vec![point(1.0, 0.0, 0.0)], MAP_WALL)).unwrap();
    assert!(flat.get("pose").is_none(), "{flat}");
    assert_eq!(flat["points"][0], serde_json::json!({"x": 1.0}));
    let raised = serde_json::to_value(cylinder(2.0, 0.0, 0.3, 1.7, PERSON)).unwrap();
    let (position, rotation) = viewer_pose(raised.get("pose"));
    assert_close(position, [2.0, 0.0, 0.85], "a person's cylinder");
    assert_close(rotation, [0.0, 0.0, 0.0, 1.0], "a person's cylinder");
    assert_close(viewer_vector3(raised.get("size")), [0.6, 0.6, 1.7], "its size");
}

#[test]
fn a_transform_reads_back_as_the_robots_and_each_persons_position() {
    use socnav_sim::recording::{PedestrianFrame, RobotFrame};
    let f = Frame {
        t_s: 1.5,
        robot: RobotFrame { x: 1.0, y: 0.0, theta: 0.7, vx: 0.0, vy: 0.0, omega: 0.0 },
        cmd: [0.0; 3],
        pedestrians: vec![PedestrianFrame {
            id: 4,
            x: 0.0,
            y: -3.25,
            vx: 0.5,
            vy: 0.0,
            radius_m: 0.3,
            sees_robot: true,
        }],
        fault: None,
        stages: None,
    };
    let header = header_with(Vec::new());
    let mut drawn = PeopleDrawn::default();
    scene(&header, &f, true, &mut drawn);
    let json = serde_json::to_value(transforms(&f, &drawn)).unwrap();
    let t = json["transforms"].as_array().unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(
        (t[0]["child_frame_id"].as_str(), t[1]["child_frame_id"].as_str()),
        (Some("robot"), Some("person-4"))
    );
    assert_close(viewer_vector3(t[0].get("translation")), [1.0, 0.0, 0.0], "the robot");
    assert_close(
        viewer_quaternion(t[0].get("rotation")),
        [0.0, 0.0, 0.35f64.sin(), 0.35f64.cos()],
        "the robot",
    );
    assert_close(viewer_vector3(t[1].get("translation")), [0.0, -3.25, 0.0], "the person");
    assert!(t[1].get("rotation").is_none(), "{}", t[1]);
    assert_eq!(t[1]["timestamp"], serde_json::json!({"sec": 1, "nsec": 500_000_000}));
}

fn distance_to_strip(p: [f64; 2], strip: &[[f64; 4]]) -> f64 {
    strip
        .windows(2)
        .map(|w| {
            let (a, b) = (socnav_core::Vec2::new(w[0][1], w[0][2]), socnav_core::Vec2::new(w[1][1], w[1][2]));
            let q = socnav_core::Vec2::new(p[0], p[1]);
            socnav_core::geometry::closest_point_on_segment(q, a, b).0
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_straight_forecast_is_drawn_with_its_ends_and_a_bent_one_within_tolerance_of_every_point() {
    let straight: Vec<[f64; 4]> =
        (0..13).map(|k| [0.4 * k as f64, 0.5 * k as f64, 1.0 - 0.2 * k as f64, 0.1]).collect();
    assert_eq!(simplified(&straight, LINE_TOLERANCE_M), vec![0, 12]);
    let bent: Vec<[f64; 4]> = (0..25)
        .map(|k| {
            let a = 0.02 * k as f64;
            [0.2 * k as f64, 3.0 * a.cos(), 3.0 * a.sin(), 0.1]
        })
        .collect();
    let kept = simplified(&bent, LINE_TOLERANCE_M);
    assert!(kept.len() > 2 && kept.len() < bent.len(), "{kept:?}");
    assert_eq!((kept[0], *kept.last().unwrap()), (0, 24));
    let strip: Vec<[f64; 4]> = kept.iter().map(|k| bent[*k]).collect();
    for p in &bent {
        assert!(distance_to_strip([p[1], p[2]], &strip) <= LINE_TOLERANCE_M + 1e-12);
    }
    assert_eq!(simplified(&bent[..2], LINE_TOLERANCE_M), vec![0, 1]);
    assert!(simplified(&[], LINE_TOLERANCE_M).is_empty());
    // Straight, but σ growing as t²: the band needs more than its ends.
    let widening: Vec<[f64; 4]> =
        straight.iter().map(|p| [p[0], p[1], p[2], 0.1 + 0.05 * p[0] * p[0]]).collect();
    assert!(simplified(&widening, LINE_TOLERANCE_M).len() > 2);
}

#[test]
fn a_forecast_is_a_centre_line_and_a_band_of_plus_minus_sigma() {
    let straight = [[0.0, 0.0, 0.0, 0.1], [1.0, 1.0, 0.0, 0.2], [2.0, 2.0, 0.0, 0.3]];
    let mut bands = Bands::default();
    bands.add(&straight);
    bands.add(&[[0.0, 5.0, 5.0, 0.1]]);
    assert_eq!(bands.centre.len(), 2, "one segment: the line is straight");
    let ys: Vec<i32> = bands.band.iter().map(|p| p.y_mm).collect();
    assert_eq!(ys, vec![100, -100, 300, -300]);
    assert_eq!(bands.indices, vec![0, 1, 2, 1, 3, 2]);
    let json =
        serde_json::to_value(forecast(1.0, &[ForecastFrame { id: 3, points: straight.to_vec() }])).unwrap();
    let e = &json["entities"][0];
    assert_eq!(e["lines"][0]["type"], 2);
    assert_eq!(e["triangles"][0]["indices"].as_array().unwrap().len(), 6);
    // It replaces the last tick's entity of the same id: no deletion needed.
    assert_eq!(e["id"], "forecasts");
    assert!(json.get("deletions").is_none());
    // No forecast: the entity, with nothing drawn, replaces the last one.
    let none = serde_json::to_value(forecast(1.1, &[])).unwrap();
    let e = &none["entities"][0];
    assert_eq!(e["id"], "forecasts");
    assert!(e.get("lines").is_none() && e.get("triangles").is_none(), "{e}");
    // A single point has no line to draw either.
    let single = serde_json::to_value(plan(1.1, &[[0.0, 1.0, 1.0, 0.1]])).unwrap();
    assert!(single["entities"][0].get("lines").is_none(), "{single}");
}

/// `msg` as its own JSON writer writes it, and as `serde_json` writes it from its `Serialize`.
fn both_ways<T: WriteJson + Serialize + ?Sized>(msg: &T) -> (String, String) {
    let mut fast = Vec::new();
    msg.write_json(&mut fast);
    (String::from_utf8(fast).unwrap(), serde_json::to_string(msg).unwrap())
}

#[test]
fn every_message_is_written_byte_for_byte_as_serde_json_writes_it() {
    use socnav_sim::recording::{PedestrianFrame, RobotFrame};
    use socnav_sim::scenario::ObstacleSpec;
    let header = header_with(vec![
        ObstacleSpec::Segment { a: [0.0, 2.0], b: [6.0, 2.0] },
        ObstacleSpec::Polygon { points: vec![[1.0, 1.0], [2.0, 1.0], [2.0, 1.5]] },
        ObstacleSpec::Circle { center: [3.0, -1.0], radius_m: 0.25 },
    ]);
    let walker = |id, x: f64, sees_robot| PedestrianFrame {
        id,
        x,
        y: -0.0,
        vx: 0.5,
        vy: -0.2,
        radius_m: 0.3,
        sees_robot,
    };
    let frame = |t_s: f64, pedestrians| Frame {
        t_s,
        robot: RobotFrame { x: 0.125, y: 0.0, theta: -2.5, vx: 0.3, vy: 0.0, omega: 0.1 },
        cmd: [0.3, 0.0, 0.1],
        pedestrians,
        fault: None,
        stages: None,
    };
    let frames = [
        frame(0.0, vec![walker(1, 1.0, true), walker(2, 2.0, false)]),
        frame(0.1, vec![walker(1, 1.05, false)]),
        frame(1.5, vec![walker(1, 1.1, false), walker(3, -4.0, true)]),
    ];
    let mut drawn = PeopleDrawn::default();
    for (k, f) in frames.iter().enumerate() {
        let (fast, serde) = both_ways(&scene(&header, f, k == 0, &mut drawn));
        assert_eq!(fast, serde, "/scene at {k}");
        let (fast, serde) = both_ways(&transforms(f, &drawn));
        assert_eq!(fast, serde, "/tf at {k}");
    }
    let bent: Vec<[f64; 4]> = (0..13)
        .map(|k| {
            let a = 0.1 * k as f64;
            [0.4 * k as f64, 3.0 * a.cos(), 3.0 * a.sin(), 0.1 + 0.01 * k as f64]
        })
        .collect();
    let people = [ForecastFrame { id: 1, points: bent.clone() }, ForecastFrame { id: 2, points: Vec::new() }];
    for (fast, serde) in [
        both_ways(&forecast(0.3, &people)),
        both_ways(&forecast(0.3, &[])),
        both_ways(&plan(0.3, &bent)),
        both_ways(&plan(0.3, &[])),
    ] {
        assert_eq!(fast, serde);
    }
    let scan = ScanFrame {
        angle_min_rad: -std::f64::consts::PI,
        angle_increment_rad: 0.0087,
        range_min_m: 0.05,
        range_max_m: 10.0,
        ranges_m: vec![Some(1.25), None, Some(9.5), Some(f32::NAN)],
    };
    let (fast, serde) = both_ways(&laser_scan(0.3, &scan));
    assert_eq!(fast, serde, "/scan");
    let poses = [pose(1.0, -2.0, 0.4), pose(0.0, 0.0, 0.0), pose(-3.5, 0.001, std::f64::consts::PI)];
    let (fast, serde) = both_ways(&poses_in_world(2.25, &poses));
    assert_eq!(fast, serde, "a path");
    let (fast, serde) = both_ways(&poses_in_world(2.25, &[]));
    assert_eq!(fast, serde, "an empty path");
    // Strings are escaped as serde_json escapes them.
    let (fast, serde) = both_ways("quote \" backslash \\ newline \n");
    assert_eq!(fast, serde);
}
