//! Verner's "most efficient" 7(6) pair: ten stages, a 7th-order solution propagated and a
//! 6th-order one embedded for the error estimate, with a 7th-order interpolant. Between
//! DOPRI5 and DOP853: at tolerances around 1e-8 … 1e-11 its ten evaluations per step buy
//! more accuracy than either.
//!
//! Not FSAL: the derivative at the new point is evaluated once the step is accepted (it is
//! the next step's first stage and part of the dense output), so an accepted step costs ten
//! evaluations and a rejected one nine. The dense output needs five more evaluations, taken
//! only in steps that are interpolated (an output row or an event inside). Coefficients in
//! [`super::vern7_tableau`].

use super::control::Gains;
use super::explicit_rk::{Pair, explicit_pair};
use super::vern7_tableau::{A, C, DENSE_DEGREE, E, N_STAGES, P};

/// The pair's tableau.
pub(crate) struct Verner76;

impl Pair for Verner76 {
    const NAME: &'static str = "vern7";
    const ORDER: u32 = 7;
    /// A PI controller for an estimate of order 6: exponent `1/7 - 0.75 β` with DOPRI5's
    /// `β = 0.04`, safety 0.9, steps between a fifth and ten times the previous one.
    const GAINS: Gains = Gains {
        safety: 0.9,
        exponent: 1.0 / 7.0 - 0.75 * 0.04,
        beta: 0.04,
        max_growth: 10.0,
        min_factor: 0.2,
    };
    const N_STAGES: usize = N_STAGES;
    const NODES: &'static [f64] = &C;
    const COUPLING: &'static [&'static [f64]] = &A;
    const WEIGHTS: &'static [f64] = A[N_STAGES];
    const ERROR_WEIGHTS: &'static [f64] = &E;

    fn dense_weights(theta: f64, weights: &mut [f64]) {
        for (weight, polynomial) in weights.iter_mut().zip(&P) {
            let mut value = 0.0;
            for coefficient in polynomial[..DENSE_DEGREE].iter().rev() {
                value = (value + coefficient) * theta;
            }
            *weight = value;
        }
    }
}

explicit_pair!(
    /// The Verner 7(6) stepper (see the module doc). Keeps its buffers between integrations;
    /// steps do not allocate.
    Vern7,
    Verner76
);
