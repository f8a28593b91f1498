//! Random scenes for the optimiser's tests: walls in a 6 × 6 m image, people walking bending
//! paths, and limits loose or tight enough that every hinge is met.

use socnav_algorithms::distance_field::DistanceField;
use socnav_core::{Forecast, ForecastPoint, OccupancyImage, Pose2, Vec2};

use super::{ForecastBox, Scene};
use crate::band::Band;
use crate::params::TebParams;

/// A 6 × 6 m image with `cells` occupied (0.1 m cells, origin (−1, −3)).
pub(super) fn field(cells: &[(usize, usize)]) -> DistanceField {
    let mut img = OccupancyImage::EMPTY;
    img.reshape(60, 60, 0.1, Vec2::new(-1.0, -3.0)).unwrap();
    for &(x, y) in cells {
        img.cells[y * 60 + x] = 255;
    }
    let mut f = DistanceField::default();
    f.update(&img, 128);
    f
}

/// A person's start and velocity, (x, y) each.
pub(super) type Walker = ((f64, f64), (f64, f64));

pub(super) fn forecast(people: &[Walker], age_s: f64) -> Forecast {
    let mut f = Forecast { time_s: 5.0 - age_s, dt_s: 0.4, ..Forecast::EMPTY };
    for (id, &((x, y), (vx, vy))) in people.iter().enumerate() {
        let start = Vec2::new(x, y);
        let a = f.push_agent(id as u32, start, 0.3).unwrap();
        for k in 1..=6 {
            // Bending paths: the slope changes from segment to segment.
            let t = 0.4 * k as f64;
            let v = Vec2::new(vx, vy).rotated(0.2 * k as f64);
            a.push(ForecastPoint { position: start + v * t, sigma_m: 0.1 }).unwrap();
        }
    }
    f
}

pub(super) fn params(tight: bool) -> TebParams {
    let mut p = TebParams::default();
    if tight {
        p.max_vel_x = 0.4;
        p.max_vel_theta = 0.5;
        p.acc_lim_x = 0.3;
        p.acc_lim_theta = 0.5;
        p.max_vel_x_backwards = 0.05;
    } else {
        p.max_vel_x = 1.0;
        p.max_vel_theta = 2.0;
        p.acc_lim_x = 1.5;
        p.acc_lim_theta = 4.0;
    }
    p.min_obstacle_dist = 0.8;
    p.dynamic_obstacle_dist = 1.5;
    p
}

/// A band along +x: pose `i` at `(0.4·i + dx, dy, θ)` of `wobble[i] = (dx, dy, θ, ΔT)`, the
/// intervals the first `n − 1` of the `ΔT`s.
pub(super) fn wobbly_band(wobble: &[(f64, f64, f64, f64)]) -> Band {
    let n = wobble.len();
    let poses = wobble
        .iter()
        .enumerate()
        .map(|(i, &(dx, dy, th, _))| Pose2::new(0.4 * i as f64 + dx, dy, th))
        .collect();
    Band { poses, dts: wobble[..n - 1].iter().map(|w| w.3).collect() }
}

/// What a random scene's [`Scene`] borrows: everyone in the forecast relevant, with their
/// boxes, and via-points along the band's line.
pub(super) struct Fixture {
    pub p: TebParams,
    pub field: DistanceField,
    pub forecast: Forecast,
    pub relevant: Vec<usize>,
    pub boxes: Vec<ForecastBox>,
    pub via: Vec<Vec2>,
}

impl Fixture {
    /// For an `n`-pose band.
    pub fn new(p: TebParams, field: DistanceField, forecast: Forecast, n: usize) -> Self {
        let relevant = (0..forecast.agents.len()).collect();
        let boxes = forecast.as_slice().iter().map(ForecastBox::of).collect();
        let via = (0..n).map(|i| Vec2::new(0.4 * i as f64, 0.1)).collect();
        Self { p, field, forecast, relevant, boxes, via }
    }

    /// The scene at t = 5 s for a robot of radius 0.3 m.
    pub fn scene(&self, start_velocity: (f64, f64), holonomic: bool) -> Scene<'_> {
        Scene {
            p: &self.p,
            field: &self.field,
            forecast: &self.forecast,
            now_s: 5.0,
            relevant: &self.relevant,
            boxes: &self.boxes,
            radius_m: 0.3,
            start_velocity,
            via: &self.via,
            holonomic,
        }
    }
}
