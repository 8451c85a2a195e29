//! The Jacobian of a mechanical model's first-order form `y' = [q̇, M⁻¹ f, g]`, from the
//! model's exact derivatives ([`Model::eval_jacobian`]).
//!
//! With `q̈ = M(y)⁻¹ f(y)`, differentiating `M q̈ = f` gives
//! `M ∂q̈/∂y = ∂f/∂y − (∂M/∂y) q̈`, where the coordinates move `M`, and the states too when a
//! mass depends on them ([`Dims::mass_depends_on_states`]): `C_ik = Σ_j ∂M_ij/∂y_k q̈_j` for
//! coordinate columns `k` (and state columns then), 0 for the rates. So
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
    /// `[M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q]` (or `∂M/∂(q, x)`) as the model writes it; `M` is
    /// factored in place.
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
        let mass_columns = dims.n_mass_columns();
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
            // The column of ∂M that y_col moves, if any: a coordinate, or a state (past the
            // rates) when M depends on states.
            let mass_column = if col < n {
                Some(col)
            } else {
                (col >= 2 * n)
                    .then(|| col - n)
                    .filter(|&k| k < mass_columns)
            };
            for row in 0..n {
                let mut value = force_derivatives[row * n_y + col];
                if let Some(k) = mass_column {
                    for (j, acceleration) in self.accelerations.iter().enumerate() {
                        value -= mass_derivatives[(row * n + j) * mass_columns + k] * acceleration;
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

#[cfg(test)]
mod tests {
    //! A mass that grows with the motion, written by hand: `y = [q, v, m]`, `M = m`,
    //! `f = F − s q − c v³` (the spring, and the reaction `ṁ v` of mass joining from rest),
    //! `g = c v²`. Without the state column of `∂M`, `∂q̈/∂m = −f / m²` would be missing.

    use super::*;
    use crate::model::Inputs;
    use crate::system::{MechanicalSystem, OdeSystem};

    const FORCE: f64 = 2.0;
    const STIFFNESS: f64 = 3.0;
    const RATE: f64 = 0.4;

    struct GrowingMass;

    impl Model for GrowingMass {
        fn dims(&self) -> Dims {
            Dims {
                n_coords: 1,
                n_states: 1,
                n_params: 0,
                n_outputs: 0,
                mass_depends_on_states: true,
            }
        }
        fn default_inputs(&self) -> Inputs {
            self.inputs(&[])
        }
        fn y_names(&self) -> Vec<String> {
            ["q", "der(q)", "m"].map(String::from).to_vec()
        }
        fn output_names(&self) -> Vec<String> {
            Vec::new()
        }
        fn initial_state(&self, _p: &[f64], y0: &mut [f64]) {
            y0.copy_from_slice(&[0.0, 1.0, 1.0]);
        }
        fn eval_dynamics(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
            let [q, v, m] = [y[0], y[1], y[2]];
            out.copy_from_slice(&[m, FORCE - STIFFNESS * q - RATE * v * v * v, RATE * v * v]);
        }
        fn has_jacobian(&self) -> bool {
            true
        }
        fn eval_jacobian(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
            self.eval_dynamics(t, y, p, &mut out[..3]);
            let v = y[1];
            #[rustfmt::skip]
            let derivatives = [
                // ∂f/∂[q, v, m]
                -STIFFNESS, -3.0 * RATE * v * v, 0.0,
                // ∂g/∂[q, v, m]
                0.0, 2.0 * RATE * v, 0.0,
                // ∂M/∂[q, m]
                0.0, 1.0,
            ];
            out[3..].copy_from_slice(&derivatives);
        }
        fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
    }

    #[test]
    fn the_state_column_carries_the_change_of_the_mass() {
        assert_eq!(GrowingMass.dims().n_jacobian(), 3 + 3 + 3 + 2);
        let mut system = MechanicalSystem::new(&GrowingMass, &GrowingMass.default_inputs())
            .expect("no parameters");
        let y = [0.3, -1.7, 2.5];
        let mut exact = [0.0; 9];
        system
            .jacobian(0.0, &y, &mut exact)
            .expect("finite Jacobian");
        // By hand: q̈ = f / m, so the q̈ row is [−s / m, −3 c v² / m, −f / m²].
        let (q, v, m) = (y[0], y[1], y[2]);
        let f = FORCE - STIFFNESS * q - RATE * v * v * v;
        #[rustfmt::skip]
        let expected = [
            0.0, 1.0, 0.0,
            -STIFFNESS / m, -3.0 * RATE * v * v / m, -f / (m * m),
            0.0, 2.0 * RATE * v, 0.0,
        ];
        for (index, (a, b)) in exact.iter().zip(&expected).enumerate() {
            // A few roundings of terms of order one.
            assert!((a - b).abs() <= 1e-14, "entry {index}: {a} vs {b}");
        }
    }
}
