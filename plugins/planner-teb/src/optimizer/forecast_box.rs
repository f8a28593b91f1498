//! The box a person's forecast stays in, which lets a pedestrian term far from a band segment
//! be known to be zero without reading the forecast (`Scene::eval`'s shortcut).

use socnav_core::{AgentForecast, Vec2};

/// The box a person's forecast stays in: its start and every point (`at` interpolates between
/// them and holds the ends). A band segment whose own box is farther from it than a pedestrian
/// term's reach cannot come that near the person at any time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForecastBox {
    /// The smallest x and y.
    pub lo: Vec2,
    /// The largest x and y.
    pub hi: Vec2,
}

impl ForecastBox {
    /// The box of `agent`'s forecast.
    pub fn of(agent: &AgentForecast) -> Self {
        let mut b = ForecastBox { lo: agent.start, hi: agent.start };
        for q in agent.points() {
            b.lo = Vec2::new(b.lo.x.min(q.position.x), b.lo.y.min(q.position.y));
            b.hi = Vec2::new(b.hi.x.max(q.position.x), b.hi.y.max(q.position.y));
        }
        b
    }

    /// The squared distance between this box and the box of the segment `a`–`b`.
    pub(super) fn distance_sq_to_segment_box(&self, a: Vec2, b: Vec2) -> f64 {
        self.distance_sq_to_box(Vec2::new(a.x.min(b.x), a.y.min(b.y)), Vec2::new(a.x.max(b.x), a.y.max(b.y)))
    }

    /// The squared distance between this box and the box from `lo` to `hi`. Never larger
    /// for a box that holds another, in floating point too (each step is monotone): so a
    /// band's box beyond a term's reach puts every segment's box beyond it.
    pub(super) fn distance_sq_to_box(&self, lo: Vec2, hi: Vec2) -> f64 {
        let dx = (self.lo.x - hi.x).max(lo.x - self.hi.x).max(0.0);
        let dy = (self.lo.y - hi.y).max(lo.y - self.hi.y).max(0.0);
        dx * dx + dy * dy
    }
}
