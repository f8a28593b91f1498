//! What `/scene` and `/tf` draw, read back from a written MCAP: people coloured by whether they
//! react to the robot, each drawn once in their own frame and moved by `/tf`, drawn again when
//! their colour changes, departed people deleted; the robot once, locked to its frame.

use super::*;
use socnav_sim::recording::{Frame, PedestrianFrame, RecordingHeader, RobotFrame, FORMAT};

fn person(id: u32, sees_robot: bool) -> PedestrianFrame {
    PedestrianFrame { id, x: id as f64, y: 1.0, vx: 0.5, vy: 0.0, radius_m: 0.3, sees_robot }
}

fn frame(t_s: f64, pedestrians: Vec<PedestrianFrame>) -> Frame {
    let robot = RobotFrame { x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0 };
    Frame { t_s, robot, cmd: [0.0; 3], pedestrians, fault: None, stages: None }
}

/// The messages on `topic` of `rec` written as MCAP.
fn messages(rec: &Recording, name: &str, topic: &str) -> Vec<Value> {
    let path = std::env::temp_dir().join(format!("socnav-mcap-{}-{name}.mcap", std::process::id()));
    write_mcap(rec, &[], &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

/// The `/scene` messages of `rec` written as MCAP.
fn scenes(rec: &Recording, name: &str) -> Vec<Value> {
    messages(rec, name, "/scene")
}

/// A number as the viewer reads it: absent (the writer leaves out what is at its default) is 0.
fn viewer_number(v: &Value) -> f64 {
    if v.is_null() {
        0.0
    } else {
        v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
    }
}

/// The ids of the entities of a `/scene` message.
fn ids(scene: &Value) -> Vec<&str> {
    scene["entities"].as_array().unwrap().iter().map(|e| e["id"].as_str().unwrap()).collect()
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
        frame(0.3, vec![person(1, true), person(2, false)]),
    ];
    let scenes = scenes(&Recording { header, frames }, "leave");
    assert_eq!(ids(&scenes[3]), ["person-2"], "one who comes back is drawn again");
    let deleted: Vec<Vec<Value>> =
        scenes.iter().map(|s| s["deletions"].as_array().cloned().unwrap_or_default()).collect();
    assert!(deleted[0].is_empty() && deleted[1].is_empty());
    assert_eq!(deleted[2].len(), 1);
    assert_eq!((deleted[2][0]["type"].as_u64(), deleted[2][0]["id"].as_str()), (Some(0), Some("person-2")));
    let colour = |id: &str| {
        let e = scenes[0]["entities"].as_array().unwrap().iter().find(|e| e["id"] == id).unwrap().clone();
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
    assert_eq!((viewer_number(&at["x"]), viewer_number(&at["y"])), (0.0, 0.0));
}

#[test]
fn a_person_is_drawn_once_in_their_own_frame_which_tf_moves_and_again_when_their_colour_changes() {
    let mut frames: Vec<Frame> = (0..4).map(|k| frame(0.1 * k as f64, vec![person(1, true)])).collect();
    frames[1].pedestrians[0].x = 1.5;
    frames[2].pedestrians[0].x = 2.0;
    frames[3].pedestrians[0].sees_robot = false;
    frames[3].pedestrians.push(person(4, true));
    let rec = Recording { header: header(), frames };
    let scenes = scenes(&rec, "person-frame");
    fn person_ids(s: &Value) -> Vec<&str> {
        ids(s).into_iter().filter(|id| id.starts_with("person-")).collect()
    }
    assert_eq!(person_ids(&scenes[0]), ["person-1"]);
    assert!(person_ids(&scenes[1]).is_empty() && person_ids(&scenes[2]).is_empty(), "moving is /tf's");
    assert_eq!(person_ids(&scenes[3]), ["person-1", "person-4"], "a new colour, a newcomer");
    let first = &scenes[0]["entities"].as_array().unwrap().iter().find(|e| e["id"] == "person-1").unwrap();
    assert_eq!((first["frame_id"].as_str(), first["frame_locked"].as_bool()), (Some("person-1"), Some(true)));
    let at = &first["cylinders"][0]["pose"]["position"];
    assert_eq!((viewer_number(&at["x"]), viewer_number(&at["y"])), (0.0, 0.0));
    let recoloured = &scenes[3]["entities"][0];
    assert_ne!(recoloured["cylinders"][0]["color"], first["cylinders"][0]["color"]);
    // /tf: the robot, then each person at their position, every step.
    let tf = messages(&rec, "person-tf", "/tf");
    assert_eq!(tf.len(), 4);
    let frames_of = |m: &Value| -> Vec<(String, f64)> {
        m["transforms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                (t["child_frame_id"].as_str().unwrap().to_owned(), viewer_number(&t["translation"]["x"]))
            })
            .collect()
    };
    assert_eq!(frames_of(&tf[0]), [("robot".to_owned(), 0.0), ("person-1".to_owned(), 1.0)]);
    assert_eq!(frames_of(&tf[2]), [("robot".to_owned(), 0.0), ("person-1".to_owned(), 2.0)]);
    assert_eq!(frames_of(&tf[3]).len(), 3);
    assert_eq!(tf[1]["transforms"][1]["parent_frame_id"], "world");
}

#[test]
fn the_robot_path_has_a_pose_every_fifth_of_a_second_and_ends_where_the_robot_is() {
    for steps in [25, 24] {
        let frames: Vec<Frame> = (0..steps)
            .map(|k| {
                let mut f = frame(0.1 * k as f64, Vec::new());
                f.robot.x = 0.1 * k as f64;
                f
            })
            .collect();
        let paths =
            messages(&Recording { header: header(), frames }, &format!("path-{steps}"), "/robot/path");
        let xs = |m: &Value| -> Vec<f64> {
            m["poses"].as_array().unwrap().iter().map(|p| viewer_number(&p["position"]["x"])).collect()
        };
        assert_eq!(paths.len(), 4, "at 0, 1 and 2 s and at the end");
        assert_eq!(xs(&paths[1]), [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        let end = xs(&paths[3]);
        let last_x = 0.1 * (steps - 1) as f64;
        assert!((end[end.len() - 1] - last_x).abs() < 1e-6, "{end:?} ends where the robot is, {last_x}");
        assert_eq!(end.len(), 13, "{end:?}");
    }
}
