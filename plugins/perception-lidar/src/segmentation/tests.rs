//! Tests of the segmentation and person detection on synthetic scans.

use super::*;

fn scan_of(ranges: &[(usize, f32)], beams: usize) -> LaserScan {
    let mut s = LaserScan::EMPTY;
    s.set_count(beams).unwrap();
    s.angle_min_rad = -std::f64::consts::PI;
    s.angle_increment_rad = std::f64::consts::TAU / beams as f64;
    s.range_min_m = 0.05;
    s.range_max_m = 10.0;
    for r in s.ranges_m.iter_mut().take(beams) {
        *r = f32::INFINITY;
    }
    for &(i, r) in ranges {
        s.ranges_m[i] = r;
    }
    s
}

#[test]
fn a_person_sized_cluster_is_detected_at_its_centre() {
    // A 0.3 m circle centred 3 m ahead (beam 180 of 360 points along +x).
    let mut pts = Vec::new();
    for i in 170..=190 {
        let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / 360.0;
        let dir = Vec2::from_angle(a);
        if let Some(t) = ray_circle(dir, Vec2::new(3.0, 0.0), 0.3) {
            pts.push((i, t as f32));
        }
    }
    let scan = scan_of(&pts, 360);
    let out = detect(&scan);
    assert_eq!(out.len(), 1, "{out:?}");
    assert!(out[0].position.distance(Vec2::new(3.0, 0.0)) < 0.01, "{:?}", out[0]);
}

#[test]
fn a_body_is_found_at_its_centre_near_and_far_not_in_front_of_it() {
    // A fixed offset from the returns' centroid put bodies 4–9 cm nearer than they are
    // (nearest at arm's length, where less than half the body is in sight).
    for centre in [Vec2::new(0.8, 0.2), Vec2::new(-1.5, 1.0), Vec2::new(4.0, -2.5), Vec2::new(7.0, 0.0)] {
        let out = detect(&people_scan(&[centre]));
        assert_eq!(out.len(), 1, "{centre:?}: {out:?}");
        assert!(out[0].position.distance(centre) < 0.01, "{centre:?}: {:?}", out[0]);
    }
}

#[test]
fn nan_inf_zero_and_empty_scans_are_harmless() {
    let scan = scan_of(&[(3, f32::NAN), (4, 0.0), (5, f32::NEG_INFINITY), (6, 1e9)], 360);
    let out = detect(&scan);
    assert!(out.is_empty());
    let out = detect(&LaserScan::EMPTY);
    assert!(out.is_empty());
}

#[test]
fn a_wall_is_not_a_person() {
    // A straight wall at x = 2 across many beams.
    let mut pts = Vec::new();
    for i in 150..=210 {
        let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / 360.0;
        pts.push((i, (2.0 / a.cos()).abs() as f32));
    }
    let scan = scan_of(&pts, 360);
    let out = detect(&scan);
    assert!(out.is_empty(), "{out:?}");
}

/// Ranges of 720 beams from the origin onto circles of radius 0.3 at `centres` (nearest
/// hit per beam); beams that hit nothing read `+inf`.
fn people_scan(centres: &[Vec2]) -> LaserScan {
    let beams = 720;
    let mut pts = Vec::new();
    for i in 0..beams {
        let a = -std::f64::consts::PI + (i as f64) * std::f64::consts::TAU / beams as f64;
        let hit = centres.iter().filter_map(|c| ray_circle(Vec2::from_angle(a), *c, 0.3)).reduce(f64::min);
        if let Some(t) = hit {
            pts.push((i, t as f32));
        }
    }
    scan_of(&pts, beams)
}

fn detect(scan: &LaserScan) -> Vec<Detection> {
    let (mut seg, mut out) = (Segmenter::default(), Vec::new());
    let origin = Pose2::new(0.0, 0.0, 0.0);
    seg.detect(&LidarParams::default(), scan, origin, &DistanceField::default(), &mut out);
    out
}

#[test]
fn people_abreast_far_away_are_one_detection_each() {
    // A group walking abreast 0.9 m apart, 6.5 m ahead: the beams between them see
    // through, so they are four people, not one 3 m cluster (which no person model takes).
    let centres: Vec<Vec2> = [1.2, 0.3, -0.6, -1.5].iter().map(|&y| Vec2::new(6.5, y)).collect();
    let out = detect(&people_scan(&centres));
    assert_eq!(out.len(), 4, "{out:?}");
    for c in &centres {
        assert!(out.iter().any(|d| d.position.distance(*c) < 0.15), "{c:?} in {out:?}");
    }
}

#[test]
fn people_in_contact_are_split_into_one_detection_each_and_a_wider_cluster_is_none() {
    // Two people shoulder to shoulder (centres 0.6 m apart) 3 m ahead: one 1.2 m cluster.
    for pair in [[Vec2::new(3.0, 0.3), Vec2::new(3.0, -0.3)], [Vec2::new(2.0, 2.3), Vec2::new(2.4, 1.85)]] {
        let out = detect(&people_scan(&pair));
        assert_eq!(out.len(), 2, "{pair:?}: {out:?}");
        for c in &pair {
            assert!(out.iter().any(|d| d.position.distance(*c) < 0.2), "{c:?} in {out:?}");
        }
    }
    // Three in a row, touching.
    let row: Vec<Vec2> = [0.6, 0.0, -0.6].iter().map(|&y| Vec2::new(3.5, y)).collect();
    assert_eq!(detect(&people_scan(&row)).len(), 3);
    // Without groups the pair is dropped (wider than one person); a 4 m wall-like cluster
    // is never people.
    let no_groups = LidarParams { max_group_width_m: 0.0, ..LidarParams::default() };
    assert_eq!(people_in(&no_groups, 1.2), 0);
    assert_eq!(people_in(&LidarParams::default(), 4.0), 0);
    assert_eq!(people_in(&LidarParams::default(), 0.5), 1);
}

#[test]
fn a_dropped_beam_inside_a_person_does_not_split_it() {
    let mut scan = people_scan(&[Vec2::new(4.0, 0.0)]);
    let hits: Vec<usize> = (0..scan.count as usize).filter(|&i| scan.ranges_m[i].is_finite()).collect();
    scan.ranges_m[hits[hits.len() / 2]] = f32::NAN;
    let out = detect(&scan);
    assert_eq!(out.len(), 1, "{out:?}");
    assert!(out[0].position.distance(Vec2::new(4.0, 0.0)) < 0.1, "{out:?}");
}

fn ray_circle(d: Vec2, c: Vec2, r: f64) -> Option<f64> {
    let b = d.dot(c);
    let disc = b * b - (c.norm_squared() - r * r);
    (disc >= 0.0 && b > 0.0).then(|| b - disc.sqrt())
}
