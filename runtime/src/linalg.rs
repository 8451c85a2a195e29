//! In-place dense Cholesky factorisation and solve for small symmetric positive definite
//! matrices (mass matrices, n up to about 50); [`lu`] holds the LU factorisations of the
//! implicit solvers' iteration matrices.
//!
//! Hand-written instead of nalgebra because it runs inside every right-hand-side evaluation:
//! it works on the caller's row-major buffer, never allocates, and reports *which* pivot failed
//! so the error can name the coordinate.

pub mod lu;
pub mod spectrum;
#[cfg(test)]
mod tests;

/// A pivot counts as positive only above this fraction of its original diagonal entry.
///
/// Measuring against the row's own diagonal makes the test invariant under rescaling a
/// coordinate (metres vs millimetres, kg vs t), which a threshold relative to the largest
/// diagonal entry would not be. Rounding in `M_jj - Σ L_jk²` is a few hundred ulps of `M_jj`
/// for n ≈ 50, so anything below `256 ε · M_jj` is indistinguishable from zero.
pub const RELATIVE_PIVOT_THRESHOLD: f64 = 256.0 * f64::EPSILON;

/// A failed pivot of [`cholesky_in_place`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    pub pivot_index: usize,
    pub pivot: f64,
    pub threshold: f64,
}

/// Overwrite the lower triangle of the row-major `n × n` matrix `matrix` with `L` such that
/// `L Lᵀ = matrix`, except that the diagonal holds `1 / L_jj`: the factorization computes
/// those reciprocals anyway, and storing them lets the solves multiply instead of divide.
///
/// Only the lower triangle (`j <= i`) is read, so the matrix is taken to be symmetric; the
/// strict upper triangle is left untouched. Fails when a pivot is NaN or not above
/// [`RELATIVE_PIVOT_THRESHOLD`] times its diagonal entry.
pub fn cholesky_in_place(matrix: &mut [f64], n: usize) -> Result<(), NotPositiveDefinite> {
    debug_assert_eq!(matrix.len(), n * n);
    for col_idx in 0..n {
        let diagonal = matrix[col_idx * n + col_idx];
        let mut pivot = diagonal;
        for k in 0..col_idx {
            let l_jk = matrix[col_idx * n + k];
            pivot -= l_jk * l_jk;
        }
        let threshold = RELATIVE_PIVOT_THRESHOLD * diagonal.abs();
        // `>` is false for NaN, so a NaN anywhere in the row fails here too.
        let is_acceptable = pivot > threshold && pivot.is_finite();
        if !is_acceptable {
            return Err(NotPositiveDefinite {
                pivot_index: col_idx,
                pivot,
                threshold,
            });
        }
        let inverse_l_jj = 1.0 / pivot.sqrt();
        matrix[col_idx * n + col_idx] = inverse_l_jj;
        for row_idx in col_idx + 1..n {
            let mut value = matrix[row_idx * n + col_idx];
            for k in 0..col_idx {
                value -= matrix[row_idx * n + k] * matrix[col_idx * n + k];
            }
            matrix[row_idx * n + col_idx] = value * inverse_l_jj;
        }
    }
    Ok(())
}

/// Solve `L Lᵀ x = rhs` in place, with `L` the lower triangle left by [`cholesky_in_place`]
/// (reciprocal diagonal included).
pub fn cholesky_solve_in_place(factor: &[f64], n: usize, rhs: &mut [f64]) {
    debug_assert_eq!(factor.len(), n * n);
    debug_assert_eq!(rhs.len(), n);
    // Forward substitution: L z = rhs.
    for row_idx in 0..n {
        let mut value = rhs[row_idx];
        for k in 0..row_idx {
            value -= factor[row_idx * n + k] * rhs[k];
        }
        rhs[row_idx] = value * factor[row_idx * n + row_idx];
    }
    // Back substitution: Lᵀ x = z, reading column `row_idx` of L as row `row_idx` of Lᵀ.
    for row_idx in (0..n).rev() {
        let mut value = rhs[row_idx];
        for k in row_idx + 1..n {
            value -= factor[k * n + row_idx] * rhs[k];
        }
        rhs[row_idx] = value * factor[row_idx * n + row_idx];
    }
}
