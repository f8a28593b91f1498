//! Same seed, same episode — bit for bit, through the recording file.

mod common;

use common::{config, temp_dir};
use socnav_sim::Recording;

#[test]
fn same_seed_gives_identical_recordings() {
    let dir = temp_dir("determinism");
    let p = config("pipelines/default.toml");
    let s = config("scenarios/crossing.toml");
    let a = socnav_cli::run_files(&p, &s, 7).unwrap();
    let b = socnav_cli::run_files(&p, &s, 7).unwrap();
    a.recording.write_jsonl(&dir.join("a.jsonl")).unwrap();
    b.recording.write_jsonl(&dir.join("b.jsonl")).unwrap();
    let bytes_a = std::fs::read(dir.join("a.jsonl")).unwrap();
    assert!(bytes_a == std::fs::read(dir.join("b.jsonl")).unwrap(), "recordings differ");
    // The file reads back into the same episode.
    let back = Recording::read_jsonl(&dir.join("a.jsonl")).unwrap();
    assert!(back == a.recording, "the recording does not read back into the same episode");
    let c = socnav_cli::run_files(&p, &s, 8).unwrap();
    assert!(a.recording.frames != c.recording.frames, "seeds 7 and 8 must differ");
}

#[test]
fn lidar_noise_and_dropout_are_seeded() {
    use socnav_core::Observation;
    let mut scenario = socnav_sim::Scenario::load(&config("scenarios/doorway.toml")).unwrap();
    scenario.lidar.noise_std_m = 0.02;
    scenario.lidar.dropout_probability = 0.1;
    let scan = |seed| {
        let mut w = socnav_sim::World::new(&scenario, seed).unwrap();
        let mut obs = Box::<Observation>::default();
        w.observe(&mut obs);
        obs.scan.ranges().iter().map(|r| r.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(scan(4), scan(4));
    assert_ne!(scan(4), scan(5));
    assert!(scan(4).iter().any(|&b| f32::from_bits(b).is_nan()), "dropout gives NaN beams");
}
