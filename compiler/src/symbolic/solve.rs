//! `M q̈ = f` solved in closed form, as expressions: an unrolled `L D Lᵀ` factorization of the
//! symmetric mass matrix followed by the two triangular solves.
//!
//! Generated into the same code as `M` and `f`, the solve costs no call, no loop and no
//! square root, the processor overlaps the divisions with the evaluation of `f`, and entries
//! of `M` that are exactly zero (decoupled coordinates) fold away with everything they would
//! have touched. The expressions reference the entries of `M` and `f` as shared nodes, so the
//! DAG grows by O(n³) small nodes, not by copies of `M`.
//!
//! With `M = L D Lᵀ` (`L` unit lower triangular, `D = diag(d)`):
//!
//! ```text
//!   e_ij = M_ij − Σ_{k<j} L_ik e_jk     (i ≥ j; e_jk = L_jk d_k)
//!   d_j  = e_jj,   L_ij = e_ij / d_j
//!   L z = f,   w = z / d,   Lᵀ q̈ = w
//! ```
//!
//! `d_j` equals the pivot `M_jj − Σ L_jk²` of the Cholesky factorization (`L_chol = L √D`), so
//! the runtime applies the same positive-definiteness test to it.

use crate::symbolic::expr::{Arena, ExprId};

/// The solved accelerations and what the runtime needs to trust them.
pub struct SolvedAccelerations {
    /// `q̈ = M⁻¹ f`.
    pub accelerations: Vec<ExprId>,
    /// The pivots `d_j` of `M = L D Lᵀ`.
    pub pivots: Vec<ExprId>,
    /// The diagonal entries `M_jj`, the scale each pivot is judged against.
    pub diagonal: Vec<ExprId>,
}

/// Build `q̈` for the row-major `n × n` symmetric `mass` (only its lower triangle is read) and
/// the forcing `forcing`, in `arena`.
pub fn solve_accelerations(
    arena: &mut Arena,
    mass: &[ExprId],
    forcing: &[ExprId],
) -> SolvedAccelerations {
    let n = forcing.len();
    debug_assert_eq!(mass.len(), n * n);
    // `lower[i * n + j]` = L_ij and `scaled[i * n + j]` = e_ij = L_ij d_j, for j < i.
    let zero = arena.zero();
    let mut lower = vec![zero; n * n];
    let mut scaled = vec![zero; n * n];
    let mut pivots = Vec::with_capacity(n);
    let mut inverse_pivots = Vec::with_capacity(n);
    for col_idx in 0..n {
        let pivot = reduced_entry(arena, mass, &lower, &scaled, n, col_idx, col_idx);
        let one = arena.one();
        let inverse_pivot = arena.div(one, pivot);
        for row_idx in col_idx + 1..n {
            let e = reduced_entry(arena, mass, &lower, &scaled, n, row_idx, col_idx);
            scaled[row_idx * n + col_idx] = e;
            lower[row_idx * n + col_idx] = arena.mul(e, inverse_pivot);
        }
        pivots.push(pivot);
        inverse_pivots.push(inverse_pivot);
    }
    // Forward substitution L z = f, then w = z / d.
    let mut solution: Vec<ExprId> = Vec::with_capacity(n);
    for row_idx in 0..n {
        let mut value = forcing[row_idx];
        for (k, &z_k) in solution.iter().enumerate() {
            let term = arena.mul(lower[row_idx * n + k], z_k);
            value = arena.sub(value, term);
        }
        solution.push(value);
    }
    for (value, &inverse_pivot) in solution.iter_mut().zip(&inverse_pivots) {
        *value = arena.mul(*value, inverse_pivot);
    }
    // Back substitution Lᵀ q̈ = w.
    for row_idx in (0..n).rev() {
        let mut value = solution[row_idx];
        for k in row_idx + 1..n {
            let term = arena.mul(lower[k * n + row_idx], solution[k]);
            value = arena.sub(value, term);
        }
        solution[row_idx] = value;
    }
    SolvedAccelerations {
        accelerations: solution,
        pivots,
        diagonal: (0..n).map(|j| mass[j * n + j]).collect(),
    }
}

/// `e_ij = M_ij − Σ_{k<j} L_ik e_jk` for `i ≥ j`.
fn reduced_entry(
    arena: &mut Arena,
    mass: &[ExprId],
    lower: &[ExprId],
    scaled: &[ExprId],
    n: usize,
    row_idx: usize,
    col_idx: usize,
) -> ExprId {
    let mut value = mass[row_idx * n + col_idx];
    for k in 0..col_idx {
        let term = arena.mul(lower[row_idx * n + k], scaled[col_idx * n + k]);
        value = arena.sub(value, term);
    }
    value
}
