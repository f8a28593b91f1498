//! A band's cost, Σ r² over its terms, and what an evaluation of the band computes once for
//! all its terms: who is far from it ([`Scene::far_people`]) and each pose's heading's sine
//! and cosine ([`Scene::headings`]).

use socnav_core::geometry::beyond_reach;
use socnav_core::Vec2;

use super::{Scene, Term, TermList};
use crate::band::Band;

/// What a band's evaluation computes once for all its terms.
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    /// The people far from the band ([`Scene::far_people`]), by forecast index.
    pub(super) far: Vec<bool>,
    /// Each pose's heading's `(sin, cos)` ([`Scene::headings`]).
    pub(super) headings: Vec<(f64, f64)>,
}

impl Scene<'_> {
    /// Each pose's heading's `(sin, cos)` into `out`, as [`Self::eval`] takes them (none for
    /// a holonomic base, whose terms read no heading).
    pub(super) fn headings(&self, b: &Band, out: &mut Vec<(f64, f64)>) {
        out.clear();
        if !self.holonomic {
            out.extend(b.poses.iter().map(|q| q.theta_rad.sin_cos()));
        }
    }

    /// Marks in `far` (by forecast index) each person whose forecast box lies beyond their
    /// terms' reach from the box of the whole band `b`: every one of their pedestrian terms
    /// is then zero by [`Self::eval`]'s own shortcut (a segment's box lies within the band's,
    /// so it is no nearer), and need not be evaluated.
    pub(super) fn far_people(&self, b: &Band, far: &mut Vec<bool>) {
        far.clear();
        far.resize(self.forecast.agents.len(), false);
        let Some(first) = b.poses.first() else { return };
        let (mut lo, mut hi) = (first.position, first.position);
        for q in &b.poses {
            lo = Vec2::new(lo.x.min(q.position.x), lo.y.min(q.position.y));
            hi = Vec2::new(hi.x.max(q.position.x), hi.y.max(q.position.y));
        }
        for &j in self.relevant {
            let reach = self.p.dynamic_obstacle_dist + self.radius_m + self.forecast.agents[j].radius_m;
            far[j] = self.boxes.get(j).is_some_and(|bx| beyond_reach(bx.distance_sq_to_box(lo, hi), reach));
        }
    }

    /// Σ r² over every term.
    pub fn cost(&self, b: &Band) -> f64 {
        let mut list = TermList::default();
        self.terms(b, &mut list);
        self.cost_of(&list.terms, b, &mut Scratch::default())
    }

    /// Σ r² over `terms` (built for `b`'s size).
    pub(super) fn cost_of(
        &self,
        terms: &[(Term, std::ops::Range<usize>)],
        b: &Band,
        scratch: &mut Scratch,
    ) -> f64 {
        self.cost_below(terms, b, f64::INFINITY, scratch).unwrap_or(f64::INFINITY)
    }

    /// [`Self::cost_of`] if it is below `bound`, else `None` — as soon as the sum so far
    /// reaches `bound`: a sum of squares never shrinks as terms are added, rounded or not,
    /// so the rest cannot bring it back under. (A sum that is not a number is returned.)
    pub(super) fn cost_below(
        &self,
        terms: &[(Term, std::ops::Range<usize>)],
        b: &Band,
        bound: f64,
        scratch: &mut Scratch,
    ) -> Option<f64> {
        let Scratch { far, headings } = scratch;
        self.far_people(b, far);
        self.headings(b, headings);
        let trig = |i: usize| headings[i];
        let mut r = [0.0; 2];
        let mut sum = 0.0;
        for (t, _) in terms {
            if is_far(t, far) {
                continue; // its residual is zero: adding it would change nothing
            }
            let m = self.eval_with(t, b, trig, &mut r);
            sum += r[..m].iter().map(|x| x * x).sum::<f64>();
            if sum >= bound {
                return None;
            }
        }
        Some(sum)
    }
}

/// Whether `t` is a pedestrian term of a person [`Scene::far_people`] marked far.
pub(super) fn is_far(t: &Term, far: &[bool]) -> bool {
    matches!(*t, Term::Pedestrian(_, j, _) if far.get(j).copied().unwrap_or(false))
}
