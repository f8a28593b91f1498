//! The environment against `socnav run`: same seed, same episode; the pipeline stages around
//! an agent; refused input; a batch equal to single environments.

use std::path::PathBuf;

use socnav_gym::vec_env::Command;
use socnav_gym::{AgentRole, EnvSpec, GymEnv, GymError, ObservationKind, RewardKind, VecGymEnv};

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

#[test]
fn replaying_a_pipelines_commands_gives_its_episode_frame_for_frame() {
    let (pipeline, scenario) =
        (repo("configs/pipelines/default.toml"), repo("configs/scenarios/circle_crossing.toml"));
    let run = socnav_cli::run_files(&pipeline, &scenario, 7).unwrap();
    let mut spec = EnvSpec::new(&scenario);
    spec.terminate_on_collision = false;
    let mut env = GymEnv::new(spec).unwrap();
    env.reset(7).unwrap();
    let frames = &run.recording.frames;
    for (k, frame) in frames.iter().enumerate().skip(1) {
        let r = env.step(&[frame.cmd[0], frame.cmd[2]]).unwrap();
        assert_eq!(r.terminated || r.truncated, k == frames.len() - 1, "step {k}");
    }
    let ours = env.recording().unwrap();
    assert_eq!(ours.frames.len(), frames.len());
    for (a, b) in ours.frames.iter().zip(frames) {
        assert_eq!(
            (a.robot.x, a.robot.y, a.robot.theta),
            (b.robot.x, b.robot.y, b.robot.theta),
            "t = {}",
            a.t_s
        );
        assert_eq!(a.pedestrians, b.pedestrians, "t = {}", a.t_s);
    }
    assert_eq!(env.metrics().unwrap().success, f64::from(u8::from(run.metrics.success)));
}

#[test]
fn the_same_seed_gives_the_same_observations_and_another_seed_others() {
    let spec = EnvSpec::new(repo("configs/scenarios/crowdnav_circle_crossing.toml"));
    let mut env = GymEnv::new(spec).unwrap();
    let first = env.reset(3).unwrap().clone();
    let after: Vec<_> = (0..5).map(|_| (env.step(&[0.0, 1.0]).unwrap(), env.observation().clone())).collect();
    assert_eq!(env.reset(3).unwrap(), &first);
    for (r, o) in &after {
        assert_eq!((&env.step(&[0.0, 1.0]).unwrap(), env.observation()), (r, o));
    }
    assert_ne!(env.reset(4).unwrap(), &first);
}

#[test]
fn as_the_social_planner_the_agent_is_tracked_by_the_pipelines_dwa_to_the_goal() {
    // Sub-goals straight ahead towards the goal on an empty-ish crossing: DWA tracks them.
    let mut spec = EnvSpec::new(repo("configs/scenarios/crossing.toml"));
    spec.pipeline = Some(repo("configs/pipelines/default.toml"));
    spec.agent = AgentRole::Social;
    spec.reward = RewardKind::Social;
    let mut env = GymEnv::new(spec).unwrap();
    assert_eq!(env.action_space().names, ["subgoal_dx_m", "subgoal_dy_m"]);
    assert!((env.step_s() - 0.1).abs() < 1e-12);
    env.reset(11).unwrap();
    let mut total = 0.0;
    let mut last = None;
    for _ in 0..env.max_episode_steps() {
        // The goal in the robot frame is the first two values of `robot`.
        let goal = &env.observation().floats[..2];
        let r = env.step(&[goal[0] as f64, goal[1] as f64]).unwrap();
        total += r.reward;
        let done = r.terminated || r.truncated;
        last = Some(r);
        if done {
            break;
        }
    }
    let last = last.unwrap();
    let metrics = env.metrics().unwrap();
    assert!(last.terminated && metrics.path_length_m > 3.0, "{last:?} {metrics:?}");
    assert!(total > 0.0, "progress pays: {total}");
}

#[test]
fn as_the_kinematic_planner_the_agent_sees_the_pipelines_plan() {
    let mut spec = EnvSpec::new(repo("configs/scenarios/circle_crossing.toml"));
    spec.pipeline = Some(repo("configs/pipelines/default.toml"));
    spec.agent = AgentRole::Kinematic;
    let mut env = GymEnv::new(spec).unwrap();
    let names: Vec<_> = env.layout().parts.iter().map(|p| p.name).collect();
    assert_eq!(names, ["robot", "people", "mask", "plan"]);
    let obs = env.reset(2).unwrap();
    // The goal planner's plan heads for the goal: its last waypoint is ahead of the robot.
    let plan = &obs.floats[obs.floats.len() - 24..];
    assert!(plan[22] > 1.0, "{plan:?}");
}

#[test]
fn bad_calls_and_bad_actions_are_errors_not_crashes() {
    let mut env = GymEnv::new(EnvSpec::new(repo("configs/scenarios/circle_crossing.toml"))).unwrap();
    assert!(matches!(env.step(&[0.5, 0.0]), Err(GymError::State(_))));
    env.reset(1).unwrap();
    let e = env.step(&[f64::NAN, 0.0]).unwrap_err().to_string();
    assert!(e.contains("v_mps must be finite"), "{e}");
    assert!(env.step(&[1.0, 0.0, 0.0]).unwrap_err().to_string().contains("2 values"));
    // The failed calls lost nothing: the episode goes on from where it was.
    assert_eq!(env.recording().unwrap().frames.len(), 1);
    let mut spec = EnvSpec::new(repo("configs/scenarios/circle_crossing.toml"));
    spec.observation = ObservationKind::Scan;
    spec.pipeline = Some(repo("configs/pipelines/no-such.toml"));
    spec.agent = AgentRole::Social;
    assert!(GymEnv::new(spec).is_err());
    assert!(GymEnv::new(EnvSpec::new(repo("configs/scenarios/no-such.toml"))).is_err());
}

#[test]
fn an_ended_episode_must_be_reset() {
    let mut spec = EnvSpec::new(repo("configs/scenarios/crowdnav_circle_crossing.toml"));
    spec.observation = ObservationKind::CrowdNav;
    let mut env = GymEnv::new(spec).unwrap();
    env.reset(5).unwrap();
    let mut steps = 0;
    while !env.done() {
        env.step(&[0.0, 0.0]).unwrap();
        steps += 1;
    }
    assert_eq!(steps, env.max_episode_steps(), "standing still runs out of time");
    assert!(matches!(env.step(&[0.0, 0.0]), Err(GymError::State(_))));
    let rgb = env.render_rgb(64).unwrap();
    assert_eq!(rgb.len(), 64 * 64 * 3);
    assert!(rgb.iter().any(|&b| b != 255), "something is drawn");
}

#[test]
fn an_image_observation_of_a_scenario_without_an_image_is_a_clear_error() {
    let mut spec = EnvSpec::new(repo("configs/scenarios/crowdnav_circle_crossing.toml"));
    spec.observation = ObservationKind::Image;
    let message = GymEnv::new(spec).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("image_cells = 0"), "{message}");
}

#[test]
fn a_batch_equals_single_environments_stepped_in_turn() {
    let mut spec = EnvSpec::new(repo("configs/scenarios/circle_crossing.toml"));
    spec.observation = ObservationKind::Image;
    let n = 3;
    let mut batch = VecGymEnv::new(&spec, n).unwrap();
    let mut singles: Vec<GymEnv> = (0..n).map(|_| GymEnv::new(spec.clone()).unwrap()).collect();
    let resets: Vec<Command> = (0..n as u64).map(|i| Command::Reset(10 + i)).collect();
    let mut b = batch.run(&resets).unwrap();
    for round in 0..40 {
        let mut floats = Vec::new();
        let mut bytes = Vec::new();
        for (i, env) in singles.iter_mut().enumerate() {
            if round == 0 {
                env.reset(10 + i as u64).unwrap();
            }
            floats.extend_from_slice(&env.observation().floats);
            bytes.extend_from_slice(&env.observation().bytes);
        }
        assert_eq!((&b.floats, &b.bytes), (&floats, &bytes), "round {round}");
        let actions: Vec<[f64; 2]> = (0..n).map(|i| [0.2 * i as f64, 0.9]).collect();
        let commands: Vec<Command> = actions.iter().map(|a| Command::Step(a)).collect();
        b = batch.run(&commands).unwrap();
        for (i, env) in singles.iter_mut().enumerate() {
            assert_eq!(env.step(&actions[i]).unwrap(), b.steps[i], "round {round}, env {i}");
        }
        if b.steps.iter().any(|s| s.terminated || s.truncated) {
            return;
        }
    }
}
