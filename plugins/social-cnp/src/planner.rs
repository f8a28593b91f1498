//! [`CnpPlanner`]: image + local goal → one ONNX call → `LocalPlan`.

use crate::image::{ImageGeometry, CHANNELS};
use crate::view::{nearest_people, CnpView};
use serde::{Deserialize, Serialize};
use socnav_core::{
    ConfigError, LocalPlan, PlanPoint, SocialInput, SocialPlanner, StageConfig, StageError, Vec2,
    MAX_PLAN_POINTS,
};
use socnav_onnx::{Contract, Dim, OnnxModel, Port};

/// The model contract (see `models/cnp/README.md`).
pub const CNP_CONTRACT: Contract = Contract {
    name: "socnav-cnp/1",
    inputs: &[
        Port { name: "context", dims: &[Dim::Dynamic("batch"), Dim::Dynamic("points"), Dim::Fixed(3)] },
        Port { name: "context_mask", dims: &[Dim::Dynamic("batch"), Dim::Dynamic("points")] },
        Port { name: "goal", dims: &[Dim::Dynamic("batch"), Dim::Fixed(2)] },
        Port { name: "query_t", dims: &[Dim::Dynamic("batch"), Dim::Dynamic("queries")] },
    ],
    // The surroundings, as the image (CNN) or as the nearest people (vector variant): a model
    // takes one of the two.
    optional_inputs: &[
        Port {
            name: "image",
            dims: &[Dim::Dynamic("batch"), Dim::Model("channels"), Dim::Model("side"), Dim::Model("side")],
        },
        Port { name: "people", dims: &[Dim::Dynamic("batch"), Dim::Model("people"), Dim::Fixed(5)] },
    ],
    outputs: &[
        Port { name: "mean", dims: &[Dim::Dynamic("batch"), Dim::Dynamic("queries"), Dim::Fixed(2)] },
        Port { name: "sigma", dims: &[Dim::Dynamic("batch"), Dim::Dynamic("queries"), Dim::Fixed(2)] },
    ],
};

/// What the model is conditioned on besides the image and the goal (metadata
/// `socnav.conditioning`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Conditioning {
    /// The start (t = 0) and the end (t = 1): the bars task.
    Endpoints,
    /// The robot's velocity, as the point it would have come from at t = −1, and the start.
    PreviousAndStart,
}

/// Parameters of [`CnpPlanner`].
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CnpParams {
    /// The ONNX model, relative to the pipeline file.
    pub model: String,
    /// Points of the local plan, spread over the model's horizon.
    pub plan_points: usize,
    /// The goal given to the CNP: the point this far along the route to the robot's goal (the
    /// goal itself when nearer), m. Walkers in the training data were a median 8 m from theirs.
    pub lookahead_m: f64,
    /// σ of a plan point = `sigma_scale` × the CNP's larger axis σ × the model's calibration
    /// factor (metadata `socnav.sigma_scale`, fitted on validation in training), m/m.
    pub sigma_scale: f64,
    /// Upper bound on a plan point's σ, m.
    pub sigma_max_m: f64,
    /// Clearance from static obstacles when routing to the local goal, beyond the robot radius, m.
    pub obstacle_margin_m: f64,
    /// Draw the forecasts into the image (default: as the model was trained, from its metadata).
    pub use_forecasts: Option<bool>,
    /// Within this distance of the goal the plan follows the route to it (the walkers of the
    /// training data were all at least 2 m from their goals), m.
    pub direct_within_m: f64,
    /// Speed along the route when it is followed instead of the CNP, m/s (the `goal`
    /// planner's `speed_mps`).
    pub direct_speed_mps: f64,
    /// σ of the route's waypoints when it is followed, m (the `goal` planner's `sigma_m`: a
    /// tracker may go around people on it).
    pub route_sigma_m: f64,
    /// Once the route replaces the CNP, it is followed for at least this long, s, so the plan
    /// does not jump between the two every tick. Measured (expert+DAgger model, seeds 1–10):
    /// 1 s made the blind corner 0/10 and 0.3 s 4/10 against 9/10 without, so the default is 0.
    pub fallback_hold_s: f64,
    /// A CNP plan that ends less than this much nearer its goal than the robot is now, or that
    /// passes closer to a static obstacle than the routing clearance, is replaced by the route
    /// for that tick (the model is outside what it learned: walkers without walls), m.
    /// Negative lets a plan end up to that much farther from the goal: yielding, stepping
    /// aside for a group, which a model learned from the expert does on purpose.
    pub min_progress_m: f64,
}

impl Default for CnpParams {
    fn default() -> Self {
        Self {
            model: String::new(),
            plan_points: 12,
            lookahead_m: 8.0,
            sigma_scale: 1.0,
            sigma_max_m: 1.0,
            obstacle_margin_m: 0.2,
            use_forecasts: None,
            direct_within_m: 2.0,
            direct_speed_mps: 1.0,
            route_sigma_m: 0.5,
            fallback_hold_s: 0.0,
            min_progress_m: 0.5,
        }
    }
}

/// The `cnn-cnp` social planner.
#[derive(Debug)]
pub struct CnpPlanner {
    params: CnpParams,
    model: OnnxModel,
    conditioning: Conditioning,
    /// People of the vector variant (0: the model takes the image).
    nearest_people: usize,
    people: Vec<f32>,
    view: CnpView,
    /// σ calibration measured in training (metadata `socnav.sigma_scale`; 1 without it).
    calibrated_sigma_scale: f64,
    /// The route is followed (not the CNP) until this time, s.
    route_until_s: f64,
    query_t: Vec<f32>,
}

fn metadata_f64(model: &OnnxModel, key: &str) -> Option<f64> {
    model.metadata(key)?.trim().parse().ok().filter(|v: &f64| v.is_finite() && *v > 0.0)
}

/// Binds the model's inputs and outputs once, at their shapes for one plan of `plan_points`
/// points (the image of `side` cells or the `people` nearest, whichever the model takes).
fn bind_model(
    model: &mut OnnxModel,
    plan_points: usize,
    side: usize,
    people: usize,
) -> Result<(), socnav_onnx::OnnxError> {
    let q = plan_points;
    model.bind(
        &[&[1, 2, 3], &[1, 2], &[1, 2], &[1, q], &[1, CHANNELS, side, side], &[1, people, 5]],
        &[&[1, q, 2], &[1, q, 2]],
    )
}

impl CnpPlanner {
    /// Builds the stage from its TOML table: loads the model and checks it.
    pub fn from_config(cfg: &StageConfig) -> Result<Self, ConfigError> {
        let p: CnpParams = cfg.parse()?;
        if p.model.is_empty() {
            return Err(cfg.invalid(
                "model",
                "missing: the ONNX model, e.g. model = \"../../models/cnp/eth_ucy_forecast.onnx\"",
            ));
        }
        if !(1..=MAX_PLAN_POINTS).contains(&p.plan_points) {
            return Err(
                cfg.invalid("plan_points", format!("must be 1…{MAX_PLAN_POINTS}, got {}", p.plan_points))
            );
        }
        cfg.require_non_negative(&[
            ("lookahead_m", p.lookahead_m),
            ("sigma_scale", p.sigma_scale),
            ("sigma_max_m", p.sigma_max_m),
            ("obstacle_margin_m", p.obstacle_margin_m),
            ("direct_within_m", p.direct_within_m),
            ("direct_speed_mps", p.direct_speed_mps),
            ("route_sigma_m", p.route_sigma_m),
            ("fallback_hold_s", p.fallback_hold_s),
        ])?;
        if !(p.min_progress_m.is_finite() && p.min_progress_m.abs() <= p.lookahead_m) {
            return Err(cfg.invalid(
                "min_progress_m",
                format!("must be within ±lookahead_m ({} m), got {}", p.lookahead_m, p.min_progress_m),
            ));
        }
        let path = cfg.params().resolve_path(&p.model);
        let mut model = OnnxModel::load(&path, CNP_CONTRACT)
            .map_err(|e| cfg.params().file_error("model", e.to_string()))?;
        let bad =
            |message: String| cfg.params().file_error("model", format!("{}: {message}", path.display()));
        let nearest_people = match (model.optional_input_shape(0), model.optional_input_shape(1)) {
            (Some(shape), None) if shape[1] != CHANNELS as i64 => {
                return Err(bad(format!("takes {}-channel images; this planner draws {CHANNELS}", shape[1])));
            }
            (Some(_), None) => 0,
            (None, Some(shape)) => shape[1] as usize,
            _ => return Err(bad("needs exactly one of the inputs `image` and `people`".into())),
        };
        if !matches!(model.metadata("socnav.kind").as_deref(), Some("eth-ucy" | "expert")) {
            return Err(bad("not a social model (metadata socnav.kind must be eth-ucy or expert; the bars model is for the synthetic task)".into()));
        }
        let (Some(resolution_m), Some(behind_m), Some(horizon_s)) = (
            metadata_f64(&model, "socnav.image_resolution_m"),
            metadata_f64(&model, "socnav.image_behind_m"),
            metadata_f64(&model, "socnav.horizon_s"),
        ) else {
            return Err(bad(
                "metadata socnav.image_resolution_m, socnav.image_behind_m and socnav.horizon_s are required"
                    .into(),
            ));
        };
        let side = model.optional_input_shape(0).map_or(0, |shape| shape[2] as usize);
        let geometry = ImageGeometry { side, resolution_m, behind_m };
        let trained_with = model.metadata("socnav.forecasts").is_none_or(|v| v == "true");
        let conditioning = match model.metadata("socnav.conditioning").as_deref() {
            None | Some("endpoints") => Conditioning::Endpoints,
            Some("previous+start") => Conditioning::PreviousAndStart,
            Some(other) => return Err(bad(format!("unknown metadata socnav.conditioning = `{other}`"))),
        };
        let forecasts = p.use_forecasts.unwrap_or(trained_with);
        bind_model(&mut model, p.plan_points, side, nearest_people).map_err(|e| bad(e.to_string()))?;
        let calibrated_sigma_scale = metadata_f64(&model, "socnav.sigma_scale").unwrap_or(1.0);
        Ok(Self {
            calibrated_sigma_scale,
            route_until_s: f64::NEG_INFINITY,
            people: vec![0.0; 5 * nearest_people],
            nearest_people,
            conditioning,
            view: CnpView::new(geometry, horizon_s, forecasts, p.lookahead_m, p.obstacle_margin_m),
            query_t: (1..=p.plan_points).map(|k| k as f32 / p.plan_points as f32).collect(),
            params: p,
            model,
        })
    }

    /// The model's horizon (t = 1), s.
    pub fn horizon_s(&self) -> f64 {
        self.view.horizon_s
    }

    /// The route (from [`CnpView::local_goal`]) walked at `direct_speed_mps`.
    fn follow_route(&self, robot: &socnav_core::RobotState, out: &mut LocalPlan) -> Result<(), StageError> {
        let times = self.query_t.iter().map(|t| *t as f64 * self.view.horizon_s);
        self.view.follow_route(robot, self.params.direct_speed_mps, self.params.route_sigma_m, times, out)
    }
}

impl SocialPlanner for CnpPlanner {
    fn reset(&mut self) {
        self.route_until_s = f64::NEG_INFINITY;
    }

    fn plan(&mut self, input: &SocialInput<'_>, out: &mut LocalPlan) -> Result<(), StageError> {
        let robot = input.robot;
        let frame = CnpView::frame(robot);
        let goal_world = self.view.local_goal(input);
        if robot.pose.position.distance(robot.goal) < self.params.direct_within_m
            || robot.time_s < self.route_until_s
        {
            return self.follow_route(robot, out);
        }
        let goal = frame.to_ego(goal_world);
        if self.nearest_people == 0 {
            self.view.render(input, &frame);
        } else {
            nearest_people(&frame, input.tracks, &mut self.people);
        }
        let context = match self.conditioning {
            // The robot now (t = 0) and the goal at t = 1.
            Conditioning::Endpoints => [0.0f32, 0.0, 0.0, 1.0, goal.x as f32, goal.y as f32],
            // Where the robot would have been a horizon ago at its current velocity (t = −1), and now.
            Conditioning::PreviousAndStart => {
                let [t, x, y] = self.view.velocity_context(robot, &frame);
                [t, x, y, 0.0, 0.0, 0.0]
            }
        };
        let goal_xy = [goal.x as f32, goal.y as f32];
        let q = self.query_t.len();
        // Into the tensors bound at load (`bind_model`): no allocation per tick.
        let image = self.view.image();
        let feeds: [&[f32]; 6] = [&context, &[1.0, 1.0], &goal_xy, &self.query_t, image, &self.people];
        for (k, feed) in feeds.iter().enumerate() {
            if let Some(input) = self.model.bound_input(k) {
                if input.len() != feed.len() {
                    return Err(StageError::Failed(format!(
                        "input {k}: {} values for a tensor of {}",
                        feed.len(),
                        input.len()
                    )));
                }
                input.copy_from_slice(feed);
            }
        }
        self.model.run_bound().map_err(|e| StageError::Failed(e.to_string()))?;
        // The plan's points and σ, read where the model wrote them.
        let (mean, sigma) = (self.model.bound_output(0), self.model.bound_output(1));
        if let Some(bad) = mean.iter().chain(sigma).find(|v| !v.is_finite()) {
            return Err(StageError::Failed(format!("model {} returned {bad}", self.model.path().display())));
        }
        let end = Vec2::new(mean[2 * (q - 1)] as f64, mean[2 * (q - 1) + 1] as f64);
        let clearance = robot.radius_m + self.params.obstacle_margin_m;
        let hits_wall = (0..q).any(|k| {
            let p = frame.to_world(Vec2::new(mean[2 * k] as f64, mean[2 * k + 1] as f64));
            self.view.clearance_m(p) < clearance
        });
        // The walkers it learned from had no walls and always made progress: outside that,
        // follow the route for this tick.
        if hits_wall || end.distance(goal) > goal.norm() - self.params.min_progress_m {
            self.route_until_s = robot.time_s + self.params.fallback_hold_s;
            return self.follow_route(robot, out);
        }
        out.clear();
        out.time_s = robot.time_s;
        let mut previous = robot.pose.position;
        for k in 0..q {
            let position = frame.to_world(Vec2::new(mean[2 * k] as f64, mean[2 * k + 1] as f64));
            let sigma_m = (sigma[2 * k].max(sigma[2 * k + 1]) as f64
                * self.calibrated_sigma_scale
                * self.params.sigma_scale)
                .min(self.params.sigma_max_m);
            let d = position - previous;
            let heading_rad = if d.norm() > 1e-6 { d.angle() } else { robot.pose.theta_rad };
            out.push(PlanPoint {
                t_s: self.query_t[k] as f64 * self.view.horizon_s,
                position,
                heading_rad,
                sigma_m,
            })?;
            previous = position;
        }
        Ok(())
    }
}
