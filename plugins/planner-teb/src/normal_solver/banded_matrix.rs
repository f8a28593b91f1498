//! [`BandedMatrix`]: the normal equations' symmetric matrix stored as its band in the order
//! that makes it banded, accumulated term by term ([`Accumulate`]) without a dense `nv × nv`
//! array to clear each iteration.

/// Where a term's products go: `add(i, j, s)` adds `s` to the symmetric matrix's entries
/// `(i, j)` and `(j, i)` (once, for `i == j`), by variable.
pub trait Accumulate {
    /// Starts an `nv × nv` matrix of zeros.
    fn reset(&mut self, nv: usize);
    /// Adds `s` at `(i, j)` and `(j, i)`.
    fn add(&mut self, i: usize, j: usize, s: f64);
}

/// A symmetric matrix whose nonzeros lie within [`BandedMatrix::MAX_WIDTH`] places of the
/// diagonal in a fixed order of its variables (`position[v]`), its lower triangle stored row
/// by row in that order: row `r` holds entry `(r, r − d)` at `r·(MAX_WIDTH + 1) + MAX_WIDTH − d`.
#[derive(Clone, Debug, Default)]
pub struct BandedMatrix {
    nv: usize,
    position: Vec<usize>,
    var_at: Vec<usize>,
    rows: Vec<f64>,
}

impl BandedMatrix {
    /// The widest band a TEB term makes: an acceleration term by the cumulative times reads
    /// three poses and three times, 11 places apart ([`crate::variables::band_position`]).
    pub const MAX_WIDTH: usize = 11;
    const STRIDE: usize = Self::MAX_WIDTH + 1;

    /// Takes the order: variable `v` at place `position(v)` (a permutation of `0..nv`).
    pub fn set_order(&mut self, nv: usize, position: impl Fn(usize) -> usize) {
        self.position.clear();
        self.position.extend((0..nv).map(position));
        self.var_at.clear();
        self.var_at.resize(nv, 0);
        for (v, &p) in self.position.iter().enumerate() {
            self.var_at[p] = v;
        }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.nv
    }

    /// The variable at place `p`.
    pub fn var_at(&self, p: usize) -> usize {
        self.var_at[p]
    }

    /// Entry `(i, j)` by variable (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (pi, pj) = (self.position[i], self.position[j]);
        let (r, c) = (pi.max(pj), pi.min(pj));
        if r - c > Self::MAX_WIDTH {
            return 0.0;
        }
        self.rows[r * Self::STRIDE + Self::MAX_WIDTH - (r - c)]
    }

    /// Variable `v`'s place in the order.
    pub fn place_of(&self, v: usize) -> usize {
        self.position[v]
    }

    /// Row `r` (by place) from `w` places left of the diagonal to the diagonal:
    /// `[(r, r − w), …, (r, r)]`, zeros before the first column.
    pub fn row_within(&self, r: usize, w: usize) -> &[f64] {
        let end = (r + 1) * Self::STRIDE;
        &self.rows[end - (w + 1)..end]
    }
}

impl Accumulate for BandedMatrix {
    fn reset(&mut self, nv: usize) {
        debug_assert_eq!(self.position.len(), nv, "set_order first");
        self.nv = nv;
        self.rows.clear();
        self.rows.resize(nv * Self::STRIDE, 0.0);
    }

    /// Panics if `(i, j)` lies outside the band: a term reading variables farther apart than
    /// [`Self::MAX_WIDTH`] places is a bug in the order, not an input.
    fn add(&mut self, i: usize, j: usize, s: f64) {
        let (pi, pj) = (self.position[i], self.position[j]);
        let (r, c) = (pi.max(pj), pi.min(pj));
        assert!(r - c <= Self::MAX_WIDTH, "variables {i} and {j} are {} places apart", r - c);
        self.rows[r * Self::STRIDE + Self::MAX_WIDTH - (r - c)] += s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_read_back_by_variable_in_either_order_and_are_zero_off_the_band() {
        let nv = 30;
        let mut m = BandedMatrix::default();
        // A shuffled order: v at (7v mod 30).
        m.set_order(nv, |v| (7 * v) % nv);
        m.reset(nv);
        let (a, b) = (3, 13); // places 21 and 1: 20 apart, outside the band
        let (c, d) = (4, 8); // places 28 and 26
        m.add(c, d, 1.5);
        m.add(d, c, 0.25);
        m.add(c, c, 2.0);
        assert_eq!(m.get(c, d), 1.75);
        assert_eq!(m.get(d, c), 1.75);
        assert_eq!(m.get(c, c), 2.0);
        assert_eq!(m.get(a, b), 0.0);
        assert_eq!(m.var_at(m.place_of(d)), d);
        assert_eq!(m.row_within(28, 2), [1.75, 0.0, 2.0]);
    }

    #[test]
    #[should_panic(expected = "places apart")]
    fn an_entry_outside_the_band_is_refused() {
        let mut m = BandedMatrix::default();
        m.set_order(30, |v| v);
        m.reset(30);
        m.add(0, 12, 1.0);
    }
}
