//! Dense LU factorisation with partial pivoting (faer) in storage allocated once, for the
//! iteration matrices of implicit solvers: factored once per Jacobian or step-size change,
//! then solved against several right-hand sides per step.
//!
//! faer's in-place routines work on a caller's matrix, permutation and scratch ("mem stack");
//! this type owns all three so that refactoring and solving never allocate. Real (`f64`) and
//! complex ([`faer::c64`]) matrices share the code: Radau IIA needs one of each.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::traits::ComplexField;
use faer::{Mat, MatMut, Par, c64};

/// A factorisation found an exactly zero (or non-finite) pivot: the matrix is singular to
/// working precision, or holds NaN.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SingularMatrix {
    /// The column of `U` whose diagonal entry failed.
    pub column: usize,
}

/// Entry types the factorisation supports, with the pivot test of each.
pub trait LuEntry: ComplexField + Copy {
    /// A usable pivot: non-zero and finite (a NaN anywhere in the matrix ends up on the
    /// diagonal of `U`, so this also catches non-finite input).
    fn is_usable_pivot(&self) -> bool;
}

impl LuEntry for f64 {
    fn is_usable_pivot(&self) -> bool {
        *self != 0.0 && self.is_finite()
    }
}

impl LuEntry for c64 {
    fn is_usable_pivot(&self) -> bool {
        (self.re != 0.0 || self.im != 0.0) && self.re.is_finite() && self.im.is_finite()
    }
}

/// An `n × n` matrix, its LU factors after [`Lu::factor`], and the scratch both need.
///
/// Sequential (`Par::Seq`): the matrices of mechanical models are small, and Monte-Carlo
/// runs already use every core, one solver per worker.
pub struct Lu<T: LuEntry> {
    n: usize,
    /// The matrix to factor, then `L` (strictly below the diagonal, unit diagonal implied)
    /// and `U` (on and above it) in place.
    matrix: Mat<T>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    scratch: MemBuffer,
    is_factored: bool,
}

impl<T: LuEntry> Lu<T> {
    /// Storage for `n × n` matrices; the only allocation of this type.
    pub fn new(n: usize) -> Self {
        let par = Par::Seq;
        let requirement = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, T>(n, n, par, Default::default()),
            solve::solve_in_place_scratch::<usize, T>(n, 1, par),
        ]);
        Lu {
            n,
            matrix: Mat::zeros(n, n),
            perm: vec![0; n],
            perm_inv: vec![0; n],
            scratch: MemBuffer::new(requirement),
            is_factored: false,
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// The matrix to fill before [`Lu::factor`] (column-major, `(row, column)` indexing).
    /// Writing to it invalidates the factors.
    pub fn matrix_mut(&mut self) -> MatMut<'_, T> {
        self.is_factored = false;
        self.matrix.as_mut()
    }

    /// Factor the matrix in place. On failure the factors are unusable until the matrix is
    /// filled and factored again.
    pub fn factor(&mut self) -> Result<(), SingularMatrix> {
        let stack = MemStack::new(&mut self.scratch);
        let _ = factor::lu_in_place(
            self.matrix.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            stack,
            Default::default(),
        );
        if let Some(column) = (0..self.n).find(|&k| !self.matrix[(k, k)].is_usable_pivot()) {
            return Err(SingularMatrix { column });
        }
        self.is_factored = true;
        Ok(())
    }

    /// Whether the last [`Lu::factor`] succeeded and the matrix has not been touched since.
    pub fn is_factored(&self) -> bool {
        self.is_factored
    }

    /// Overwrite `rhs` (length `n`) with the solution of `A x = rhs`. Only meaningful after a
    /// successful [`Lu::factor`].
    pub fn solve_in_place(&mut self, rhs: &mut [T]) {
        debug_assert!(self.is_factored, "solve before a successful factorisation");
        debug_assert_eq!(rhs.len(), self.n);
        let n = self.n;
        let stack = MemStack::new(&mut self.scratch);
        // `lu_in_place` wrote `perm` and `perm_inv` as inverse permutations of 0..n; the
        // O(n) check of `new_checked` is negligible next to the O(n²) solve.
        let perm = faer::perm::PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let lu = self.matrix.as_ref();
        solve::solve_in_place(
            lu,
            lu,
            perm,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            stack,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic entries in [-1, 1) (a linear congruential generator).
    fn values(seed: u64, count: usize) -> Vec<f64> {
        let mut state = seed;
        (0..count)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                ((state >> 11) as f64) / ((1_u64 << 53) as f64) * 2.0 - 1.0
            })
            .collect()
    }

    #[test]
    fn real_solves_match_nalgebra_also_after_refactoring() {
        for n in [1, 2, 5, 17, 40] {
            let mut lu = Lu::<f64>::new(n);
            for seed in [1, 2] {
                let entries = values(seed * 100 + n as u64, n * n);
                let rhs = values(seed * 1000 + n as u64, n);
                let mut matrix = lu.matrix_mut();
                for row in 0..n {
                    for col in 0..n {
                        matrix[(row, col)] = entries[row * n + col];
                    }
                    // Diagonally dominant: well conditioned, so both solvers agree closely.
                    matrix[(row, row)] += n as f64;
                }
                lu.factor().expect("nonsingular");
                let mut solution = rhs.clone();
                lu.solve_in_place(&mut solution);
                let mut dense = nalgebra::DMatrix::from_row_slice(n, n, &entries);
                for k in 0..n {
                    dense[(k, k)] += n as f64;
                }
                let reference = dense
                    .lu()
                    .solve(&nalgebra::DVector::from_column_slice(&rhs))
                    .expect("nonsingular");
                for k in 0..n {
                    assert!((solution[k] - reference[k]).abs() <= 1e-13, "n = {n}, {k}");
                }
            }
        }
    }

    #[test]
    fn complex_solves_leave_a_residual_at_rounding_level() {
        let n = 9;
        let mut lu = Lu::<c64>::new(n);
        let re = values(7, n * n);
        let im = values(8, n * n);
        let entry = |row: usize, col: usize| {
            let shift = if row == col { 3.0 } else { 0.0 };
            c64::new(re[row * n + col] + shift, im[row * n + col] - shift)
        };
        let mut matrix = lu.matrix_mut();
        for row in 0..n {
            for col in 0..n {
                matrix[(row, col)] = entry(row, col);
            }
        }
        lu.factor().expect("nonsingular");
        let rhs: Vec<c64> = values(9, n)
            .iter()
            .zip(values(10, n))
            .map(|(&a, b)| c64::new(a, b))
            .collect();
        let mut solution = rhs.clone();
        lu.solve_in_place(&mut solution);
        for (row, b) in rhs.iter().enumerate() {
            let mut residual = -b;
            for (col, x) in solution.iter().enumerate() {
                residual += entry(row, col) * x;
            }
            assert!(residual.norm() <= 1e-13, "row {row}: {residual}");
        }
    }

    #[test]
    fn singular_and_nan_matrices_are_refused() {
        let mut lu = Lu::<f64>::new(3);
        // The second row is twice the first: elimination cancels it exactly (powers of two),
        // so the last pivot is an exact zero.
        let rows = [[1.0, 2.0, 4.0], [2.0, 4.0, 8.0], [1.0, 1.0, 1.0]];
        let mut matrix = lu.matrix_mut();
        for (row, entries) in rows.iter().enumerate() {
            for (col, value) in entries.iter().enumerate() {
                matrix[(row, col)] = *value;
            }
        }
        assert_eq!(lu.factor(), Err(SingularMatrix { column: 2 }));
        assert!(!lu.is_factored());
        let mut matrix = lu.matrix_mut();
        for row in 0..3 {
            for col in 0..3 {
                matrix[(row, col)] = if row == col { 1.0 } else { 0.0 };
            }
        }
        matrix[(1, 0)] = f64::NAN;
        assert!(lu.factor().is_err());
        assert!(!lu.is_factored());
        let mut zero = Lu::<f64>::new(2);
        assert_eq!(zero.factor(), Err(SingularMatrix { column: 0 }));
    }
}
