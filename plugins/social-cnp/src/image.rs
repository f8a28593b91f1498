//! The CNP's view of the surroundings: an ego-centred, heading-aligned 3-channel image.
//!
//! Channel 0 holds the static obstacles (from the perception's [`OccupancyImage`]), channel 1
//! the people where they are now, channel 2 where they are forecast to be, each predicted
//! position drawn with an intensity that fades from 1 (now) to 0 (past the horizon), as the
//! paper's figure suggests. Pixels are `resolution_m` wide; the robot sits `behind_m` from the
//! image's rear edge, centred left–right, facing +x. Layout: `[channel][iy][ix]`, `ix` along
//! the heading (rear → front), `iy` to the left (right → left). `socnav demos` renders the
//! training images with this same code.

use socnav_core::{OccupancyImage, Vec2};

/// Channels of a [`SocialImage`].
pub const CHANNELS: usize = 3;

/// The image's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageGeometry {
    /// Pixels per side.
    pub side: usize,
    /// Pixel size, m.
    pub resolution_m: f64,
    /// Distance from the rear edge to the robot, m.
    pub behind_m: f64,
}

impl Default for ImageGeometry {
    fn default() -> Self {
        // 32 × 0.5 m = 16 m: 4 m behind the robot, 12 m ahead, 8 m to each side.
        Self { side: 32, resolution_m: 0.5, behind_m: 4.0 }
    }
}

/// World ↔ ego transform: origin at the robot, +x along its heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoFrame {
    /// The robot's position, world frame.
    pub origin: Vec2,
    /// cos and sin of the heading.
    pub cos_sin: (f64, f64),
}

impl EgoFrame {
    /// The frame at `origin` facing `heading_rad`.
    pub fn new(origin: Vec2, heading_rad: f64) -> Self {
        Self { origin, cos_sin: (heading_rad.cos(), heading_rad.sin()) }
    }

    /// A world point in the ego frame.
    pub fn to_ego(&self, p: Vec2) -> Vec2 {
        let (c, s) = self.cos_sin;
        let d = p - self.origin;
        Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// An ego point in the world frame.
    pub fn to_world(&self, q: Vec2) -> Vec2 {
        let (c, s) = self.cos_sin;
        self.origin + Vec2::new(c * q.x - s * q.y, s * q.x + c * q.y)
    }
}

/// A person to draw: where, how big, and (for forecasts) how far ahead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mark {
    /// World position, m.
    pub position: Vec2,
    /// Radius, m.
    pub radius_m: f64,
    /// Intensity in `[0, 1]`.
    pub intensity: f32,
}

/// Renders into `out` (`CHANNELS · side²` values, overwritten).
pub fn render(
    geometry: &ImageGeometry,
    frame: &EgoFrame,
    static_map: Option<&OccupancyImage>,
    people: impl IntoIterator<Item = Mark>,
    forecasts: impl IntoIterator<Item = Mark>,
    out: &mut [f32],
) {
    let n = geometry.side;
    assert_eq!(out.len(), CHANNELS * n * n, "image buffer has the wrong size");
    out.fill(0.0);
    let res = geometry.resolution_m;
    let half_width = 0.5 * n as f64 * res;
    let centre = |ix: usize, iy: usize| {
        Vec2::new(-geometry.behind_m + (ix as f64 + 0.5) * res, -half_width + (iy as f64 + 0.5) * res)
    };
    if let Some(map) = static_map.filter(|m| m.width > 0 && m.resolution_m > 0.0) {
        for iy in 0..n {
            for ix in 0..n {
                let (cx, cy) = map.cell_of(frame.to_world(centre(ix, iy)));
                if map.get(cx, cy).is_some_and(|v| v > 0) {
                    out[iy * n + ix] = 1.0;
                }
            }
        }
    }
    let mut draw = |channel: usize, mark: Mark| {
        let q = frame.to_ego(mark.position);
        // A pixel is covered when its centre is within the radius plus half a pixel.
        let r = mark.radius_m.max(0.0) + 0.5 * res;
        let to_index = |v: f64, offset: f64| ((v + offset) / res).floor();
        let (x0, x1) = (to_index(q.x - r, geometry.behind_m), to_index(q.x + r, geometry.behind_m));
        let (y0, y1) = (to_index(q.y - r, half_width), to_index(q.y + r, half_width));
        if x1 < 0.0 || y1 < 0.0 || x0 >= n as f64 || y0 >= n as f64 {
            return;
        }
        let plane = &mut out[channel * n * n..(channel + 1) * n * n];
        // Squared lengths against the squared radius: no square root per pixel (a pixel centre
        // within rounding of the circle could go either way; `socnav demos` draws the training
        // images with this same code).
        let r_sq = r * r;
        for iy in (y0.max(0.0) as usize)..=(y1.min(n as f64 - 1.0) as usize) {
            for ix in (x0.max(0.0) as usize)..=(x1.min(n as f64 - 1.0) as usize) {
                if (centre(ix, iy) - q).norm_squared() <= r_sq {
                    let v = &mut plane[iy * n + ix];
                    *v = v.max(mark.intensity);
                }
            }
        }
    };
    for m in people {
        draw(1, m);
    }
    for m in forecasts {
        draw(2, m);
    }
}

/// The fading intensity of a forecast point `t_s` ahead on a horizon of `horizon_s`.
pub fn fade(t_s: f64, horizon_s: f64) -> f32 {
    (1.0 - t_s / (horizon_s + 1e-9)).clamp(0.05, 1.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ego_frame_round_trips() {
        let f = EgoFrame::new(Vec2::new(2.0, -1.0), 0.7);
        let p = Vec2::new(-3.0, 4.5);
        assert!((f.to_world(f.to_ego(p)) - p).norm() < 1e-12);
        // Straight ahead of a robot facing +y is +x in the ego frame.
        let f = EgoFrame::new(Vec2::ZERO, std::f64::consts::FRAC_PI_2);
        assert!((f.to_ego(Vec2::new(0.0, 3.0)) - Vec2::new(3.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn draws_people_ahead_and_fades_forecasts() {
        let g = ImageGeometry::default();
        let f = EgoFrame::new(Vec2::ZERO, 0.0);
        let mut img = vec![0.0; CHANNELS * 32 * 32];
        let person = Mark { position: Vec2::new(2.0, 0.0), radius_m: 0.3, intensity: 1.0 };
        let later = Mark { position: Vec2::new(4.0, 1.0), radius_m: 0.3, intensity: fade(2.4, 4.8) };
        render(&g, &f, None, [person], [later], &mut img);
        // 2 m ahead: ix = (2 + 4)/0.5 = 12, iy = 16 (just left of centre line) or 15.
        let at = |c: usize, ix: usize, iy: usize| img[c * 1024 + iy * 32 + ix];
        assert_eq!(at(1, 12, 16).max(at(1, 11, 15)), 1.0);
        assert!((at(2, 16, 18) - 0.5).abs() < 1e-3, "{}", at(2, 16, 18));
        assert_eq!(img[..1024].iter().sum::<f32>(), 0.0, "no static map, no obstacles");
        // Behind the image: nothing drawn, no panic.
        let gone = Mark { position: Vec2::new(-30.0, 0.0), radius_m: 0.3, intensity: 1.0 };
        render(&g, &f, None, [gone], [], &mut img);
        assert_eq!(img.iter().sum::<f32>(), 0.0);
    }
}
