//! Every metric on hand-computed trajectories.

use super::*;
use crate::map::ObstacleSpec;
use crate::recording::{Frame, PedestrianFrame, RecordingHeader, RobotFrame, FORMAT};

fn header(goal: [f64; 2], obstacles: Vec<ObstacleSpec>) -> RecordingHeader {
    RecordingHeader {
        format: FORMAT.into(),
        scenario: "t".into(),
        pipeline: "p".into(),
        seed: 0,
        dt_s: 1.0,
        duration_s: 10.0,
        robot_radius_m: 0.2,
        robot_start: [0.0, 0.0],
        goal,
        goal_tolerance_m: 0.25,
        obstacles,
        scoring: Default::default(),
    }
}

fn robot(x: f64, y: f64, theta: f64, vx: f64, vy: f64, omega: f64) -> RobotFrame {
    RobotFrame { x, y, theta, vx, vy, omega }
}

fn ped(id: u32, x: f64, y: f64, vx: f64, vy: f64) -> PedestrianFrame {
    PedestrianFrame { id, x, y, vx, vy, radius_m: 0.3, sees_robot: true }
}

fn frame(t: f64, r: RobotFrame, peds: Vec<PedestrianFrame>) -> Frame {
    Frame { t_s: t, robot: r, cmd: [0.0; 3], pedestrians: peds, fault: None, stages: None }
}

/// Robot from (0,0) to (4,0): at rest at t=0, then 1 m/s; a person stands at (2, 1).
fn straight_run() -> Recording {
    let frames = (0..=4)
        .map(|k| {
            let v = if k == 0 { 0.0 } else { 1.0 };
            frame(k as f64, robot(k as f64, 0.0, 0.0, v, 0.0, 0.0), vec![ped(1, 2.0, 1.0, 0.0, 0.0)])
        })
        .collect();
    Recording { header: header([4.0, 0.0], vec![]), frames }
}

#[test]
fn outcome_and_path_metrics() {
    let m = SocialMetrics::compute(&straight_run());
    assert_eq!((m.success, m.human_collision, m.obstacle_collision, m.timeout), (1.0, 0.0, 0.0, 0.0));
    assert_eq!(m.time_to_goal_s, 4.0);
    assert_eq!(m.path_length_m, 4.0);
    // ℓ* = 4 − 0.25 (the goal tolerance).
    assert!((m.path_length_ratio - 4.0 / 3.75).abs() < 1e-12);
    assert!((m.spl - 3.75 / 4.0).abs() < 1e-12);
}

#[test]
fn kinematic_metrics() {
    let m = SocialMetrics::compute(&straight_run());
    // Speeds 0,1,1,1,1; accelerations 1,0,0,0; jerks 1,0,0.
    assert!((m.mean_speed_mps - 0.8).abs() < 1e-12 && m.max_speed_mps == 1.0);
    assert!((m.mean_accel_mps2 - 0.25).abs() < 1e-12 && m.max_accel_mps2 == 1.0);
    assert!((m.mean_jerk_mps3 - 1.0 / 3.0).abs() < 1e-12 && m.max_jerk_mps3 == 1.0);
    assert_eq!(m.angular_jerk_rad_s3, 0.0);
    assert_eq!(m.path_irregularity_rad, 0.0);
    assert_eq!(m.stalled_time_s, 0.0);
}

#[test]
fn proximity_metrics() {
    let m = SocialMetrics::compute(&straight_run());
    // Edge distances √((k−2)²+1) − 0.5: 1.736, 0.914, 0.5, 0.914, 1.736.
    assert!((m.min_dist_to_human_m - 0.5).abs() < 1e-12);
    assert_eq!(m.intimate_space_pct, 0.0);
    assert!((m.personal_space_pct - 60.0).abs() < 1e-12);
    // Passing beside a standing person is never on a collision course.
    assert!(m.min_ttc_s.is_nan());
}

#[test]
fn time_to_collision_hand_computed() {
    // 2 m apart head-on at 1 m/s closing, radii 0.5: contact after 1.5 s.
    let t = time_to_collision(Vec2::new(2.0, 0.0), Vec2::new(-1.0, 0.0), 0.5).unwrap();
    assert!((t - 1.5).abs() < 1e-12);
    assert_eq!(time_to_collision(Vec2::new(0.3, 0.0), Vec2::ZERO, 0.5), Some(0.0));
    assert_eq!(time_to_collision(Vec2::new(2.0, 0.0), Vec2::new(1.0, 0.0), 0.5), None);
    // And in an episode: a person 2.5 m ahead, robot at 1 m/s.
    let frames = vec![frame(0.0, robot(0.0, 0.0, 0.0, 1.0, 0.0, 0.0), vec![ped(1, 2.5, 0.0, 0.0, 0.0)])];
    let m = SocialMetrics::compute(&Recording { header: header([9.0, 0.0], vec![]), frames });
    assert!((m.min_ttc_s - 2.0).abs() < 1e-12, "{}", m.min_ttc_s);
}

#[test]
fn social_work_is_the_sfm_repulsion_on_people() {
    // Robot at rest at the origin, a person 1 m away, one frame of 1 s: V0/σ·exp(−1/σ).
    let frames = vec![frame(0.0, robot(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), vec![ped(1, 1.0, 0.0, 0.0, 0.0)])];
    let m = SocialMetrics::compute(&Recording { header: header([9.0, 0.0], vec![]), frames });
    let expected = 2.1 / 0.3 * (-1.0f64 / 0.3).exp();
    assert!((m.social_work - expected).abs() < 1e-4, "{} vs {expected}", m.social_work);
}

#[test]
fn pedestrian_deceleration_near_the_robot() {
    // A person 1 m from the robot slows from 1.0 to 0.5 m/s in 1 s; another 5 m away stops dead.
    let frames = vec![
        frame(
            0.0,
            robot(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            vec![ped(1, 1.0, 0.0, 1.0, 0.0), ped(2, 5.0, 0.0, 1.0, 0.0)],
        ),
        frame(
            1.0,
            robot(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            vec![ped(1, 1.0, 0.5, 0.0, 0.5), ped(2, 5.0, 0.0, 0.0, 0.0)],
        ),
    ];
    let m = SocialMetrics::compute(&Recording { header: header([9.0, 0.0], vec![]), frames });
    assert!((m.ped_deceleration_mps2 - 0.5).abs() < 1e-12, "{}", m.ped_deceleration_mps2);
}

#[test]
fn intrusion_stall_irregularity_and_angular_jerk() {
    // The robot stands still facing +y (goal at +x) with a person 0.6 m away (edge 0.1 m),
    // while its turn rate goes 0, 1, 0 rad/s.
    let frames: Vec<Frame> = [0.0, 1.0, 0.0]
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            frame(
                k as f64,
                robot(0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, w),
                vec![ped(1, 0.6, 0.0, 0.0, 0.0)],
            )
        })
        .collect();
    let m = SocialMetrics::compute(&Recording { header: header([5.0, 0.0], vec![]), frames });
    assert_eq!(m.intimate_space_pct, 100.0);
    assert_eq!(m.personal_space_pct, 100.0);
    assert_eq!(m.stalled_time_s, 2.0, "frames 1 and 2 are stalled");
    assert!((m.path_irregularity_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!(m.angular_jerk_rad_s3, 2.0);
    assert_eq!((m.success, m.timeout, m.spl), (0.0, 1.0, 0.0));
    assert!(m.time_to_goal_s.is_nan());
    assert!((m.min_dist_to_human_m - 0.1).abs() < 1e-12);
}

#[test]
fn collisions_and_path_ratio() {
    // A detour (0,0)→(0,3)→(4,3)→(4,0) of 10 m for a 3.75 m optimum, touching an obstacle
    // and a person on the way.
    let pts = [(0.0, 0.0), (0.0, 3.0), (4.0, 3.0), (4.0, 0.0)];
    let frames: Vec<Frame> = pts
        .iter()
        .enumerate()
        .map(|(k, &(x, y))| {
            let peds = if k == 1 { vec![ped(1, 0.0, 3.3, 0.0, 0.0)] } else { vec![] };
            frame(k as f64, robot(x, y, 0.0, 0.0, 0.0, 0.0), peds)
        })
        .collect();
    let obstacles = vec![ObstacleSpec::Circle { center: [4.0, 3.1], radius_m: 0.05 }];
    let m = SocialMetrics::compute(&Recording { header: header([4.0, 0.0], obstacles), frames });
    assert_eq!((m.human_collision, m.obstacle_collision, m.success), (1.0, 1.0, 0.0));
    assert_eq!(m.human_collision_robot_moving, 0.0, "recorded at rest: the person touched a standing robot");
    assert_eq!(m.path_length_m, 10.0);
    assert!((m.path_length_ratio - 10.0 / 3.75).abs() < 1e-12);
    assert_eq!(m.spl, 0.0, "no success, no SPL");
    // It reached the goal at t = 3, but collided: navigation time counts successes only.
    assert!(m.time_to_goal_s.is_nan(), "{}", m.time_to_goal_s);
    assert_eq!(SocialMetrics::NAMES.len(), m.values().len());
    assert_eq!(
        SocialMetrics::from_values(m.values()).values().map(f64::to_bits),
        m.values().map(f64::to_bits)
    );
}

/// Robot from (0,0) to (8,0) at 1 m/s; a person walks at it from (8, 0) at 1 m/s, so the time
/// to collision is (gap − 0.5) / 2 at frame k. The robot steps aside to `aside_m` at
/// `swerve_at_s`.
fn head_on(swerve_at_s: f64, aside_m: f64) -> Recording {
    let frames = (0..=8)
        .map(|k| {
            let t = k as f64;
            let y = if t >= swerve_at_s { aside_m } else { 0.0 };
            let person = ped(1, 8.0 - t, 0.0, -1.0, 0.0);
            frame(t, robot(t, y, 0.0, 1.0, 0.0, 0.0), vec![person])
        })
        .collect();
    Recording { header: header([8.0, 0.0], vec![]), frames }
}

#[test]
fn early_deviation_and_maneuver_lead_by_hand() {
    // Gap at frame k: 8 − 2k, edge gap 7.5 − 2k; closing at 2 m/s → TTC (7.5 − 2k) / 2 < 4
    // first at k = 0 (3.75 s): the robot has not deviated yet.
    let late = SocialMetrics::compute(&head_on(2.0, 0.5));
    assert_eq!(late.early_deviation_m, 0.0);
    // Closest approach at k = 4 (robot at (4, 0.5), person at (4, 0)); deviation > 0.2 m
    // from t = 2: a lead of 2 s.
    assert_eq!(late.maneuver_lead_s, 2.0);
    // Already 0.4 m aside at t = 0 (still on a collision course with radii 0.5: TTC 3.85 s):
    // deviation 0.4 m when the threat appears.
    let early = SocialMetrics::compute(&head_on(0.0, 0.4));
    assert_eq!(early.early_deviation_m, 0.4);
    assert_eq!(early.maneuver_lead_s, 4.0);
    // So far aside (1 m) that the robot itself is never on a collision course: the threat to
    // the straight line still appears at t = 0, and the robot is credited with its 1 m.
    let wide = SocialMetrics::compute(&head_on(0.0, 1.0));
    assert_eq!(wide.early_deviation_m, 1.0);
    assert!(wide.min_ttc_s.is_nan());
    // Never aside: no lead.
    let never = SocialMetrics::compute(&head_on(99.0, 0.5));
    assert_eq!((never.early_deviation_m, never.maneuver_lead_s), (0.0, 0.0));
}

#[test]
fn early_maneuver_metrics_are_undefined_without_people() {
    let mut rec = straight_run();
    for f in &mut rec.frames {
        f.pedestrians.clear();
    }
    let m = SocialMetrics::compute(&rec);
    assert!(m.early_deviation_m.is_nan() && m.maneuver_lead_s.is_nan());
}
