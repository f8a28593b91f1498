//! The Foxglove builders: simplification within tolerance, bands, colours, rounding.

use super::*;

#[test]
fn the_constant_fragments_are_foxglove_colours_and_the_identity_rotation() {
    for c in PALETTE {
        let v: Value = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        for k in ["r", "g", "b", "a"] {
            let x = v[k].as_f64().unwrap_or_else(|| panic!("{}: no {k}", c.0.text));
            assert!((0.0..=1.0).contains(&x), "{}: {k} = {x}", c.0.text);
        }
        assert_eq!(v.as_object().unwrap().len(), 4);
    }
    let identity = serde_json::to_value(Orientation::Identity).unwrap();
    assert_eq!(identity, serde_json::to_value(yaw(0.0)).unwrap());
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
    let ys: Vec<f32> = bands.band.iter().map(|p| p.y).collect();
    assert_eq!(ys, vec![0.1, -0.1, 0.3, -0.3]);
    assert_eq!(bands.indices, vec![0, 1, 2, 1, 3, 2]);
    let json =
        serde_json::to_value(forecast(1.0, &[ForecastFrame { id: 3, points: straight.to_vec() }])).unwrap();
    let e = &json["entities"][0];
    assert_eq!(e["lines"][0]["type"], 2);
    assert_eq!(e["triangles"][0]["indices"].as_array().unwrap().len(), 6);
    assert_eq!(json["deletions"][0]["type"], 1);
}
