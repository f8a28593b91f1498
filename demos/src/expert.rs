//! Demonstrations where the robot drives: the expert pipeline (`configs/pipelines/expert.toml`)
//! run in the simulator over every scenario family of a suite.
//!
//! At every `stride`-th tick the social stage's input is turned into the CNP's inputs by the
//! planner's own [`CnpView`] — the image with walls and the forecasts the pipeline actually
//! made, the local goal `lookahead_m` along the route, the robot's frame (its heading), its
//! velocity as the context point — and paired, after the episode, with what the expert then
//! did: the robot's positions over the next 4.8 s (13 points), in that frame. So the learner
//! is trained on exactly the inputs it will be given when it plans.
//!
//! DAgger (`learner = …` in the spec): the learner's pipeline drives instead, and the expert,
//! called on the very same input each tick, labels the state with its own plan.
//!
//! Splits: `train` and `val` are every family but `held_out`, on disjoint seed ranges; `test`
//! is the held-out family alone — or, with no `held_out`, every family on its own seed range —
//! never used in training or model selection.

use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use socnav_core::executor::Pipeline;
use socnav_core::kind::{self, Board, StageOf};
use socnav_core::{
    ConfigError, Executor, LocalPlan, PipelineConfig, Registry, SocialInput, StageError, Vec2,
};
use socnav_sim::episode::{run_episode, EpisodeOptions};
use socnav_sim::Scenario;
use socnav_social_cnp::image::{EgoFrame, ImageGeometry};
use socnav_social_cnp::view::nearest_people;
use socnav_social_cnp::CnpView;

use crate::social::{SocialDemo, HORIZON_S, NEAREST_PEOPLE, POINTS};
use crate::spec::ExpertSpec;

/// Time between path points, s.
const STEP_S: f64 = HORIZON_S / (POINTS - 1) as f64;

/// What the CNP would have been given at one tick.
struct TickSample {
    t_s: f64,
    frame: EgoFrame,
    /// The labeller's plan, `POINTS` points in the frame (DAgger); `None`: the executed path.
    label: Option<Vec<[f64; 2]>>,
    image: Vec<f32>,
    goal: [f64; 2],
    previous: [f64; 2],
    people: Vec<f32>,
}

/// The driving social stage, with the CNP's view of each tick written down — and, for DAgger,
/// the expert's plan for the same input as the label.
struct Recorder {
    inner: Box<dyn StageOf<kind::Social>>,
    labeller: Option<(Box<dyn StageOf<kind::Social>>, Box<LocalPlan>)>,
    view: CnpView,
    stride: usize,
    min_goal_m: f64,
    tick: usize,
    samples: Arc<Mutex<Vec<TickSample>>>,
}

/// A wrapper around another social stage, so it takes the board as the executor hands it on.
impl StageOf<kind::Social> for Recorder {
    fn reset(&mut self) {
        self.inner.reset();
        if let Some((l, _)) = &mut self.labeller {
            l.reset();
        }
        self.tick = 0;
    }

    fn step(&mut self, board: &Board<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        self.inner.step(board, out)?;
        let input = &SocialInput::gather(board);
        let tick = self.tick;
        self.tick += 1;
        let robot = input.robot;
        let frame = CnpView::frame(robot);
        // The labeller plans every tick (its plans are consistent with its previous ones).
        let label = match &mut self.labeller {
            Some((expert, plan)) => {
                expert.step(board, plan)?;
                Some(label_path(plan, robot.pose.position, &frame))
            }
            None => None,
        };
        if tick % self.stride != 0 || robot.distance_to_goal_m() < self.min_goal_m {
            return Ok(());
        }
        let goal = frame.to_ego(self.view.local_goal(input));
        let image = self.view.render(input, &frame).to_vec();
        // Where it was one path step ago at its current velocity (the context point t = −1/12).
        let v = frame.to_ego(robot.pose.position + robot.velocity);
        let mut people = vec![0.0; 5 * NEAREST_PEOPLE];
        nearest_people(&frame, input.tracks, &mut people);
        let sample = TickSample {
            t_s: robot.time_s,
            frame,
            label,
            image,
            goal: [goal.x, goal.y],
            previous: [-v.x * STEP_S, -v.y * STEP_S],
            people,
        };
        self.samples.lock().map_err(|_| StageError::Failed("demo recorder poisoned".into()))?.push(sample);
        Ok(())
    }
}

/// The expert's plan as a label: its positions at the path times (the robot now at t = 0),
/// in `frame`; past the plan's end, continued at its last segment's velocity.
fn label_path(plan: &LocalPlan, now: Vec2, frame: &EgoFrame) -> Vec<[f64; 2]> {
    let points = plan.as_slice();
    let at = |t_s: f64| -> Vec2 {
        let Some(last) = points.last() else { return now };
        if t_s <= 0.0 {
            return now;
        }
        if t_s > last.t_s {
            let before =
                points.len().checked_sub(2).map_or((0.0, now), |i| (points[i].t_s, points[i].position));
            let span = last.t_s - before.0;
            let v = if span > 0.0 { (last.position - before.1) / span } else { Vec2::ZERO };
            return last.position + v * (t_s - last.t_s);
        }
        let i = points.partition_point(|p| p.t_s < t_s);
        let (t0, p0) = if i == 0 { (0.0, now) } else { (points[i - 1].t_s, points[i - 1].position) };
        let b = &points[i];
        let frac = if b.t_s > t0 { (t_s - t0) / (b.t_s - t0) } else { 1.0 };
        p0.lerp(b.position, frac)
    };
    (0..POINTS)
        .map(|k| {
            let q = frame.to_ego(at(k as f64 * STEP_S));
            [q.x, q.y]
        })
        .collect()
}

/// Why an expert episode gave no demonstrations.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExpertDemoError {
    /// The pipeline could not be built.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The episode could not be set up.
    #[error(transparent)]
    Spawn(#[from] socnav_sim::world::SpawnError),
}

/// The demonstrations of one expert episode of `scenario` with `seed`.
pub fn episode_demos(
    spec: &ExpertSpec,
    pipeline: &PipelineConfig,
    learner: Option<&PipelineConfig>,
    registry: &Registry,
    scenario: &Scenario,
    seed: u64,
) -> Result<Vec<SocialDemo>, ExpertDemoError> {
    let expert = Pipeline::build(pipeline, registry)?;
    // DAgger: the learner drives, the expert labels; else the expert drives.
    let (driver, labeller) = match learner {
        Some(learner) => {
            (Pipeline::build(learner, registry)?, Some((expert.social, Box::new(LocalPlan::EMPTY))))
        }
        None => (expert, None),
    };
    let Pipeline { info, perception, forecaster, social, kinematic } = driver;
    let samples = Arc::new(Mutex::new(Vec::new()));
    let social = Box::new(Recorder {
        inner: social,
        labeller,
        view: CnpView::new(
            ImageGeometry::default(),
            HORIZON_S,
            spec.forecasts,
            spec.lookahead_m,
            spec.obstacle_margin_m,
        ),
        stride: spec.stride,
        min_goal_m: spec.min_goal_m,
        tick: 0,
        samples: Arc::clone(&samples),
    });
    let mut exec = Executor::new(Pipeline { info, perception, forecaster, social, kinematic });
    let outcome = run_episode(scenario, &mut exec, EpisodeOptions { seed })?;
    let frames = &outcome.recording.frames;
    let dt = scenario.scenario.dt_s;
    let position = |t_s: f64| {
        let k = ((t_s / dt).round() as usize).min(frames.len() - 1);
        Vec2::new(frames[k].robot.x, frames[k].robot.y)
    };
    let samples = std::mem::take(&mut *samples.lock().unwrap_or_else(|e| e.into_inner()));
    Ok(samples
        .into_iter()
        .map(|s| {
            let to = |p: Vec2| {
                let q = s.frame.to_ego(p);
                [q.x, q.y]
            };
            let path = s
                .label
                .unwrap_or_else(|| (0..POINTS).map(|k| to(position(s.t_s + k as f64 * STEP_S))).collect());
            let cv_path =
                (0..POINTS).map(|k| [-s.previous[0] * k as f64, -s.previous[1] * k as f64]).collect();
            SocialDemo { image: s.image, path, goal: s.goal, previous: s.previous, cv_path, people: s.people }
        })
        .collect())
}

/// Every demonstration of `jobs` (scenario index, seed), in job order, on all cores; with
/// `randomise`, each episode's family is first randomised by the spec's `[demos.randomise]`.
#[allow(clippy::too_many_arguments)]
pub fn demos_of(
    spec: &ExpertSpec,
    pipeline: &PipelineConfig,
    learner: Option<&PipelineConfig>,
    registry: &Registry,
    scenarios: &[Scenario],
    jobs: &[(usize, u64)],
    randomise: bool,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<SocialDemo>, ExpertDemoError> {
    let per_episode: Result<Vec<Vec<SocialDemo>>, ExpertDemoError> = jobs
        .par_iter()
        .map(|&(i, seed)| {
            let family = &scenarios[i];
            let randomised;
            let scenario = if randomise {
                randomised = spec.randomise.apply(family, seed);
                &randomised
            } else {
                family
            };
            let d = episode_demos(spec, pipeline, learner, registry, scenario, seed);
            done();
            d
        })
        .collect();
    Ok(per_episode?.into_iter().flatten().collect())
}
