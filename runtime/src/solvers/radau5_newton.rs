//! The simplified Newton iteration for Radau IIA's stage equations, as in RADAU5
//! (Hairer & Wanner II, §IV.8): the Jacobian is frozen for the whole iteration (and often for
//! several steps), the `3n` equations are solved in `A⁻¹`'s eigenbasis, and the iteration is
//! stopped early — and the step shortened — when its observed contraction rate `θ` says it
//! will not converge within the allowed iterations.
//!
//! Notation: `z_i = Y_i - y0` are the stage increments, `w = T⁻¹ z` the transformed ones.

use super::radau5::Workspace;
use super::radau5_matrices::IterationMatrices;
use super::radau5_tableau::{
    C1, C1_MINUS_1, C2, C2_MINUS_1, T11, T12, T13, T21, T22, T23, T31, TI11, TI12, TI13, TI21,
    TI22, TI23, TI31, TI32, TI33,
};
use super::state::StepCounts;
use crate::error::RhsError;
use crate::system::OdeSystem;

/// RADAU5's unit roundoff: the floor of the iteration's norms.
const UROUND: f64 = 1e-16;
/// At most this many iterations per step (RADAU5's `NIT`).
pub(super) const MAX_ITERATIONS: u32 = 7;
/// A contraction rate at or above this means divergence.
const DIVERGENCE_RATE: f64 = 0.99;

/// What the iteration carries from step to step.
pub(super) struct NewtonControl {
    /// Stop when `η ‖Δw‖ <= tolerance` (RADAU5's `FNEWT`), `η = θ/(1 - θ)`.
    pub(super) tolerance: f64,
    /// `η` of the last iteration (RADAU5's `FACCON`), the convergence estimate for the first
    /// iteration of the next step.
    pub(super) convergence_factor: f64,
}

impl NewtonControl {
    /// The tolerance for the internal relative tolerance `rtol` (RADAU5's default:
    /// `max(10 u / rtol, min(0.03, √rtol))`).
    pub(super) fn new(rtol: f64) -> Self {
        NewtonControl {
            tolerance: (10.0 * UROUND / rtol).max(0.03_f64.min(rtol.sqrt())),
            convergence_factor: 1.0,
        }
    }
}

/// How the iteration ended.
pub(super) enum NewtonOutcome {
    /// `ws.z` holds the stage increments.
    Converged {
        iterations: u32,
        /// The last contraction rate (0 when one iteration sufficed).
        theta: f64,
    },
    /// Converging, but too slowly to finish in time: retry with the step times `factor`.
    TooSlow { factor: f64 },
    /// Diverging, or out of iterations: retry with half the step.
    Diverged,
    /// A norm became NaN or infinite.
    NonFinite,
    /// The system refused a stage (`ws.stage` holds it).
    Rhs(RhsError),
}

/// Starting values: zero, or the previous step's collocation polynomial extrapolated to this
/// step's nodes (`h_ratio` = this step over the previous one), which is usually within the
/// Newton tolerance already for smooth solutions.
pub(super) fn starting_values(ws: &mut Workspace, extrapolate: Option<f64>) {
    let Some(h_ratio) = extrapolate else {
        for buffer in ws.z.iter_mut().chain(ws.w.iter_mut()) {
            buffer.fill(0.0);
        }
        return;
    };
    let (c1q, c2q, c3q) = (C1 * h_ratio, C2 * h_ratio, h_ratio);
    let [d1, d2, d3] = &ws.dense;
    let [z1, z2, z3] = &mut ws.z;
    let [w1, w2, w3] = &mut ws.w;
    let polynomial = |s: f64, idx: usize| {
        s * (d1[idx] + (s - C2_MINUS_1) * (d2[idx] + (s - C1_MINUS_1) * d3[idx]))
    };
    for idx in 0..z1.len() {
        let (a1, a2, a3) = (
            polynomial(c1q, idx),
            polynomial(c2q, idx),
            polynomial(c3q, idx),
        );
        z1[idx] = a1;
        z2[idx] = a2;
        z3[idx] = a3;
        w1[idx] = TI11 * a1 + TI12 * a2 + TI13 * a3;
        w2[idx] = TI21 * a1 + TI22 * a2 + TI23 * a3;
        w3[idx] = TI31 * a1 + TI32 * a2 + TI33 * a3;
    }
}

/// Iterate from the starting values in `ws.z`/`ws.w` for the step `t → t_end = t + h`.
/// `may_shorten`: whether a slow iteration may ask for a shorter step (not with fixed
/// steps, which must iterate to the end).
pub(super) fn iterate(
    ws: &mut Workspace,
    matrices: &mut IterationMatrices,
    system: &mut dyn OdeSystem,
    (t, t_end, h): (f64, f64, f64),
    control: &mut NewtonControl,
    may_shorten: bool,
    counts: &mut StepCounts,
) -> NewtonOutcome {
    let n = ws.y.len();
    let n_terms = (3 * n).max(1) as f64;
    control.convergence_factor = control.convergence_factor.max(UROUND).powf(0.8);
    // One iteration that already converged counts as the fastest contraction.
    let mut theta = 0.0;
    let mut previous_norm = 0.0;
    let mut previous_ratio = 0.0;
    let mut iterations = 0;
    loop {
        if iterations >= MAX_ITERATIONS {
            return NewtonOutcome::Diverged;
        }
        let times = [t + C1 * h, t + C2 * h, t_end];
        for (stage, time) in times.into_iter().enumerate() {
            for idx in 0..n {
                ws.stage[idx] = ws.y[idx] + ws.z[stage][idx];
            }
            counts.n_rhs_evals += 1;
            if let Err(error) = system.rhs(time, &ws.stage, &mut ws.dz[stage]) {
                return NewtonOutcome::Rhs(error);
            }
        }
        counts.n_newton_iterations += 1;
        {
            let [dz1, dz2, dz3] = &mut ws.dz;
            for idx in 0..n {
                let (a1, a2, a3) = (dz1[idx], dz2[idx], dz3[idx]);
                dz1[idx] = TI11 * a1 + TI12 * a2 + TI13 * a3;
                dz2[idx] = TI21 * a1 + TI22 * a2 + TI23 * a3;
                dz3[idx] = TI31 * a1 + TI32 * a2 + TI33 * a3;
            }
        }
        matrices.solve_stages(&mut ws.dz, &ws.w);
        iterations += 1;

        let mut sum = 0.0;
        for (idx, scale) in ws.scale.iter().enumerate() {
            for dz in &ws.dz {
                let ratio = dz[idx] / scale;
                sum += ratio * ratio;
            }
        }
        let norm = (sum / n_terms).sqrt();
        if !norm.is_finite() {
            return NewtonOutcome::NonFinite;
        }
        if iterations > 1 && iterations < MAX_ITERATIONS {
            let ratio = norm / previous_norm;
            theta = if iterations == 2 {
                ratio
            } else {
                (ratio * previous_ratio).sqrt()
            };
            previous_ratio = ratio;
            if theta >= DIVERGENCE_RATE || theta.is_nan() {
                return NewtonOutcome::Diverged;
            }
            control.convergence_factor = theta / (1.0 - theta);
            let remaining = MAX_ITERATIONS - 1 - iterations;
            let predicted = control.convergence_factor * norm * theta.powi(remaining as i32)
                / control.tolerance;
            if predicted >= 1.0 && may_shorten {
                let quotient = predicted.clamp(1e-4, 20.0);
                let factor = 0.8 * quotient.powf(-1.0 / (4.0 + f64::from(remaining)));
                return NewtonOutcome::TooSlow { factor };
            }
        }
        previous_norm = norm.max(UROUND);

        let [w1, w2, w3] = &mut ws.w;
        let [dz1, dz2, dz3] = &ws.dz;
        let [z1, z2, z3] = &mut ws.z;
        for idx in 0..n {
            w1[idx] += dz1[idx];
            w2[idx] += dz2[idx];
            w3[idx] += dz3[idx];
            let (a1, a2, a3) = (w1[idx], w2[idx], w3[idx]);
            z1[idx] = T11 * a1 + T12 * a2 + T13 * a3;
            z2[idx] = T21 * a1 + T22 * a2 + T23 * a3;
            z3[idx] = T31 * a1 + a2;
        }
        if control.convergence_factor * norm <= control.tolerance {
            return NewtonOutcome::Converged { iterations, theta };
        }
    }
}
