//! Windowing on `tests/data/tiny_eth_ucy.txt`, a hand-made file: 22 frames with a jump in ids
//! (0–100, then 400–500); ped 1 in every frame, ped 2 in frames 0–19, ped 3 in 1–21 without
//! frame 10, ped 4 in 2–21. Windows start at frames 0, 1, 2: the first holds peds 1 and 2, the
//! second only ped 1 (dropped: one pedestrian), the third peds 1 and 4.
//! `training/tests/test_eth_ucy.py` asserts the same on the same file.

use super::*;
use crate::scoring::{constant_velocity, DisplacementErrors};

fn tiny() -> WindowSet {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny_eth_ucy.txt");
    let mut set = WindowSet::default();
    Recording::read(&path).unwrap().windows_into(&mut set);
    set
}

#[test]
fn windows_follow_social_gan() {
    let set = tiny();
    assert_eq!(set.window_count(), 2);
    assert_eq!(set.len(), 4);
    assert_eq!(set.starts, vec![0, 2, 4]);
    // Window 0, ped 1 (ids sorted): x = 0.5·frame index, across the id jump.
    assert_eq!(set.tracks[0][19], [9.5, 1.0]);
    // Ped 2's y is rounded to 4 decimals: 0.3·3 + 0.000049 → 0.9000.
    assert_eq!(set.tracks[1][3], [5.0, 0.9]);
    // Window 2 starts at frame index 2: ped 1 then ped 4.
    assert_eq!(set.tracks[2][0], [1.0, 1.0]);
    assert_eq!(set.tracks[3][0], [-0.8, 2.0]);
}

#[test]
fn constant_velocity_is_exact_on_straight_walks() {
    let set = tiny();
    let mut errors = DisplacementErrors::default();
    for w in [&set.tracks[0], &set.tracks[3]] {
        errors.add(&constant_velocity(w), &w[OBS_LEN..]);
    }
    assert!(errors.ade_m() < 1e-12 && errors.fde_m() < 1e-12);
    // A walker stopping dead: CV overshoots by 0.5 m per step, ADE = 0.5·mean(1..12) = 3.25.
    let mut stop = set.tracks[0];
    for k in OBS_LEN..SEQ_LEN {
        stop[k] = stop[OBS_LEN - 1];
    }
    let mut errors = DisplacementErrors::default();
    errors.add(&constant_velocity(&stop), &stop[OBS_LEN..]);
    assert!((errors.ade_m() - 3.25).abs() < 1e-12);
    assert!((errors.fde_m() - 6.0).abs() < 1e-12);
}

#[test]
fn bad_rows_name_file_and_line() {
    let err = Recording::parse("0\t1\t2.0\t3.0\n10\t1\tx\t3.0\n", Path::new("f.txt")).unwrap_err();
    assert!(err.to_string().starts_with("f.txt:2: `x`"), "{err}");
    let err = Recording::parse("0\t1\t2.0\n", Path::new("f.txt")).unwrap_err();
    assert_eq!(err.to_string(), "f.txt:1: expected 4 columns (frame ped x y), got 3");
    assert!(matches!(
        WindowSet::read_split(Path::new("."), "mars", "test"),
        Err(EthUcyError::UnknownScene(_))
    ));
}

#[test]
fn rounding_matches_numpy() {
    assert_eq!(round4(0.900049), 0.9);
    assert_eq!(round4(-1.23456), -1.2346);
}
