//! The iteration matrices of Radau IIA's simplified Newton method and their solves.
//!
//! In the eigenbasis of `A⁻¹` (see [`super::radau5_tableau`]) the `3n × 3n` Newton matrix
//! `I ⊗ I/h·A⁻¹ - I ⊗ J` splits into `E1 = (1/(γh)) I - J` (real) and
//! `E2 = ((α + iβ)/h) I - J` (complex). Both are factored together whenever `J` or `h`
//! changes, which [`super::StepCounts::n_lu_decompositions`] counts as one decomposition.

use super::radau5_tableau::{ALPHA, BETA, U1};
use crate::linalg::lu::{Lu, SingularMatrix};
use faer::c64;

/// `E1` and `E2` for one `(J, h)`, factored, with the complex right-hand side's storage.
pub(super) struct IterationMatrices {
    real: Lu<f64>,
    complex: Lu<c64>,
    complex_rhs: Vec<c64>,
    /// The step the factors are for; `None` when they are not usable.
    h: Option<f64>,
}

impl IterationMatrices {
    pub(super) fn new(n: usize) -> Self {
        IterationMatrices {
            real: Lu::new(n),
            complex: Lu::new(n),
            complex_rhs: vec![c64::new(0.0, 0.0); n],
            h: None,
        }
    }

    pub(super) fn n(&self) -> usize {
        self.real.n()
    }

    /// The step the current factors belong to, if they are usable.
    pub(super) fn h(&self) -> Option<f64> {
        self.h
    }

    /// Forget the factors (the Jacobian changed).
    pub(super) fn invalidate(&mut self) {
        self.h = None;
    }

    /// Form and factor `E1` and `E2` from the row-major Jacobian `jac` for the step `h`.
    pub(super) fn factor(&mut self, jac: &[f64], h: f64) -> Result<(), SingularMatrix> {
        let n = self.n();
        self.h = None;
        let fac1 = U1 / h;
        let shift = c64::new(ALPHA / h, BETA / h);
        let mut real = self.real.matrix_mut();
        for row in 0..n {
            for col in 0..n {
                real[(row, col)] = -jac[row * n + col];
            }
            real[(row, row)] += fac1;
        }
        self.real.factor()?;
        let mut complex = self.complex.matrix_mut();
        for row in 0..n {
            for col in 0..n {
                complex[(row, col)] = c64::new(-jac[row * n + col], 0.0);
            }
            complex[(row, row)] += shift;
        }
        self.complex.factor()?;
        self.h = Some(h);
        Ok(())
    }

    /// One Newton correction in transformed variables (RADAU5's SLVRAD): on entry `dz` holds
    /// `T⁻¹` applied to the stage derivatives, `w` the current transformed stage values; on
    /// exit `dz` holds the increments of `w`.
    pub(super) fn solve_stages(&mut self, dz: &mut [Vec<f64>; 3], w: &[Vec<f64>; 3]) {
        let Some(h) = self.h else {
            debug_assert!(false, "solve without factors");
            return;
        };
        let fac1 = U1 / h;
        let (alpha, beta) = (ALPHA / h, BETA / h);
        let [dz1, dz2, dz3] = dz;
        let [w1, w2, w3] = w;
        for idx in 0..dz1.len() {
            dz1[idx] -= fac1 * w1[idx];
            self.complex_rhs[idx] = c64::new(
                dz2[idx] - alpha * w2[idx] + beta * w3[idx],
                dz3[idx] - alpha * w3[idx] - beta * w2[idx],
            );
        }
        self.real.solve_in_place(dz1);
        self.complex.solve_in_place(&mut self.complex_rhs);
        for (idx, value) in self.complex_rhs.iter().enumerate() {
            dz2[idx] = value.re;
            dz3[idx] = value.im;
        }
    }

    /// Solve `E1 x = v` in place (the error estimate's filter `(I - γhJ)⁻¹`, up to the
    /// factor `γh`).
    pub(super) fn solve_real(&mut self, v: &mut [f64]) {
        debug_assert!(self.h.is_some(), "solve without factors");
        self.real.solve_in_place(v);
    }
}
