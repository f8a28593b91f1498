//! Exact Euclidean distance transform of an [`OccupancyImage`], shared by planners that need
//! clearance to static obstacles (Felzenszwalb & Huttenlocher
//! 2012, separable 1-D lower envelopes of parabolas), into preallocated buffers. The first,
//! column pass of a binary image is the distance to the nearest obstacle in the column, by a
//! sweep down and a sweep up, row after row (contiguous and vectorisable) rather than a lower
//! envelope per column: the same squared distances (whole numbers), and the row pass is the
//! envelope as before, so the field is bit for bit the two-envelope one (by proptest).

use socnav_core::{OccupancyImage, Vec2, MAX_IMAGE_SIDE};

const CELLS: usize = MAX_IMAGE_SIDE * MAX_IMAGE_SIDE;
const FAR: f64 = 1e20;

/// Distance from each cell to the nearest occupied cell of an image, in metres.
pub struct DistanceField {
    width: usize,
    height: usize,
    resolution_m: f64,
    origin: Vec2,
    any_occupied: bool,
    dist_sq_cells: Box<[f64; CELLS]>,
    f: [f64; MAX_IMAGE_SIDE],
    d: [f64; MAX_IMAGE_SIDE],
    v: [usize; MAX_IMAGE_SIDE],
    z: [f64; MAX_IMAGE_SIDE + 1],
}

impl std::fmt::Debug for DistanceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DistanceField").field("width", &self.width).field("height", &self.height).finish()
    }
}

impl Default for DistanceField {
    fn default() -> Self {
        Self {
            width: 0,
            height: 0,
            resolution_m: 0.0,
            origin: Vec2::ZERO,
            any_occupied: false,
            dist_sq_cells: vec![FAR; CELLS].into_boxed_slice().try_into().expect("fixed size"),
            f: [0.0; MAX_IMAGE_SIDE],
            d: [0.0; MAX_IMAGE_SIDE],
            v: [0; MAX_IMAGE_SIDE],
            z: [0.0; MAX_IMAGE_SIDE + 1],
        }
    }
}

impl DistanceField {
    /// Recomputes the field for `image` (cells ≥ `threshold` are obstacles).
    pub fn update(&mut self, image: &OccupancyImage, threshold: u8) {
        self.width = image.width as usize;
        self.height = image.height as usize;
        self.resolution_m = image.resolution_m;
        self.origin = image.origin;
        let (w, h) = (self.width, self.height);
        let data = image.data();
        // An image without obstacles (open space, most of a crowd's ticks) needs no field: every
        // query answers ∞ from `any_occupied` alone, so the cells are left as they are.
        // (The largest cell, not `any`: a reduction without an early exit, which vectorises.)
        self.any_occupied = data.iter().copied().max().is_some_and(|m| m >= threshold);
        if !self.any_occupied || w == 0 || h == 0 {
            return;
        }
        // Columns: cells since the nearest obstacle above, then below (∞ in a column with none).
        let cells = &mut self.dist_sq_cells[..w * h];
        for (x, cell) in cells[..w].iter_mut().enumerate() {
            *cell = if data[x] >= threshold { 0.0 } else { f64::INFINITY };
        }
        for y in 1..h {
            let (above, rest) = cells[(y - 1) * w..].split_at_mut(w);
            for ((cell, &up), &c) in rest[..w].iter_mut().zip(above.iter()).zip(&data[y * w..y * w + w]) {
                *cell = if c >= threshold { 0.0 } else { up + 1.0 };
            }
        }
        for y in (0..h.saturating_sub(1)).rev() {
            let (row, below) = cells[y * w..].split_at_mut(w);
            for (cell, &down) in row.iter_mut().zip(below[..w].iter()) {
                *cell = cell.min(down + 1.0);
            }
        }
        for cell in cells.iter_mut() {
            *cell = if cell.is_finite() { *cell * *cell } else { FAR };
        }
        // Rows: the lower envelope of the columns' parabolas.
        for y in 0..h {
            self.f[..w].copy_from_slice(&self.dist_sq_cells[y * w..y * w + w]);
            edt_1d(&self.f[..w], &mut self.d[..w], &mut self.v, &mut self.z);
            self.dist_sq_cells[y * w..y * w + w].copy_from_slice(&self.d[..w]);
        }
    }

    /// Distance from cell `(ix, iy)`'s centre to the nearest obstacle's boundary, m
    /// (∞ without obstacles; cells outside the image read the nearest edge cell).
    pub fn cell_distance_m(&self, ix: i64, iy: i64) -> f64 {
        if !self.any_occupied || self.width == 0 {
            return f64::INFINITY;
        }
        let ix = ix.clamp(0, self.width as i64 - 1) as usize;
        let iy = iy.clamp(0, self.height as i64 - 1) as usize;
        let centers = self.dist_sq_cells[iy * self.width + ix].sqrt() * self.resolution_m;
        (centers - 0.5 * self.resolution_m).max(0.0)
    }

    /// Distance from world point `p` to the nearest obstacle's boundary, m (∞ when the image
    /// holds no obstacle; points outside the image read the nearest edge cell).
    pub fn distance_m(&self, p: Vec2) -> f64 {
        if !self.any_occupied || self.resolution_m <= 0.0 {
            return f64::INFINITY;
        }
        let ix = ((p.x - self.origin.x) / self.resolution_m).floor() as i64;
        let iy = ((p.y - self.origin.y) / self.resolution_m).floor() as i64;
        self.cell_distance_m(ix, iy)
    }

    /// [`distance_m`](Self::distance_m) interpolated bilinearly between cell centres: continuous
    /// in `p`, so an optimiser differentiating it gets a gradient, not zero inside every cell.
    pub fn interpolated_distance_m(&self, p: Vec2) -> f64 {
        self.interpolated_distance_and_gradient(p).0
    }

    /// [`interpolated_distance_m`](Self::interpolated_distance_m) (the same value, bit for bit)
    /// and its gradient in `p`, 1: the bilinear interpolant's derivative within the cell
    /// square `p` lies in (zero along an axis where the image's edge clamps both corners to one
    /// cell). An optimiser's analytic Jacobian reads it instead of differencing the field.
    pub fn interpolated_distance_and_gradient(&self, p: Vec2) -> (f64, Vec2) {
        if !self.any_occupied || self.resolution_m <= 0.0 {
            return (f64::INFINITY, Vec2::ZERO);
        }
        let gx = (p.x - self.origin.x) / self.resolution_m - 0.5;
        let gy = (p.y - self.origin.y) / self.resolution_m - 0.5;
        let (x0, y0) = (gx.floor(), gy.floor());
        let (fx, fy) = (gx - x0, gy - y0);
        let (ix, iy) = (x0 as i64, y0 as i64);
        let d = |dx: i64, dy: i64| self.cell_distance_m(ix + dx, iy + dy);
        let (d00, d10, d01, d11) = (d(0, 0), d(1, 0), d(0, 1), d(1, 1));
        let value = (1.0 - fy) * ((1.0 - fx) * d00 + fx * d10) + fy * ((1.0 - fx) * d01 + fx * d11);
        let gradient = Vec2::new(
            ((1.0 - fy) * (d10 - d00) + fy * (d11 - d01)) / self.resolution_m,
            ((1.0 - fx) * (d01 - d00) + fx * (d11 - d10)) / self.resolution_m,
        );
        (value, gradient)
    }

    /// True when the image the field was built from held an obstacle.
    pub fn has_obstacles(&self) -> bool {
        self.any_occupied
    }
}

/// 1-D squared distance transform of sampled function `f` into `d`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    // A column without obstacles ([`FAR`]) is below no other column's parabola: its parabola
    // would join the envelope only to be dropped by the next finite one, or lie beyond the row
    // (above a finite one everywhere in it), so the envelope is built from the finite ones
    // alone — the same values, without the work (a few obstacles, a lidar's stray returns,
    // leave most columns empty). A row with none keeps every parabola, as before.
    if f.iter().any(|&x| x < FAR) {
        lower_envelope(f, (0..f.len()).filter(|&q| f[q] < FAR), d, v, z);
    } else {
        lower_envelope(f, 0..f.len(), d, v, z);
    }
}

/// The lower envelope of the parabolas `(x − q)² + f[q]` of the columns `sources` (ascending),
/// sampled at every column into `d`.
fn lower_envelope(
    f: &[f64],
    mut sources: impl Iterator<Item = usize>,
    d: &mut [f64],
    v: &mut [usize],
    z: &mut [f64],
) {
    let Some(first) = sources.next() else { return };
    let mut k = 0usize;
    v[0] = first;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in sources {
        let mut s;
        loop {
            let p = v[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            // z[0] = −∞, so this never steps below the first parabola.
            if s <= z[k] {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q as f64 - p as f64;
        *out = dq * dq + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`edt_1d`] as it was: every column's parabola in the envelope, empty ones too.
    fn edt_1d_every_column(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
        lower_envelope(f, 0..f.len(), d, v, z);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
        /// Leaving the empty columns' parabolas out changes no value, bit for bit: rows of every
        /// length, from one finite value (a lone stray return) to all of them, and none.
        #[test]
        fn empty_columns_left_out_change_nothing(
            n in 1usize..=MAX_IMAGE_SIDE,
            seed in 0u64..u64::MAX,
            density in 0.0f64..1.0,
        ) {
            let mut x = seed | 1;
            let f: Vec<f64> = (0..n)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                    // As the column pass leaves them: squared whole cells, or none in the column.
                    if u < density { ((x % 200) as f64).powi(2) } else { FAR }
                })
                .collect();
            let (mut got, mut want) = (vec![0.0; n], vec![0.0; n]);
            let (mut v, mut z) = (vec![0usize; n], vec![0.0; n + 1]);
            edt_1d(&f, &mut got, &mut v, &mut z);
            edt_1d_every_column(&f, &mut want, &mut v, &mut z);
            let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
            proptest::prop_assert!(same, "{f:?}");
        }
    }

    /// The field as it was computed before the sweeps: a lower envelope per column too (and
    /// every column's parabola in each envelope).
    fn by_envelopes(image: &OccupancyImage, threshold: u8) -> Vec<f64> {
        let (w, h) = (image.width as usize, image.height as usize);
        let mut cells: Vec<f64> =
            image.data().iter().map(|&c| if c >= threshold { 0.0 } else { FAR }).collect();
        let (mut f, mut d) = (vec![0.0; w.max(h)], vec![0.0; w.max(h)]);
        let (mut v, mut z) = (vec![0usize; w.max(h)], vec![0.0; w.max(h) + 1]);
        for x in 0..w {
            for y in 0..h {
                f[y] = cells[y * w + x];
            }
            edt_1d_every_column(&f[..h], &mut d[..h], &mut v, &mut z);
            for y in 0..h {
                cells[y * w + x] = d[y];
            }
        }
        for y in 0..h {
            f[..w].copy_from_slice(&cells[y * w..y * w + w]);
            edt_1d_every_column(&f[..w], &mut d[..w], &mut v, &mut z);
            cells[y * w..y * w + w].copy_from_slice(&d[..w]);
        }
        cells
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// The sweeps give the field the envelopes gave, bit for bit, on images from empty
        /// columns and rows to crowded ones, of every size up to the largest.
        #[test]
        fn the_column_sweeps_give_the_envelopes_field(
            w in 1usize..=MAX_IMAGE_SIDE,
            h in 1usize..=MAX_IMAGE_SIDE,
            seed in 0u64..u64::MAX,
            density in 0.0f64..0.2,
        ) {
            let mut img = OccupancyImage::EMPTY;
            img.reshape(w, h, 0.1, Vec2::ZERO).unwrap();
            let mut x = seed | 1;
            for cell in img.cells[..w * h].iter_mut() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                // Occupied, just under the threshold, or free.
                *cell = if u < density { 200 } else if u < 2.0 * density { 127 } else { 0 };
            }
            let mut df = DistanceField::default();
            df.update(&img, 128);
            proptest::prop_assume!(df.has_obstacles());
            let expected = by_envelopes(&img, 128);
            let same = df.dist_sq_cells[..w * h].iter().zip(&expected).all(|(a, b)| a.to_bits() == b.to_bits());
            proptest::prop_assert!(same, "{w} × {h}");
        }
    }

    #[test]
    fn matches_brute_force() {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(30, 20, 0.1, Vec2::new(-1.5, -1.0)).unwrap();
        let occupied = [(3usize, 4usize), (20, 15), (25, 2), (10, 10), (11, 10)];
        for &(x, y) in &occupied {
            img.cells[y * 30 + x] = 255;
        }
        let mut df = DistanceField::default();
        df.update(&img, 128);
        for y in 0..20 {
            for x in 0..30 {
                let brute = occupied
                    .iter()
                    .map(|&(ox, oy)| ((x as f64 - ox as f64).powi(2) + (y as f64 - oy as f64).powi(2)).sqrt())
                    .fold(f64::INFINITY, f64::min);
                let got = df.dist_sq_cells[y * 30 + x].sqrt();
                assert!((got - brute).abs() < 1e-9, "({x},{y}): {got} vs {brute}");
            }
        }
        let c = img.cell_center(13, 10);
        assert!((df.distance_m(c) - (0.2 - 0.05)).abs() < 1e-9);
    }

    #[test]
    fn interpolation_meets_the_cells_at_their_centres_and_grows_between() {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(20, 20, 0.1, Vec2::ZERO).unwrap();
        img.cells[10 * 20 + 5] = 255;
        let mut df = DistanceField::default();
        df.update(&img, 128);
        let c = img.cell_center(9, 10);
        assert!((df.interpolated_distance_m(c) - df.distance_m(c)).abs() < 1e-12);
        let steps: Vec<f64> =
            (0..20).map(|k| df.interpolated_distance_m(c + Vec2::new(0.01 * k as f64, 0.0))).collect();
        assert!(steps.windows(2).all(|w| w[1] > w[0]), "strictly growing away: {steps:?}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
        /// The gradient is the interpolant's: central differences agree with it inside a cell
        /// square, in the image and beyond its edges (where the clamped cells make it flat).
        #[test]
        fn the_gradient_is_the_interpolants_derivative(
            x in -0.5f64..2.5,
            y in -0.5f64..2.5,
            cells in proptest::collection::vec((0usize..20, 0usize..20), 1..6),
        ) {
            let mut img = OccupancyImage::EMPTY;
            img.reshape(20, 20, 0.1, Vec2::ZERO).unwrap();
            for &(cx, cy) in &cells {
                img.cells[cy * 20 + cx] = 255;
            }
            let mut df = DistanceField::default();
            df.update(&img, 128);
            let p = Vec2::new(x, y);
            let (value, gradient) = df.interpolated_distance_and_gradient(p);
            // Away from the cell squares' edges, where the interpolant has kinks.
            let frac = |v: f64| (v / 0.1 - 0.5).rem_euclid(1.0);
            proptest::prop_assume!([frac(x), frac(y)].iter().all(|f| (0.01..0.99).contains(f)));
            let h = 1e-6;
            let dx = (df.interpolated_distance_m(p + Vec2::new(h, 0.0)) - df.interpolated_distance_m(p - Vec2::new(h, 0.0))) / (2.0 * h);
            let dy = (df.interpolated_distance_m(p + Vec2::new(0.0, h)) - df.interpolated_distance_m(p - Vec2::new(0.0, h))) / (2.0 * h);
            proptest::prop_assert!(value.is_finite());
            proptest::prop_assert!((gradient.x - dx).abs() < 1e-6 && (gradient.y - dy).abs() < 1e-6, "{gradient:?} vs ({dx}, {dy})");
        }
    }

    #[test]
    fn empty_image_is_infinitely_far() {
        let mut df = DistanceField::default();
        df.update(&OccupancyImage::EMPTY, 128);
        assert!(df.distance_m(Vec2::ZERO).is_infinite());
    }
}
