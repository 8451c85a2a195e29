//! The Jacobian `∂F/∂y` for implicit solvers: the system's own when it has one
//! ([`OdeSystem::has_jacobian`]), else forward differences of [`OdeSystem::rhs`].
//!
//! Either way the result is checked for finiteness here, so a NaN entry is reported as the
//! entry it is ([`RhsError::NonFiniteJacobian`]) instead of surfacing later as a singular
//! iteration matrix.

use super::state::StepCounts;
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

/// Unit roundoff as RADAU5 takes it (the difference quotients' increments derive from it).
const UROUND: f64 = 1e-16;

/// Scratch for the difference quotients, allocated once per run size.
#[derive(Default)]
pub(crate) struct JacobianEvaluator {
    y_perturbed: Vec<f64>,
    f_perturbed: Vec<f64>,
}

impl JacobianEvaluator {
    pub(crate) fn resize(&mut self, n: usize) {
        for buffer in [&mut self.y_perturbed, &mut self.f_perturbed] {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
    }

    /// Write `∂F/∂y` at `(t, y)` into `jac` (row-major `n × n`), given `f0 = F(t, y)`.
    /// Counts one Jacobian evaluation, and the `n` right-hand sides of the difference
    /// quotients when the system has no Jacobian.
    pub(crate) fn evaluate(
        &mut self,
        system: &mut dyn OdeSystem,
        (t, y, f0): (f64, &[f64], &[f64]),
        jac: &mut [f64],
        counts: &mut StepCounts,
    ) -> Result<(), SolveError> {
        let n = y.len();
        debug_assert_eq!(jac.len(), n * n);
        counts.n_jacobian_evals += 1;
        if system.has_jacobian() {
            system
                .jacobian(t, y, jac)
                .map_err(|error| SolveError::Rhs {
                    error,
                    state: y.to_vec(),
                })?;
        } else {
            self.differences(system, (t, y, f0), jac, counts)?;
        }
        match jac.iter().position(|value| !value.is_finite()) {
            Some(position) => Err(SolveError::Rhs {
                error: RhsError::NonFiniteJacobian {
                    time: t,
                    row: position / n,
                    column: position % n,
                    value: jac[position],
                },
                state: y.to_vec(),
            }),
            None => Ok(()),
        }
    }

    /// Forward differences, one column per evaluation, with RADAU5's increment
    /// `√(u · max(1e-5, |y_j|))`: about half the digits of `y_j`, the usual optimum between
    /// truncation and cancellation for a first-order quotient.
    fn differences(
        &mut self,
        system: &mut dyn OdeSystem,
        (t, y, f0): (f64, &[f64], &[f64]),
        jac: &mut [f64],
        counts: &mut StepCounts,
    ) -> Result<(), SolveError> {
        let n = y.len();
        self.y_perturbed.copy_from_slice(y);
        for col in 0..n {
            let original = y[col];
            let perturbed = original + (UROUND * original.abs().max(1e-5)).sqrt();
            // The increment actually represented, so rounding of `y_j + δ` does not bias the
            // quotient.
            let delta = perturbed - original;
            self.y_perturbed[col] = perturbed;
            counts.n_rhs_evals += 1;
            system
                .rhs(t, &self.y_perturbed, &mut self.f_perturbed)
                .map_err(|error| SolveError::Rhs {
                    error,
                    state: self.y_perturbed.clone(),
                })?;
            for row in 0..n {
                jac[row * n + col] = (self.f_perturbed[row] - f0[row]) / delta;
            }
            self.y_perturbed[col] = original;
        }
        Ok(())
    }
}
