//! [`CnpView`]: what the CNP is given each tick — the robot's frame, the local goal along the
//! route, the rendered image, the velocity context and the nearest-people vector — built by
//! one piece of code for the planner and for the demonstrations it learns from
//! (`socnav demos`), so training and planning see the same inputs.

use socnav_algorithms::grid_route::GridRouter;
use socnav_algorithms::route_walk::walk_route;
use socnav_core::{LocalPlan, RobotState, SocialInput, StageError, Tracks, Vec2};

use crate::image::{fade, render, EgoFrame, ImageGeometry, Mark, CHANNELS};

/// Forecast points drawn per person over the horizon.
const FORECAST_MARKS: usize = 12;

/// The CNP's inputs, with buffers reused every tick.
#[derive(Debug)]
pub struct CnpView {
    /// The image's geometry.
    pub geometry: ImageGeometry,
    /// The model's horizon (t = 1), s.
    pub horizon_s: f64,
    /// Whether the forecasts are drawn (channel 2).
    pub forecasts: bool,
    /// The local goal's distance along the route, m.
    pub lookahead_m: f64,
    /// Clearance from static obstacles when routing, beyond the robot's radius, m.
    pub obstacle_margin_m: f64,
    router: Box<GridRouter>,
    route: Vec<Vec2>,
    image: Vec<f32>,
}

impl CnpView {
    /// A view with the given geometry and settings.
    pub fn new(
        geometry: ImageGeometry,
        horizon_s: f64,
        forecasts: bool,
        lookahead_m: f64,
        obstacle_margin_m: f64,
    ) -> Self {
        Self {
            image: vec![0.0; CHANNELS * geometry.side * geometry.side],
            geometry,
            horizon_s,
            forecasts,
            lookahead_m,
            obstacle_margin_m,
            router: Box::default(),
            route: Vec::with_capacity(64),
        }
    }

    /// The robot's frame: at its position, +x along its heading.
    pub fn frame(robot: &RobotState) -> EgoFrame {
        EgoFrame::new(robot.pose.position, robot.pose.theta_rad)
    }

    /// The local goal: `lookahead_m` along the route from the robot to its goal (around the
    /// static obstacles of the input's image), world frame. Also keeps the route.
    pub fn local_goal(&mut self, input: &SocialInput<'_>) -> Vec2 {
        let robot = input.robot;
        let from = robot.pose.position;
        let clearances = [robot.radius_m + self.obstacle_margin_m, robot.radius_m, 0.0];
        self.router.route_leaving_inflation(input.image, from, robot.goal, &clearances, &mut self.route);
        if self.route.is_empty() {
            self.route.push(robot.goal);
        }
        let mut left = self.lookahead_m;
        let mut at = from;
        for &next in &self.route {
            let d = at.distance(next);
            if d >= left {
                return at.lerp(next, left / d.max(1e-12));
            }
            left -= d;
            at = next;
        }
        at
    }

    /// Distance from `p` to the nearest static obstacle of the image last routed on, m.
    pub fn clearance_m(&self, p: Vec2) -> f64 {
        self.router.clearance_m(p)
    }

    /// The last route (from [`Self::local_goal`]) walked at `speed_mps`, one point per time in
    /// `times_s`, each with σ `sigma_m`.
    pub fn follow_route(
        &self,
        robot: &RobotState,
        speed_mps: f64,
        sigma_m: f64,
        times_s: impl IntoIterator<Item = f64>,
        out: &mut LocalPlan,
    ) -> Result<(), StageError> {
        Ok(walk_route(robot, &self.route, speed_mps, times_s, sigma_m, out)?)
    }

    /// Renders the image of `input` in `frame` (static obstacles, people now, their forecasts
    /// fading over the horizon when [`Self::forecasts`]) and returns it.
    pub fn render(&mut self, input: &SocialInput<'_>, frame: &EgoFrame) -> &[f32] {
        let people = input.tracks.as_slice().iter().map(|a| Mark {
            position: a.position,
            radius_m: a.radius_m,
            intensity: 1.0,
        });
        let step_s = self.horizon_s / FORECAST_MARKS as f64;
        let horizon_s = self.horizon_s;
        let (forecast, now_s) = (input.forecast, input.robot.time_s);
        let predicted =
            forecast.as_slice().iter().enumerate().filter(|_| self.forecasts).flat_map(move |(i, f)| {
                (1..=FORECAST_MARKS).map(move |k| {
                    let t = k as f64 * step_s;
                    let position = forecast.at_time(i, now_s, t).position;
                    Mark { position, radius_m: f.radius_m, intensity: fade(t, horizon_s) }
                })
            });
        render(&self.geometry, frame, Some(input.image), people, predicted, &mut self.image);
        &self.image
    }

    /// The image last rendered.
    pub fn image(&self) -> &[f32] {
        &self.image
    }

    /// The velocity context point: where the robot would have been a horizon ago at its
    /// current velocity, `(t = −1, x, y)` in its frame.
    pub fn velocity_context(&self, robot: &RobotState, frame: &EgoFrame) -> [f32; 3] {
        let v = frame.to_ego(robot.pose.position + robot.velocity) * self.horizon_s;
        [-1.0, -v.x as f32, -v.y as f32]
    }
}

/// The vector variant's input: the `out.len() / 5` nearest tracks, `(x, y, vx, vy, 1)` in the
/// robot's frame (m, m/s), nearest first; missing ones are zeros.
pub fn nearest_people(frame: &EgoFrame, tracks: &Tracks, out: &mut [f32]) {
    out.fill(0.0);
    let mut order: [(f64, usize); socnav_core::MAX_AGENTS] = [(f64::INFINITY, 0); socnav_core::MAX_AGENTS];
    let agents = tracks.as_slice();
    for (i, a) in agents.iter().enumerate() {
        order[i] = (a.position.distance(frame.origin), i);
    }
    let order = &mut order[..agents.len()];
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (slot, &(_, i)) in out.chunks_exact_mut(5).zip(order.iter()) {
        let a = &agents[i];
        let p = frame.to_ego(a.position);
        let v = frame.to_ego(frame.origin + a.velocity);
        slot.copy_from_slice(&[p.x as f32, p.y as f32, v.x as f32, v.y as f32, 1.0]);
    }
}
