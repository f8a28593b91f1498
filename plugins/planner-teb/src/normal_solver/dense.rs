//! The normal equations solved by faer's dense Cholesky (`LLᵀ`, in place): how TEB solved the
//! default's system until 2026-12-25, now the reference the banded solve is tested against.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::{factor, solve};
use faer::{Conj, MatMut, Par};

use super::NotPositiveDefinite;

/// Factorises the symmetric matrix whose lower triangle `hess` holds (`nv × nv`, row-major,
/// entry `(i, j)` with `i ≥ j` at `i·nv + j`; the upper triangle is not read), its diagonal
/// mapped by `diagonal` (λ's damping), and solves it for `rhs` in place.
pub fn dense_solve(
    hess: &[f64],
    nv: usize,
    diagonal: impl Fn(f64) -> f64,
    rhs: MatMut<'_, f64>,
) -> Result<(), NotPositiveDefinite> {
    // Column j of the lower triangle is row j of `hess` read down its column.
    let mut matrix = vec![0.0; nv * nv];
    for j in 0..nv {
        let column = &mut matrix[j * nv..(j + 1) * nv];
        column[j] = diagonal(hess[j * nv + j]);
        for i in j + 1..nv {
            column[i] = hess[i * nv + j];
        }
    }
    let req = factor::cholesky_in_place_scratch::<f64>(nv, Par::Seq, Default::default())
        .or(solve::solve_in_place_scratch::<f64>(nv, 1, Par::Seq));
    let mut buffer = MemBuffer::new(req);
    let mut factor_in_place = MatMut::from_column_major_slice_mut(&mut matrix, nv, nv);
    factor::cholesky_in_place(
        factor_in_place.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| NotPositiveDefinite)?;
    solve::solve_in_place_with_conj(
        factor_in_place.as_ref(),
        Conj::No,
        rhs,
        Par::Seq,
        MemStack::new(&mut buffer),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A banded SPD lower triangle, some off-diagonals zero, the rest pseudo-random.
    fn system(nv: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut hess = vec![0.0; nv * nv];
        let mut x = seed as f64 * 0.37 + 0.1;
        let mut next = || {
            x = (x * 7.31 + 0.17).fract();
            x
        };
        for i in 0..nv {
            for j in i.saturating_sub(3)..i {
                hess[i * nv + j] = if next() < 0.3 { 0.0 } else { next() - 0.5 };
            }
            hess[i * nv + i] = 2.0 + next();
        }
        let grad = (0..nv).map(|_| next() - 0.5).collect();
        (hess, grad)
    }

    #[test]
    fn the_step_solves_the_damped_system() {
        for (seed, nv) in [(1, 12), (2, 30), (3, 12), (4, 160)] {
            let (mut hess, grad) = system(nv, seed);
            // Garbage above the diagonal: only the lower triangle may be read.
            for i in 0..nv {
                for j in i + 1..nv {
                    hess[i * nv + j] = f64::NAN;
                }
            }
            for lambda in [1e-2, 0.4] {
                let damped = |d: f64| d + lambda * (d + 1e-6) + 1e-9;
                let mut step: Vec<f64> = grad.iter().map(|g| -g).collect();
                dense_solve(&hess, nv, damped, MatMut::from_column_major_slice_mut(&mut step, nv, 1))
                    .unwrap();
                // The full symmetric matrix times the step gives back −grad.
                let full = Mat::<f64>::from_fn(nv, nv, |i, j| {
                    let (i, j) = if i >= j { (i, j) } else { (j, i) };
                    if i == j {
                        damped(hess[i * nv + i])
                    } else {
                        hess[i * nv + j]
                    }
                });
                for i in 0..nv {
                    let row: f64 = (0..nv).map(|j| full[(i, j)] * step[j]).sum();
                    assert!((row + grad[i]).abs() < 1e-10, "seed {seed}, row {i}: {row} vs {}", -grad[i]);
                }
            }
        }
    }
}
