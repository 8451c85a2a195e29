//! Dormand–Prince 5(4): the explicit Runge–Kutta workhorse for non-stiff problems.
//!
//! Seven stages, the last evaluated at the new solution and reused as the next step's first
//! ("first same as last", so six evaluations per step); local extrapolation (the 5th-order
//! solution is propagated, the embedded 4th-order one only estimates the error); PI step-size
//! control ([`super::control`]); and Hairer's 4th-order continuous extension, so output-grid
//! values are interpolated inside steps instead of shortening them.
//!
//! Coefficients: Dormand & Prince, *J. Comput. Appl. Math.* 6 (1980); dense output: Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, §II.6. All buffers live in [`Dopri5`] and are sized once
//! per integration; steps do not allocate.

use super::control::{Gains, StepController, keep_finite, scaled_rms_norm};
use super::state::{BadStep, StepCounts, StepState};
use super::{Config, Solver};
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

// Nodes c_i of the stages (c1 = 0; c7 = 1 is the FSAL stage at the new point).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

// Coupling coefficients a_ij.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Row 7 equals the 5th-order weights b_i (b2 = b7 = 0).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;

// Error weights e_i = b_i - b̂_i (5th minus embedded 4th order).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Dense output weights d_i of Hairer's continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Order of the propagated solution, used by the starting-step heuristic.
const SOLUTION_ORDER: u32 = 5;

/// The PI controller of Hairer's DOPRI5: safety 0.9, steps between a fifth and ten times the
/// previous one, `beta = 0.04`, and the exponent `1/(q+1) - 0.75 β` for the error estimate of
/// order `q = 4` (the embedded solution).
const GAINS: Gains = Gains {
    safety: 0.9,
    exponent: 1.0 / 5.0 - 0.75 * 0.04,
    beta: 0.04,
    max_growth: 10.0,
    min_factor: 0.2,
};

/// The Dormand–Prince 5(4) stepper. Keeps its buffers between integrations, so reusing one
/// value for many runs of the same model (Monte Carlo) allocates nothing after the first.
pub struct Dopri5 {
    workspace: Workspace,
    /// The current step; while it has one, `workspace.y` holds its start and
    /// `workspace.y_new` its end.
    state: StepState,
    controller: StepController,
    is_dense_ready: bool,
}

impl Default for Dopri5 {
    fn default() -> Self {
        Dopri5 {
            workspace: Workspace::default(),
            state: StepState::default(),
            controller: StepController::new(GAINS),
            is_dense_ready: false,
        }
    }
}

impl Dopri5 {
    pub fn new() -> Self {
        Dopri5::default()
    }

    /// Make the end of the last accepted step the start of the next.
    fn advance(&mut self) {
        if self.state.has_step {
            // First same as last: k7 at the new point is the next step's k1.
            self.workspace.stages.swap(0, 6);
            std::mem::swap(&mut self.workspace.y, &mut self.workspace.y_new);
            self.state.has_step = false;
        }
    }
}

impl Solver for Dopri5 {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError> {
        self.state.reset(config, n)?;
        self.workspace.resize(n);
        Ok(())
    }

    fn start(&mut self, system: &mut dyn OdeSystem, t: f64, y: &[f64]) -> Result<(), SolveError> {
        let ws = &mut self.workspace;
        ws.y.copy_from_slice(y);
        self.is_dense_ready = false;
        self.controller = StepController::new(GAINS);
        let [f0, f_trial, ..] = &mut ws.stages;
        self.state.start(
            system,
            (t, &ws.y, f0),
            SOLUTION_ORDER,
            (&mut ws.y_stage, f_trial),
        )
    }

    fn step(&mut self, system: &mut dyn OdeSystem, t_limit: f64) -> Result<(), SolveError> {
        debug_assert!(
            t_limit > self.state.t,
            "step to {t_limit} from {}",
            self.state.t
        );
        self.advance();
        let t = self.state.t;
        let is_fixed = self.state.is_fixed();
        let mut h = self.state.h;
        loop {
            let ws = &mut self.workspace;
            let attempt = self.state.attempt(h, t_limit, (&ws.y, &ws.y_stage))?;
            h = attempt.h;

            if let Err(error) = take_step(ws, system, t, h, &mut self.state.counts) {
                if is_fixed {
                    return Err(SolveError::Rhs {
                        error,
                        state: ws.y_stage.clone(),
                    });
                }
                // The failing stage lay beyond the accepted state; a shorter step may avoid it,
                // and if it never does, the failure is pinned down to within rounding of its
                // time.
                self.state.reject(Some(BadStep::Rhs(error)));
                h = self.controller.reject_bad(h);
                continue;
            }

            let error_norm = if is_fixed {
                0.0
            } else {
                scaled_rms_norm(
                    &ws.error_estimate,
                    &ws.y,
                    &ws.y_new,
                    &self.state.settings.atol,
                    self.state.settings.rtol,
                )
            };
            let is_finite =
                error_norm.is_finite() && ws.y_new.iter().all(|value| value.is_finite());
            if !is_finite {
                if is_fixed {
                    return Err(SolveError::NonFinite {
                        time: t,
                        state: ws.y.clone(),
                    });
                }
                self.state.reject(Some(BadStep::NonFinite));
                h = self.controller.reject_bad(h);
                continue;
            }
            if error_norm > 1.0 {
                self.state.reject(None);
                h = self.controller.reject(h, error_norm);
                continue;
            }

            self.is_dense_ready = false;
            let proposal = if is_fixed {
                h
            } else {
                self.controller
                    .accept(h, error_norm, self.state.settings.h_max)
            };
            self.state.accept(&attempt, proposal);
            return Ok(());
        }
    }

    fn t_prev(&self) -> f64 {
        self.state.t_prev
    }

    fn t(&self) -> f64 {
        self.state.t
    }

    fn y(&self) -> &[f64] {
        if self.state.has_step {
            &self.workspace.y_new
        } else {
            &self.workspace.y
        }
    }

    fn interpolate(
        &mut self,
        _system: &mut dyn OdeSystem,
        t: f64,
        out: &mut [f64],
    ) -> Result<bool, SolveError> {
        let state = &self.state;
        if !state.has_step || t == state.t {
            out.copy_from_slice(self.y());
            return Ok(true);
        }
        if !self.is_dense_ready {
            prepare_dense_output(&mut self.workspace, state.h_step);
            self.is_dense_ready = true;
        }
        let theta = (t - state.t_prev) / state.h_step;
        interpolate(&self.workspace, theta, out);
        keep_finite(theta, (&self.workspace.y, &self.workspace.y_new), out);
        Ok(true)
    }

    fn counts(&self) -> StepCounts {
        self.state.counts
    }
}

#[derive(Default)]
struct Workspace {
    /// Stage derivatives k1..k7.
    stages: [Vec<f64>; 7],
    /// Solution at the start of the current step.
    y: Vec<f64>,
    /// 5th-order solution at the end of the current step.
    y_new: Vec<f64>,
    /// Argument of the stage being evaluated (kept on failure for the report).
    y_stage: Vec<f64>,
    /// `h Σ e_i k_i`, the local error estimate.
    error_estimate: Vec<f64>,
    /// Coefficients 2..5 of the dense-output polynomial (the 1st is `y`).
    dense: [Vec<f64>; 4],
}

impl Workspace {
    fn resize(&mut self, n: usize) {
        let buffers = self.stages.iter_mut().chain(self.dense.iter_mut()).chain([
            &mut self.y,
            &mut self.y_new,
            &mut self.y_stage,
            &mut self.error_estimate,
        ]);
        for buffer in buffers {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
    }
}

/// Stages 2..7 from `(t, ws.y)` with `ws.stages[0] = F(t, y)`: fills `ws.y_new`, `ws.stages`
/// and `ws.error_estimate`.
fn take_step(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    counts: &mut StepCounts,
) -> Result<(), RhsError> {
    let n = ws.y.len();
    let [k1, k2, k3, k4, k5, k6, k7] = &mut ws.stages;
    let y = &ws.y;
    let y_stage = &mut ws.y_stage;

    for idx in 0..n {
        y_stage[idx] = y[idx] + h * A21 * k1[idx];
    }
    counts.n_rhs_evals += 1;
    system.rhs(t + C2 * h, y_stage, k2)?;

    for idx in 0..n {
        y_stage[idx] = y[idx] + h * (A31 * k1[idx] + A32 * k2[idx]);
    }
    counts.n_rhs_evals += 1;
    system.rhs(t + C3 * h, y_stage, k3)?;

    for idx in 0..n {
        y_stage[idx] = y[idx] + h * (A41 * k1[idx] + A42 * k2[idx] + A43 * k3[idx]);
    }
    counts.n_rhs_evals += 1;
    system.rhs(t + C4 * h, y_stage, k4)?;

    for idx in 0..n {
        y_stage[idx] = y[idx] + h * (A51 * k1[idx] + A52 * k2[idx] + A53 * k3[idx] + A54 * k4[idx]);
    }
    counts.n_rhs_evals += 1;
    system.rhs(t + C5 * h, y_stage, k5)?;

    for idx in 0..n {
        y_stage[idx] = y[idx]
            + h * (A61 * k1[idx] + A62 * k2[idx] + A63 * k3[idx] + A64 * k4[idx] + A65 * k5[idx]);
    }
    counts.n_rhs_evals += 1;
    system.rhs(t + h, y_stage, k6)?;

    let y_new = &mut ws.y_new;
    for idx in 0..n {
        y_new[idx] =
            y[idx] + h * (B1 * k1[idx] + B3 * k3[idx] + B4 * k4[idx] + B5 * k5[idx] + B6 * k6[idx]);
    }
    counts.n_rhs_evals += 1;
    if let Err(error) = system.rhs(t + h, y_new, k7) {
        y_stage.copy_from_slice(y_new);
        return Err(error);
    }

    for idx in 0..n {
        ws.error_estimate[idx] = h
            * (E1 * k1[idx]
                + E3 * k3[idx]
                + E4 * k4[idx]
                + E5 * k5[idx]
                + E6 * k6[idx]
                + E7 * k7[idx]);
    }
    Ok(())
}

/// Coefficients of `y(t + θh) = y + θ(r2 + (1-θ)(r3 + θ(r4 + (1-θ) r5)))` for the step just
/// accepted (`ws.y` still holds its start, `ws.stages[6]` the derivative at its end).
fn prepare_dense_output(ws: &mut Workspace, h: f64) {
    let [k1, _, k3, k4, k5, k6, k7] = &ws.stages;
    let [r2, r3, r4, r5] = &mut ws.dense;
    for idx in 0..ws.y.len() {
        let difference = ws.y_new[idx] - ws.y[idx];
        let euler_defect = h * k1[idx] - difference;
        r2[idx] = difference;
        r3[idx] = euler_defect;
        r4[idx] = difference - h * k7[idx] - euler_defect;
        r5[idx] = h
            * (D1 * k1[idx]
                + D3 * k3[idx]
                + D4 * k4[idx]
                + D5 * k5[idx]
                + D6 * k6[idx]
                + D7 * k7[idx]);
    }
}

/// Evaluate the dense-output polynomial at `theta ∈ (0, 1)` into `out`.
fn interpolate(ws: &Workspace, theta: f64, out: &mut [f64]) {
    let one_minus_theta = 1.0 - theta;
    let [r2, r3, r4, r5] = &ws.dense;
    for idx in 0..ws.y.len() {
        out[idx] = ws.y[idx]
            + theta
                * (r2[idx]
                    + one_minus_theta * (r3[idx] + theta * (r4[idx] + one_minus_theta * r5[idx])));
    }
}
