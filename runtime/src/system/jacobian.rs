//! The Jacobian of a mechanical model's first-order form `y' = [q̇, M⁻¹ f, g]`, from the
//! model's exact derivatives ([`Model::eval_jacobian`]).
//!
//! With `q̈ = M(y)⁻¹ f(y)`, differentiating `M q̈ = f` gives
//! `M ∂q̈/∂y = ∂f/∂y − (∂M/∂y) q̈`, where only the coordinates move `M`:
//! `C_ik = Σ_j ∂M_ij/∂q_k q̈_j` for coordinate columns `k`, 0 for the others. So
//!
//! ```text
//!   rows of q̇:      [0, I, 0]
//!   rows of q̈:      M⁻¹ (∂f/∂y − C)
//!   rows of states: ∂g/∂y
//! ```
//!
//! The Cholesky factor of `M` serves both `q̈` and the `n_y` column solves.

use super::check_finite;
use crate::error::RhsError;
use crate::linalg::{NotPositiveDefinite, cholesky_in_place, cholesky_solve_in_place};
use crate::model::{Dims, Model};

/// Buffers for [`MechanicalJacobian::assemble`], allocated once with the system.
pub(super) struct MechanicalJacobian {
    /// `[M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q]` as the model writes it; `M` is factored in place.
    derivatives: Vec<f64>,
    /// `q̈`, then one column of the `q̈` rows at a time.
    accelerations: Vec<f64>,
    column: Vec<f64>,
}

/// Why [`MechanicalJacobian::assemble`] failed: an error to report as is, or a mass matrix
/// the caller analyses (it owns the evaluation for the message).
pub(super) enum JacobianFailure {
    Rhs(RhsError),
    SingularMass(NotPositiveDefinite),
}

impl MechanicalJacobian {
    pub(super) fn new(dims: Dims) -> Self {
        MechanicalJacobian {
            derivatives: vec![0.0; dims.n_jacobian()],
            accelerations: vec![0.0; dims.n_coords],
            column: vec![0.0; dims.n_coords],
        }
    }

    /// Write `∂F/∂y` at `(t, y)` (row-major `n_y × n_y`) into `jac`.
    pub(super) fn assemble(
        &mut self,
        model: &dyn Model,
        (t, y, params): (f64, &[f64], &[f64]),
        jac: &mut [f64],
    ) -> Result<(), JacobianFailure> {
        let dims = model.dims();
        let (n, n_states, n_y) = (dims.n_coords, dims.n_states, dims.n_y());
        debug_assert_eq!(jac.len(), n_y * n_y);
        model.eval_jacobian(t, y, params, &mut self.derivatives);
        let (mass, rest) = self.derivatives.split_at_mut(n * n);
        let (forces, rest) = rest.split_at_mut(n);
        let (rates, rest) = rest.split_at_mut(n_states);
        let (force_derivatives, rest) = rest.split_at_mut(n * n_y);
        let (rate_derivatives, mass_derivatives) = rest.split_at_mut(n_states * n_y);

        // As in `rhs`: a NaN is blamed on the equation that made it.
        check_finite(t, forces, n).map_err(JacobianFailure::Rhs)?;
        check_finite(t, rates, 2 * n).map_err(JacobianFailure::Rhs)?;
        cholesky_in_place(mass, n).map_err(JacobianFailure::SingularMass)?;
        self.accelerations.copy_from_slice(forces);
        cholesky_solve_in_place(mass, n, &mut self.accelerations);

        jac.fill(0.0);
        for row in 0..n {
            jac[row * n_y + n + row] = 1.0;
        }
        for col in 0..n_y {
            for row in 0..n {
                let mut value = force_derivatives[row * n_y + col];
                if col < n {
                    for (j, acceleration) in self.accelerations.iter().enumerate() {
                        value -= mass_derivatives[(row * n + j) * n + col] * acceleration;
                    }
                }
                self.column[row] = value;
            }
            cholesky_solve_in_place(mass, n, &mut self.column);
            for (row, value) in self.column.iter().enumerate() {
                jac[(n + row) * n_y + col] = *value;
            }
        }
        for state in 0..n_states {
            let source = &rate_derivatives[state * n_y..(state + 1) * n_y];
            jac[(2 * n + state) * n_y..(2 * n + state + 1) * n_y].copy_from_slice(source);
        }

        match jac.iter().position(|value| !value.is_finite()) {
            Some(position) => Err(JacobianFailure::Rhs(RhsError::NonFiniteJacobian {
                time: t,
                row: position / n_y,
                column: position % n_y,
                value: jac[position],
            })),
            None => Ok(()),
        }
    }
}
