//! The CNP paper's synthetic task: a path across a 30 × 30 grid between two bars.
//!
//! A bottom bar stands in column `x0` from the floor up to height `h0`; a top bar hangs in
//! column `x1` from the ceiling down by `h1`; `x0, x1 ∈ [2, 27]`, `|x1 − x0| ≥ 5`, heights
//! 5–25. The path starts at `(0, s)` and ends at `(29, e)`. It is planned by 8-connected A*
//! (Euclidean step cost and heuristic, no corner cutting) around the bars padded by 3 cells in
//! y, smoothed as `y(x)` by a cubic smoothing spline (`s` = number of path points, as
//! `scipy.interpolate.UnivariateSpline(x, y, s=len(path))`), and sampled at `points` evenly
//! spaced `x` from 0 to 29 — the CNP's input is `x`, its output `y`. A sample whose smoothed path enters the padded region is rejected and
//! drawn again. The image holds the obstacles only (1 in bar cells), `[y][x]`.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::smoothing::SmoothingSpline;

/// Grid cells per side.
pub const GRID: usize = 30;
/// Padding of the bars in y, cells.
pub const PAD_CELLS: i64 = 3;

/// One environment: the two bars.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bars {
    /// Column of the bottom bar.
    pub x0: i64,
    /// Height of the bottom bar, cells.
    pub h0: i64,
    /// Column of the top bar.
    pub x1: i64,
    /// Height of the top bar, cells.
    pub h1: i64,
}

/// One demonstration.
#[derive(Clone, Debug)]
pub struct BarsDemo {
    /// The environment.
    pub bars: Bars,
    /// The smoothed path, `points` samples in grid cells (x, y).
    pub path: Vec<[f64; 2]>,
}

impl Bars {
    /// Draws an environment.
    pub fn sample(rng: &mut ChaCha8Rng) -> Self {
        loop {
            let (x0, x1): (i64, i64) = (rng.random_range(2..=27), rng.random_range(2..=27));
            if (x1 - x0).abs() < 5 {
                continue;
            }
            return Self { x0, h0: rng.random_range(5..=25), x1, h1: rng.random_range(5..=25) };
        }
    }

    /// Whether a cell is a bar cell.
    pub fn occupied(&self, x: i64, y: i64) -> bool {
        (x == self.x0 && (0..self.h0).contains(&y))
            || (x == self.x1 && (GRID as i64 - self.h1..GRID as i64).contains(&y))
    }

    /// Whether a cell is a bar cell or within `PAD_CELLS` of one in y.
    pub fn padded(&self, x: i64, y: i64) -> bool {
        (x == self.x0 && (0..self.h0 + PAD_CELLS).contains(&y))
            || (x == self.x1 && (GRID as i64 - self.h1 - PAD_CELLS..GRID as i64).contains(&y))
    }

    /// The obstacle image, `GRID²` values `[y][x]`.
    pub fn image(&self, out: &mut [f32]) {
        for y in 0..GRID {
            for x in 0..GRID {
                out[y * GRID + x] = if self.occupied(x as i64, y as i64) { 1.0 } else { 0.0 };
            }
        }
    }

    /// Whether a continuous point (cell units, cell centres at integers) lies in the padded region
    /// or off the grid.
    pub fn point_blocked(&self, p: [f64; 2]) -> bool {
        let (x, y) = (p[0].round() as i64, p[1].round() as i64);
        !(0..GRID as i64).contains(&x) || !(0..GRID as i64).contains(&y) || self.padded(x, y)
    }
}

#[derive(Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    g: f64,
    cell: usize,
}

impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f, then larger g (deeper) first, then cell index: deterministic.
        other.f.total_cmp(&self.f).then(self.g.total_cmp(&other.g)).then(other.cell.cmp(&self.cell))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// 8-connected A* from `start` to `goal` (cells) around the padded bars; `None` if walled off.
pub fn astar(bars: &Bars, start: (i64, i64), goal: (i64, i64)) -> Option<Vec<(i64, i64)>> {
    let n = GRID as i64;
    let index = |x: i64, y: i64| (y * n + x) as usize;
    let free = |x: i64, y: i64| (0..n).contains(&x) && (0..n).contains(&y) && !bars.padded(x, y);
    if !free(start.0, start.1) || !free(goal.0, goal.1) {
        return None;
    }
    let h = |x: i64, y: i64| (((x - goal.0).pow(2) + (y - goal.1).pow(2)) as f64).sqrt();
    let mut g_best = vec![f64::INFINITY; GRID * GRID];
    let mut parent = vec![usize::MAX; GRID * GRID];
    let mut heap = BinaryHeap::new();
    g_best[index(start.0, start.1)] = 0.0;
    heap.push(Open { f: h(start.0, start.1), g: 0.0, cell: index(start.0, start.1) });
    while let Some(Open { g, cell, .. }) = heap.pop() {
        if g > g_best[cell] {
            continue;
        }
        let (x, y) = ((cell % GRID) as i64, (cell / GRID) as i64);
        if (x, y) == goal {
            let mut path = vec![(x, y)];
            let mut c = cell;
            while parent[c] != usize::MAX {
                c = parent[c];
                path.push(((c % GRID) as i64, (c / GRID) as i64));
            }
            path.reverse();
            return Some(path);
        }
        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
            let (nx, ny) = (x + dx, y + dy);
            if !free(nx, ny) || (dx != 0 && dy != 0 && (!free(x + dx, y) || !free(x, y + dy))) {
                continue;
            }
            let step = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
            let ng = g + step;
            let ni = index(nx, ny);
            if ng < g_best[ni] {
                g_best[ni] = ng;
                parent[ni] = cell;
                heap.push(Open { f: ng + h(nx, ny), g: ng, cell: ni });
            }
        }
    }
    None
}

/// Smooths an A* path as `y(x)` (a cubic smoothing spline with `s` = the number of path
/// points; vertical steps repeat an `x`) and samples it at `points` evenly spaced `x` from the
/// first to the last column.
pub fn smooth(path: &[(i64, i64)], points: usize) -> Vec<[f64; 2]> {
    let xs: Vec<f64> = path.iter().map(|p| p.0 as f64).collect();
    let ys: Vec<f64> = path.iter().map(|p| p.1 as f64).collect();
    let fit = SmoothingSpline::fit(&xs, &ys, path.len() as f64);
    let (first, last) = (xs[0], xs[xs.len() - 1]);
    (0..points)
        .map(|k| {
            let x = first + (last - first) * k as f64 / (points - 1) as f64;
            [x, fit.eval(x)]
        })
        .collect()
}

/// Draws demonstrations until one passes the padded-region check; also returns how many were
/// rejected on the way.
pub fn sample_demo(rng: &mut ChaCha8Rng, points: usize) -> (BarsDemo, usize) {
    let mut rejected = 0;
    loop {
        let bars = Bars::sample(rng);
        let (s, e) = (rng.random_range(0..GRID as i64), rng.random_range(0..GRID as i64));
        let Some(cells) = astar(&bars, (0, s), (GRID as i64 - 1, e)) else {
            rejected += 1;
            continue;
        };
        if cells.len() < 4 {
            rejected += 1;
            continue;
        }
        let path = smooth(&cells, points);
        if path.iter().any(|p| bars.point_blocked(*p)) {
            rejected += 1;
            continue;
        }
        return (BarsDemo { bars, path }, rejected);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn astar_goes_around_the_padded_bars() {
        let bars = Bars { x0: 8, h0: 20, x1: 20, h1: 20 };
        let path = astar(&bars, (0, 5), (29, 25)).unwrap();
        assert_eq!(path[0], (0, 5));
        assert_eq!(*path.last().unwrap(), (29, 25));
        assert!(path.iter().all(|&(x, y)| !bars.padded(x, y)));
        // Over the bottom bar (padded to y = 22) and under the top one (padded down to y = 7).
        assert!(path.iter().any(|&(x, y)| x == 8 && y >= 23));
        assert!(path.iter().any(|&(x, y)| x == 20 && y <= 6));
        for w in path.windows(2) {
            assert!((w[1].0 - w[0].0).abs() <= 1 && (w[1].1 - w[0].1).abs() <= 1);
        }
    }

    #[test]
    fn demos_are_deterministic_and_clear_of_the_padding() {
        let mut a = ChaCha8Rng::seed_from_u64(5);
        let mut b = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..20 {
            let (da, _) = sample_demo(&mut a, 200);
            let (db, _) = sample_demo(&mut b, 200);
            assert_eq!(da.bars, db.bars);
            assert_eq!(da.path, db.path);
            assert_eq!(da.path.len(), 200);
            assert!(da.path.iter().all(|p| !da.bars.point_blocked(*p)));
            assert!((da.bars.x1 - da.bars.x0).abs() >= 5);
            // x runs evenly from column 0 to column 29.
            assert_eq!(da.path[0][0], 0.0);
            assert_eq!(da.path[199][0], 29.0);
        }
    }
}
