//! `--record episode.mcap`: an MCAP file with Foxglove's schema names, read back with the `mcap`
//! crate; `socnav convert` both ways gives the JSON Lines recording byte for byte; `socnav
//! render` reads MCAP; a file that is not MCAP is a clear error.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{socnav, temp_dir};

fn ok(args: &[&str]) {
    let out = socnav().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn an_mcap_recording_has_foxglove_channels_attachments_and_converts_losslessly() {
    let dir = temp_dir("mcap", "record");
    let (mcap, jsonl) = (dir.join("doorway.mcap"), dir.join("doorway.jsonl"));
    // The lidar pipeline, so that the scan is recorded too (a pipeline that reads no scan
    // records none: see below).
    let run = |record: &std::path::Path| {
        ok(&[
            "run",
            "configs/pipelines/lidar_dwa.toml",
            "--scenario",
            "configs/scenarios/doorway.toml",
            "--seed",
            "2",
            "--record",
            record.to_str().unwrap(),
        ])
    };
    run(&mcap);
    run(&jsonl);
    let bytes = std::fs::read(&mcap).unwrap();
    let mut per_topic: BTreeMap<String, (String, usize)> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
        if m.channel.topic == "/socnav/frame" {
            // The lossless copy: CBOR, without a schema.
            assert_eq!((m.channel.message_encoding.as_str(), schema.as_str()), ("cbor", ""));
            let frame: ciborium::Value = ciborium::from_reader(m.data.as_ref()).expect("a CBOR frame");
            assert!(frame
                .as_map()
                .is_some_and(|f| f.iter().any(|(k, _)| k.as_text() == Some("pedestrians_packed"))));
        } else {
            assert_eq!(m.channel.message_encoding, "json", "{}", m.channel.topic);
            serde_json::from_slice::<serde_json::Value>(&m.data).expect("every other message is JSON");
        }
        per_topic.entry(m.channel.topic.clone()).or_insert((schema, 0)).1 += 1;
    }
    let frames = std::fs::read_to_string(&jsonl).unwrap().lines().count() - 1;
    assert_eq!(per_topic["/scene"], ("foxglove.SceneUpdate".into(), frames));
    assert_eq!(per_topic["/tf"], ("foxglove.FrameTransforms".into(), frames));
    assert_eq!(per_topic["/robot/path"].0, "foxglove.PosesInFrame");
    assert_eq!(per_topic["/socnav/frame"].1, frames);
    assert_eq!(per_topic["/metrics"].1, frames + 1, "a tick row per frame and the episode's at the end");
    // The stages' outputs at every tick (the pipeline ticks every step here).
    let ticks = frames - 1;
    assert_eq!(per_topic["/forecast"], ("foxglove.SceneUpdate".into(), ticks));
    assert_eq!(per_topic["/plan"], ("foxglove.SceneUpdate".into(), ticks));
    assert_eq!(per_topic["/scan"], ("foxglove.LaserScan".into(), ticks));
    let person_paths: Vec<_> = per_topic.keys().filter(|t| t.starts_with("/person/")).collect();
    assert!(
        !person_paths.is_empty() && person_paths.iter().all(|t| per_topic[*t].0 == "foxglove.PosesInFrame")
    );
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    let names: BTreeSet<String> = summary.attachment_indexes.iter().map(|a| a.name.clone()).collect();
    assert_eq!(names, ["doorway.toml", "lidar_dwa.toml"].map(String::from).into());
    let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(meta.metadata["seed"], "2");
    assert_eq!(meta.metadata["scenario"], "doorway");

    // MCAP → JSON Lines is the JSON Lines recording, byte for byte; and back again.
    let (back, again) = (dir.join("back.jsonl"), dir.join("again.mcap"));
    ok(&["convert", mcap.to_str().unwrap(), back.to_str().unwrap()]);
    assert_eq!(std::fs::read(&back).unwrap(), std::fs::read(&jsonl).unwrap());
    ok(&["convert", back.to_str().unwrap(), again.to_str().unwrap()]);
    let twice = dir.join("twice.jsonl");
    ok(&["convert", again.to_str().unwrap(), twice.to_str().unwrap()]);
    assert_eq!(std::fs::read(&twice).unwrap(), std::fs::read(&jsonl).unwrap());

    let png = dir.join("doorway.png");
    ok(&["render", mcap.to_str().unwrap(), "--out", png.to_str().unwrap()]);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);

    // Not an MCAP file: an error naming it, no panic.
    let fake = dir.join("fake.mcap");
    std::fs::copy(&jsonl, &fake).unwrap();
    let out =
        socnav().args(["render", fake.to_str().unwrap(), "--out", png.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("fake.mcap") && err.contains("not an MCAP file"), "{err}");

    // A truncated MCAP (a run killed while writing): an error naming the file, no panic.
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out =
        socnav().args(["render", cut.to_str().unwrap(), "--out", png.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cut.mcap") && err.contains("damaged MCAP"), "{err}");
}

#[test]
fn eval_record_dir_writes_one_mcap_per_episode_named_by_scenario_and_seed() {
    let dir = temp_dir("mcap", "eval");
    let records = dir.join("records");
    ok(&[
        "eval",
        "configs/pipelines/default.toml",
        "--suite",
        "configs/suites/default.toml",
        "--episodes",
        "2",
        "--seed",
        "7",
        "--out",
        dir.join("eval").to_str().unwrap(),
        "--record-dir",
        records.to_str().unwrap(),
        "--json",
    ]);
    let mut names: Vec<String> = std::fs::read_dir(&records)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 8, "{names:?}");
    assert!(names.contains(&"doorway_seed8.mcap".to_owned()), "{names:?}");
    let png = dir.join("d.png");
    ok(&["render", records.join("doorway_seed8.mcap").to_str().unwrap(), "--out", png.to_str().unwrap()]);
}

#[test]
fn a_pipeline_that_reads_no_scan_records_none() {
    let dir = temp_dir("mcap", "no-scan");
    let mcap = dir.join("crossing.mcap");
    ok(&[
        "run",
        "configs/pipelines/default.toml",
        "--scenario",
        "configs/scenarios/crossing.toml",
        "--record",
        mcap.to_str().unwrap(),
    ]);
    let bytes = std::fs::read(&mcap).unwrap();
    let topics: BTreeSet<String> =
        mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap().channel.topic.clone()).collect();
    assert!(topics.contains("/forecast") && topics.contains("/plan"), "{topics:?}");
    assert!(!topics.contains("/scan"), "ground truth → DWA reads no scan, yet one was recorded: {topics:?}");
}
