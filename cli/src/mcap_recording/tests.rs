//! What `/scene` draws, read back from a written MCAP: people coloured by whether they react to the robot, departed people deleted, the robot once, locked to its frame.

use super::*;
use socnav_sim::recording::{Frame, PedestrianFrame, RecordingHeader, RobotFrame, FORMAT};

fn person(id: u32, sees_robot: bool) -> PedestrianFrame {
    PedestrianFrame { id, x: id as f64, y: 1.0, vx: 0.5, vy: 0.0, radius_m: 0.3, sees_robot }
}

fn frame(t_s: f64, pedestrians: Vec<PedestrianFrame>) -> Frame {
    let robot = RobotFrame { x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0 };
    Frame { t_s, robot, cmd: [0.0; 3], pedestrians, fault: None, stages: None }
}

/// The `/scene` messages of `rec` written as MCAP.
fn scenes(rec: &Recording, name: &str) -> Vec<Value> {
    let path = std::env::temp_dir().join(format!("socnav-mcap-{}-{name}.mcap", std::process::id()));
    write_mcap(rec, &[], &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/scene")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

fn header() -> RecordingHeader {
    RecordingHeader {
        format: FORMAT.into(),
        scenario: "s".into(),
        pipeline: "p".into(),
        seed: 1,
        dt_s: 0.1,
        duration_s: 1.0,
        robot_radius_m: 0.3,
        robot_start: [0.0, 0.0],
        goal: [5.0, 0.0],
        goal_tolerance_m: 0.2,
        obstacles: Vec::new(),
        scoring: Default::default(),
    }
}

#[test]
fn a_person_who_leaves_is_deleted_from_the_scene_and_one_unaware_of_the_robot_is_drawn_apart() {
    let header = header();
    let frames = vec![
        frame(0.0, vec![person(1, true), person(2, false)]),
        frame(0.1, vec![person(1, true), person(2, false)]),
        frame(0.2, vec![person(1, true)]),
    ];
    let scenes = scenes(&Recording { header, frames }, "leave");
    let deleted: Vec<Vec<Value>> =
        scenes.iter().map(|s| s["deletions"].as_array().cloned().unwrap_or_default()).collect();
    assert!(deleted[0].is_empty() && deleted[1].is_empty());
    assert_eq!(deleted[2].len(), 1);
    assert_eq!((deleted[2][0]["type"].as_u64(), deleted[2][0]["id"].as_str()), (Some(0), Some("person-2")));
    let colour = |id: &str| {
        let e = scenes[1]["entities"].as_array().unwrap().iter().find(|e| e["id"] == id).unwrap().clone();
        e["cylinders"][0]["color"].clone()
    };
    assert_ne!(colour("person-1"), colour("person-2"));
}

#[test]
fn the_robot_is_drawn_once_in_its_own_frame_which_tf_moves() {
    let mut frames = vec![frame(0.0, vec![person(1, true)]), frame(0.1, vec![person(1, true)])];
    frames[1].robot.x = 0.5;
    let scenes = scenes(&Recording { header: header(), frames }, "robot");
    let robots: Vec<Vec<Value>> = scenes
        .iter()
        .map(|s| s["entities"].as_array().unwrap().iter().filter(|e| e["id"] == "robot").cloned().collect())
        .collect();
    assert_eq!(robots[0].len(), 1, "the first message draws the robot");
    assert!(robots[1].is_empty(), "later ones leave it to /tf");
    let robot = &robots[0][0];
    assert_eq!((robot["frame_id"].as_str(), robot["frame_locked"].as_bool()), (Some("robot"), Some(true)));
    // At the frame's origin: where /tf puts the robot.
    let at = &robot["cylinders"][0]["pose"]["position"];
    assert_eq!((at["x"].as_f64(), at["y"].as_f64()), (Some(0.0), Some(0.0)));
    // A person's entity is in the world frame, and not frame-locked.
    let person = &scenes[1]["entities"][0];
    assert_eq!((person["frame_id"].as_str(), person.get("frame_locked")), (Some("world"), None));
}
