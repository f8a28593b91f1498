//! Obstacle-aware routing for the goal planner: when the straight line to the goal crosses a
//! static obstacle of the local image, an 8-connected A* (Euclidean step cost and heuristic)
//! over cells with enough clearance, shortened by line-of-sight string pulling. When the goal
//! lies outside the image, the route ends at the reachable cell nearest to it; the search
//! stops as soon as it reaches a cell as near to the goal as any cell of the image can be
//! (the image's cell nearest to the goal), rather than exhausting every reachable cell, since
//! no later cell could replace it (the same route, by proptest against the exhaustive search:
//! the cells are popped in the same order, and a popped cell's path is final).
//!
//! All buffers are sized once for the largest image, so routing allocates nothing per tick.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::distance_field::DistanceField;
use socnav_core::{OccupancyImage, Vec2, MAX_IMAGE_SIDE};

const CELLS: usize = MAX_IMAGE_SIDE * MAX_IMAGE_SIDE;
const NONE: u32 = u32::MAX;

#[derive(Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    idx: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on f, ties by index for determinism.
        o.f.total_cmp(&self.f).then_with(|| o.idx.cmp(&self.idx))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Reusable A* router over an occupancy image.
pub struct GridRouter {
    field: Box<DistanceField>,
    g: Vec<f64>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    heap: BinaryHeap<Open>,
    cells: Vec<u32>,
    /// Search on until no reachable cell is left even when the goal is outside the image (the
    /// reference the early stop is tested against).
    #[cfg(test)]
    exhaustive: bool,
}

impl std::fmt::Debug for GridRouter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GridRouter").finish_non_exhaustive()
    }
}

impl Default for GridRouter {
    fn default() -> Self {
        Self {
            field: Box::default(),
            g: vec![f64::INFINITY; CELLS],
            parent: vec![NONE; CELLS],
            closed: vec![false; CELLS],
            heap: BinaryHeap::with_capacity(CELLS * 8),
            cells: Vec::with_capacity(CELLS),
            #[cfg(test)]
            exhaustive: false,
        }
    }
}

impl GridRouter {
    /// Distance from `p` to the nearest obstacle of the image the last [`route`](Self::route)
    /// was planned on, m (infinite when it held none).
    pub fn clearance_m(&self, p: Vec2) -> f64 {
        if self.field.has_obstacles() {
            self.field.distance_m(p)
        } else {
            f64::INFINITY
        }
    }

    /// [`Self::route`] with each clearance of `clearances_m` in turn until the route leaves its
    /// start: from inside the inflated zone beside a wall (a door jamb) no neighbour cell has
    /// the first clearance and the search cannot leave its start cell, so it routes again with
    /// the next, smaller one.
    pub fn route_leaving_inflation(
        &mut self,
        image: &OccupancyImage,
        start: Vec2,
        goal: Vec2,
        clearances_m: &[f64],
        out: &mut Vec<Vec2>,
    ) {
        // One distance transform for every clearance tried: the image is the same.
        self.field.update(image, 128);
        for &clearance_m in clearances_m {
            if self.search(image, start, goal, clearance_m, out) {
                return;
            }
        }
    }

    /// Writes the route's waypoints after `start` into `out` (the last is the goal, or the
    /// reachable point nearest to it). `clearance_m` is the least distance to obstacles.
    /// Returns false when the search could not leave the start cell (every neighbour is closer
    /// to an obstacle than `clearance_m`): `out` is then the straight line to the goal.
    pub fn route(
        &mut self,
        image: &OccupancyImage,
        start: Vec2,
        goal: Vec2,
        clearance_m: f64,
        out: &mut Vec<Vec2>,
    ) -> bool {
        self.field.update(image, 128);
        self.search(image, start, goal, clearance_m, out)
    }

    /// [`Self::route`] on the distance field already computed for `image`.
    fn search(
        &mut self,
        image: &OccupancyImage,
        start: Vec2,
        goal: Vec2,
        clearance_m: f64,
        out: &mut Vec<Vec2>,
    ) -> bool {
        out.clear();
        if !self.field.has_obstacles() || self.line_clear(image, start, goal, clearance_m) {
            out.push(goal);
            return true;
        }
        let (w, h) = (image.width as i64, image.height as i64);
        let index = |ix: i64, iy: i64| (iy * w + ix) as usize;
        let (sx, sy) = image.cell_of(start);
        let (sx, sy) = (sx.clamp(0, w - 1), sy.clamp(0, h - 1));
        let n = (w * h) as usize;
        self.g[..n].fill(f64::INFINITY);
        self.parent[..n].fill(NONE);
        self.closed[..n].fill(false);
        self.heap.clear();
        let res = image.resolution_m;
        let start_idx = index(sx, sy);
        self.g[start_idx] = 0.0;
        let heuristic = |ix: i64, iy: i64| image.cell_center(ix, iy).distance(goal);
        self.heap.push(Open { f: heuristic(sx, sy), idx: start_idx as u32 });
        let mut best = (heuristic(sx, sy), start_idx);
        let (gx, gy) = image.cell_of(goal);
        // With the goal outside the image, the search looks for the reachable cell nearest to
        // it. No cell is nearer than the image's cell nearest to the goal (the goal's cell
        // clamped to the image; its neighbours too, against a tie in the last bit), so a cell
        // that near ends the search: the exhaustive search would find no nearer one later.
        let goal_outside = gx < 0 || gy < 0 || gx >= w || gy >= h;
        #[cfg(test)]
        let goal_outside = goal_outside && !self.exhaustive;
        let (cx, cy) = (gx.clamp(0, w - 1), gy.clamp(0, h - 1));
        let nearest_possible = if goal_outside {
            (-1..=1)
                .flat_map(|dx| (-1..=1).map(move |dy| (cx + dx, cy + dy)))
                .filter(|&(nx, ny)| nx >= 0 && ny >= 0 && nx < w && ny < h)
                .map(|(nx, ny)| heuristic(nx, ny))
                .fold(f64::INFINITY, f64::min)
        } else {
            f64::INFINITY
        };
        while let Some(Open { idx, .. }) = self.heap.pop() {
            let idx = idx as usize;
            if self.closed[idx] {
                continue;
            }
            self.closed[idx] = true;
            let (ix, iy) = ((idx as i64) % w, (idx as i64) / w);
            let hh = heuristic(ix, iy);
            if hh < best.0 {
                best = (hh, idx);
            }
            if ix == gx && iy == gy {
                best = (0.0, idx);
                break;
            }
            if goal_outside && best.0 <= nearest_possible {
                break;
            }
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let (nx, ny) = (ix + dx, iy + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let ni = index(nx, ny);
                if self.closed[ni] || self.field.cell_distance_m(nx, ny) < clearance_m {
                    continue;
                }
                let step = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 } * res;
                let g = self.g[idx] + step;
                if g < self.g[ni] {
                    self.g[ni] = g;
                    self.parent[ni] = idx as u32;
                    self.heap.push(Open { f: g + heuristic(nx, ny), idx: ni as u32 });
                }
            }
        }
        // Cells from start to the best reached cell.
        self.cells.clear();
        let mut c = best.1 as u32;
        while c != NONE {
            self.cells.push(c);
            c = self.parent[c as usize];
        }
        self.cells.reverse();
        let center = |c: u32| image.cell_center(c as i64 % w, c as i64 / w);
        // String pulling: keep only the cells where line of sight breaks.
        let mut anchor = start;
        let mut i = 1;
        while i < self.cells.len() {
            let mut j = i;
            while j + 1 < self.cells.len()
                && self.line_clear(image, anchor, center(self.cells[j + 1]), clearance_m)
            {
                j += 1;
            }
            anchor = center(self.cells[j]);
            out.push(anchor);
            i = j + 1;
        }
        let reached_goal =
            best.1 == index(gx.clamp(0, w - 1), gy.clamp(0, h - 1)) && gx >= 0 && gy >= 0 && gx < w && gy < h;
        if reached_goal {
            out.pop();
            out.push(goal);
        }
        let left_start = self.cells.len() > 1;
        if out.is_empty() {
            out.push(goal);
        }
        left_start
    }

    /// The segment keeps `clearance_m` from obstacles inside the image.
    fn line_clear(&self, image: &OccupancyImage, a: Vec2, b: Vec2, clearance_m: f64) -> bool {
        let len = a.distance(b);
        let steps = (len / (image.resolution_m * 0.5)).ceil().max(1.0) as usize;
        (1..=steps).all(|k| {
            let p = a.lerp(b, k as f64 / steps as f64);
            let (ix, iy) = image.cell_of(p);
            let outside = ix < 0 || iy < 0 || ix >= image.width as i64 || iy >= image.height as i64;
            outside || self.field.distance_m(p) >= clearance_m
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall_with_door() -> OccupancyImage {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(100, 100, 0.1, Vec2::new(-5.0, -5.0)).unwrap();
        for iy in 0..100 {
            let y = -5.0 + (iy as f64 + 0.5) * 0.1;
            if y.abs() > 0.7 {
                img.cells[iy * 100 + 50] = 255; // wall at x ≈ 0
            }
        }
        img
    }

    /// Scattered blobs (a lidar's untracked returns) and a wall, from a seed.
    fn cluttered(seed: u64, side: usize) -> OccupancyImage {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(side, side, 0.1, Vec2::new(-0.05 * side as f64, -0.05 * side as f64)).unwrap();
        let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..(next() % 40) {
            let (cx, cy, r) =
                ((next() % side as u64) as i64, (next() % side as u64) as i64, (next() % 4) as i64);
            for iy in (cy - r).max(0)..(cy + r + 1).min(side as i64) {
                for ix in (cx - r).max(0)..(cx + r + 1).min(side as i64) {
                    img.cells[iy as usize * side + ix as usize] = 255;
                }
            }
        }
        if next() % 2 == 0 {
            let wall_x = (next() % side as u64) as usize;
            for iy in 0..side * 2 / 3 {
                img.cells[iy * side + wall_x] = 255;
            }
        }
        img
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
        /// Stopping at a cell as near to an outside goal as the image allows gives the very
        /// route (bit for bit) and the same answer as searching every reachable cell.
        #[test]
        fn the_early_stop_gives_the_exhaustive_searchs_route(
            seed in 0u64..1_000_000,
            side in 20usize..80,
            start in (-0.45f64..0.45, -0.45f64..0.45),
            goal in (-3.0f64..3.0, -3.0f64..3.0),
            clearance in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.1f64..0.5],
        ) {
            let img = cluttered(seed, side);
            let half = 0.05 * side as f64;
            let start = Vec2::new(start.0 * 2.0 * half, start.1 * 2.0 * half);
            // Goals inside and (mostly) outside the image, on every side.
            let goal = Vec2::new(goal.0 * half, goal.1 * half);
            let (mut fast, mut slow) = (GridRouter::default(), GridRouter::default());
            slow.exhaustive = true;
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let left_a = fast.route(&img, start, goal, clearance, &mut a);
            let left_b = slow.route(&img, start, goal, clearance, &mut b);
            proptest::prop_assert_eq!(left_a, left_b);
            let bits = |v: &[Vec2]| v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&a), bits(&b));
        }
    }

    #[test]
    fn free_line_is_direct() {
        let mut r = GridRouter::default();
        let mut out = Vec::new();
        r.route(&wall_with_door(), Vec2::new(-3.0, 0.0), Vec2::new(3.0, 0.0), 0.35, &mut out);
        assert_eq!(out, vec![Vec2::new(3.0, 0.0)]);
    }

    #[test]
    fn routes_through_the_door() {
        let mut r = GridRouter::default();
        let mut out = Vec::new();
        r.route(&wall_with_door(), Vec2::new(-3.0, 2.0), Vec2::new(3.0, 2.0), 0.35, &mut out);
        assert_eq!(*out.last().unwrap(), Vec2::new(3.0, 2.0));
        assert!(out.len() >= 2, "{out:?}");
        // Some waypoint passes the door.
        let crossing = out
            .iter()
            .zip(out.iter().skip(1))
            .any(|(a, b)| a.x <= 0.05 && b.x >= -0.05 && a.y.abs() < 0.8 && b.y.abs() < 0.8);
        let first_near_door = out.iter().any(|p| p.y.abs() < 0.6 && p.x.abs() < 0.5);
        assert!(crossing || first_near_door, "{out:?}");
    }

    #[test]
    fn from_beside_a_door_jamb_the_route_still_leaves_its_start() {
        // 0.15 m from the wall, inside the 0.35 m inflation: with that clearance
        // alone the search cannot leave its start cell; with the next, smaller one it can.
        let (img, from, goal) = (wall_with_door(), Vec2::new(-0.15, 2.0), Vec2::new(3.0, 2.0));
        let mut r = GridRouter::default();
        let mut out = Vec::new();
        assert!(!r.route(&img, from, goal, 0.35, &mut out), "stuck with 0.35 m alone: {out:?}");
        assert_eq!(out, vec![goal], "stuck: the straight line through the wall");
        r.route_leaving_inflation(&img, from, goal, &[0.35, 0.2], &mut out);
        assert!(out.len() >= 2 && *out.last().unwrap() == goal, "{out:?}");
    }
}
