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

/// The default pipeline as if one of its stages read the scan: the simulator then casts the
/// lidar's rays at every tick, which the real pipeline skips.
struct ScanningAnyway(socnav_core::Executor);

impl socnav_core::executor::Controller for ScanningAnyway {
    fn info(&self) -> &socnav_core::config::PipelineInfo {
        self.0.info()
    }
    fn reset(&mut self) {
        self.0.reset()
    }
    fn tick(&mut self, obs: &socnav_core::Observation) -> socnav_core::TickReport {
        self.0.tick(obs)
    }
    fn reads_scan(&self) -> bool {
        true
    }
}

#[test]
fn skipping_the_scan_no_stage_reads_changes_nothing() {
    use socnav_core::executor::Controller;
    let (cfg, executor) = socnav_cli::load_executor(&config("pipelines/default.toml")).unwrap();
    assert!(!executor.reads_scan(), "ground truth → cv → goal → dwa reads no scan");
    let mut scanning = ScanningAnyway(executor);
    let mut skipping = socnav_core::Executor::from_config(&cfg, &socnav_cli::builtin_registry()).unwrap();
    // A noisy lidar, so that taking the scans draws from the sensor's random stream.
    let mut scenario = socnav_sim::Scenario::load(&config("scenarios/circle_crossing.toml")).unwrap();
    scenario.lidar.noise_std_m = 0.02;
    scenario.lidar.dropout_probability = 0.1;
    let options = socnav_sim::episode::EpisodeOptions { seed: 3 };
    let a = socnav_sim::episode::run_episode_with(&scenario, &mut scanning, options).unwrap();
    let b = socnav_sim::episode::run_episode_with(&scenario, &mut skipping, options).unwrap();
    assert!(a.recording == b.recording, "the episode changed when the unread scan was skipped");
    assert!(!socnav_cli::builtin_registry().reads_scan(&cfg));
    let (lidar, _) = socnav_cli::load_executor(&config("pipelines/lidar_dwa.toml")).unwrap();
    assert!(socnav_cli::builtin_registry().reads_scan(&lidar), "the lidar pipeline reads it");
}

#[test]
fn crowdnavs_missing_map_image_changes_no_episode() {
    // CrowdNav's scenario gives the robot no image (`[map] image_cells = 0`): nothing to
    // rasterise, copy or search. In a world without walls the default 128 × 128 image is all
    // free, and the pipeline must drive exactly as it does without one.
    let (cfg, mut without) = socnav_cli::load_executor(&config("pipelines/crowdnav_orca.toml")).unwrap();
    let mut with = socnav_core::Executor::from_config(&cfg, &socnav_cli::builtin_registry()).unwrap();
    let no_image = socnav_sim::Scenario::load(&config("scenarios/crowdnav_circle_crossing.toml")).unwrap();
    assert_eq!(no_image.map.image_cells, 0, "the CrowdNav scenario sets image_cells = 0");
    assert!(no_image.obstacles.is_empty());
    let mut free_image = no_image.clone();
    free_image.map.image_cells = 128;
    for seed in 1..=12 {
        let options = socnav_sim::episode::EpisodeOptions { seed };
        let a = socnav_sim::episode::run_episode_with(&no_image, &mut without, options).unwrap();
        let b = socnav_sim::episode::run_episode_with(&free_image, &mut with, options).unwrap();
        assert!(a.recording == b.recording, "seed {seed}: the episode changed without the image");
    }
    let mut obs = Box::<socnav_core::Observation>::default();
    socnav_sim::World::new(&no_image, 1).unwrap().observe(&mut obs);
    assert_eq!((obs.static_map.width, obs.static_map.height), (0, 0));
    socnav_sim::World::new(&free_image, 1).unwrap().observe(&mut obs);
    assert_eq!((obs.static_map.width, obs.static_map.height), (128, 128));
}
