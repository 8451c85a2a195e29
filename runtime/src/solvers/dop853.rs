//! DOP853: the explicit Dormand–Prince 8(5,3) Runge–Kutta method, for non-stiff problems at
//! tight tolerances, where its 8th order needs far fewer steps than [`super::Dopri5`].
//!
//! Twelve stages per attempt plus one evaluation at the accepted point, which becomes the next
//! step's first stage (so a rejected attempt costs 11 evaluations, an accepted one 12). The
//! 8th-order solution is propagated; the error estimate combines the embedded 5th- and
//! 3rd-order solutions as `err5² / sqrt(err5² + 0.01 err3²)` (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.10), which behaves like `O(h^8)` for small `h` but stays reliable for
//! large ones. Output-grid values come from the 7th-order continuous extension, which costs
//! three more evaluations in steps that contain an interior grid time.
//!
//! Step-size control uses the constants of Hairer's `dop853.f`: safety 0.9, the step may
//! shrink to `fac1 = 0.333` and grow to `fac2 = 6` times the previous one, exponent `1/8`, and
//! no PI term (`beta = 0`, Hairer's default for this method). The starting step is Hairer's
//! heuristic with order 8. Coefficients are in [`super::dop853_tableau`]. All buffers live in
//! [`Dop853`] and are sized once per integration; steps do not allocate.

use super::control::{Gains, StepController, keep_finite};
use super::dop853_tableau::{A, B, B3, C, D, E5, N_DENSE_ROWS, N_EXTENDED_STAGES, N_STAGES};
use super::state::{BadStep, StepCounts, StepState};
use super::{Config, Solver};
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

/// Order of the propagated solution, used by the starting-step heuristic.
const SOLUTION_ORDER: u32 = 8;
/// Index of the stage evaluated at the accepted point (the next step's first stage).
const NEW_POINT_STAGE: usize = N_STAGES;

/// Hairer's controller for DOP853, an I-controller: safety 0.9, a step shrinks at most to
/// `fac1 = 0.333` and grows at most by `fac2 = 6`, and the exponent is `1/8 - 0.2 β` with
/// `β = 0` (the combined estimate behaves like `h^8`).
const GAINS: Gains = Gains {
    safety: 0.9,
    exponent: 1.0 / 8.0,
    beta: 0.0,
    max_growth: 6.0,
    min_factor: 0.333,
};
/// Weight of the 3rd-order estimate in the denominator of the combined error.
const THIRD_ORDER_WEIGHT: f64 = 0.01;

/// The DOP853 stepper. Keeps its buffers between integrations, so reusing one value for many
/// runs of the same model allocates nothing after the first.
pub struct Dop853 {
    workspace: Workspace,
    /// The current step; while it has one, `workspace.y` holds its start, `workspace.y_new`
    /// its end and `workspace.stages[12]` the derivative there.
    state: StepState,
    controller: StepController,
    is_dense_ready: bool,
}

impl Default for Dop853 {
    fn default() -> Self {
        Dop853 {
            workspace: Workspace::default(),
            state: StepState::default(),
            controller: StepController::new(GAINS),
            is_dense_ready: false,
        }
    }
}

impl Dop853 {
    /// Nodes `c_i` of all 16 stages (0-based: index 12 is the accepted point, 13..=15 the
    /// dense-output stages). Public so the order conditions can be checked from outside.
    pub const NODES: [f64; 16] = C;
    /// Coupling coefficients `a_ij` of all 16 stages; row 12 holds the weights.
    pub const COUPLING: [[f64; 16]; 16] = A;
    /// Weights `b_i` of the 8th-order solution.
    pub const WEIGHTS: [f64; 12] = B;
    /// `b_i - b̂_i` with `b̂` the embedded 5th-order weights.
    pub const FIFTH_ORDER_ERROR_WEIGHTS: [f64; 12] = E5;
    /// Weights of the embedded 3rd-order solution.
    pub const THIRD_ORDER_WEIGHTS: [f64; 12] = B3;
    /// Stage weights of the dense-output terms `r_5 … r_8` (before the factor `h`), see
    /// [`Dop853::dense_output_weights`].
    pub const DENSE_OUTPUT_TERMS: [[f64; 16]; 4] = D;

    pub fn new() -> Self {
        Dop853::default()
    }

    /// The continuous weights `b_i(θ)` of the dense output, `y(t + θh) = y + h Σ b_i(θ) k_i`
    /// over all 16 stages: the interpolation polynomial of the solver written per stage, so
    /// its order conditions can be checked.
    pub fn dense_output_weights(theta: f64) -> [f64; 16] {
        let mut weights = [0.0; N_EXTENDED_STAGES];
        for (stage_idx, weight) in weights.iter_mut().enumerate() {
            let b = if stage_idx < N_STAGES {
                B[stage_idx]
            } else {
                0.0
            };
            let first = if stage_idx == 0 { 1.0 } else { 0.0 };
            let at_new_point = if stage_idx == NEW_POINT_STAGE {
                1.0
            } else {
                0.0
            };
            let difference = b;
            let euler_defect = first - b;
            let end_defect = difference - at_new_point - euler_defect;
            let terms = [
                difference,
                euler_defect,
                end_defect,
                D[0][stage_idx],
                D[1][stage_idx],
                D[2][stage_idx],
                D[3][stage_idx],
            ];
            *weight = dense_polynomial(theta, 0.0, &terms);
        }
        weights
    }
}

/// `r1 + θ(r2 + (1-θ)(r3 + θ(r4 + (1-θ)(r5 + θ(r6 + (1-θ)(r7 + θ r8))))))`, with `terms` =
/// `r2 … r8`: the nested form of Hairer's `contd8`.
fn dense_polynomial(theta: f64, first: f64, terms: &[f64; 7]) -> f64 {
    let one_minus_theta = 1.0 - theta;
    let [r2, r3, r4, r5, r6, r7, r8] = *terms;
    let correction = r5 + theta * (r6 + one_minus_theta * (r7 + theta * r8));
    first + theta * (r2 + one_minus_theta * (r3 + theta * (r4 + one_minus_theta * correction)))
}

impl Dop853 {
    /// Make the end of the last accepted step the start of the next.
    fn advance(&mut self) {
        if self.state.has_step {
            self.workspace.stages.swap(0, NEW_POINT_STAGE);
            std::mem::swap(&mut self.workspace.y, &mut self.workspace.y_new);
            self.state.has_step = false;
        }
    }

    /// A failed attempt: in fixed-step mode it ends the integration, otherwise the step
    /// shrinks, so a failure inside it is either avoided or pinned down to within rounding of
    /// its time. `t` is the attempt's start.
    fn reject_bad(&mut self, bad: BadStep, t: f64, h: f64) -> Result<f64, SolveError> {
        if self.state.is_fixed() {
            return Err(bad.into_error(t, &self.workspace.y, &self.workspace.y_stage));
        }
        self.state.reject(Some(bad));
        Ok(self.controller.reject_bad(h))
    }
}

impl Solver for Dop853 {
    fn name(&self) -> &'static str {
        "dop853"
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
            let ws = &self.workspace;
            let attempt = self.state.attempt(h, t_limit, (&ws.y, &ws.y_stage))?;
            h = attempt.h;

            let ws = &mut self.workspace;
            let counts = &mut self.state.counts;
            let outcome = match take_step(ws, system, t, h, counts) {
                Err(error) => Err(BadStep::Rhs(error)),
                Ok(()) => {
                    let settings = &self.state.settings;
                    let error_norm = if is_fixed {
                        0.0
                    } else {
                        combined_error_norm(ws, h, &settings.atol, settings.rtol)
                    };
                    if error_norm.is_finite() && ws.y_new.iter().all(|value| value.is_finite()) {
                        Ok(error_norm)
                    } else {
                        Err(BadStep::NonFinite)
                    }
                }
            };
            let error_norm = match outcome {
                Ok(error_norm) => error_norm,
                Err(bad) => {
                    h = self.reject_bad(bad, t, h)?;
                    continue;
                }
            };
            if error_norm > 1.0 {
                self.state.reject(None);
                h = self.controller.reject(h, error_norm);
                continue;
            }

            // The derivative at the accepted point: the next step's first stage and part of
            // the dense output.
            let counts = &mut self.state.counts;
            if let Err(bad) = evaluate_new_point(&mut self.workspace, system, attempt.t_end, counts)
            {
                h = self.reject_bad(bad, t, h)?;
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
        system: &mut dyn OdeSystem,
        t: f64,
        out: &mut [f64],
    ) -> Result<bool, SolveError> {
        if !self.state.has_step || t == self.state.t {
            out.copy_from_slice(self.y());
            return Ok(true);
        }
        let (t_prev, h_step) = (self.state.t_prev, self.state.h_step);
        if !self.is_dense_ready {
            let counts = &mut self.state.counts;
            if let Err(bad) =
                prepare_dense_output(&mut self.workspace, system, t_prev, h_step, counts)
            {
                // The three extra stages failed: the step is withdrawn as if it had been
                // rejected, so the retry is shorter (the controller's memory of the
                // acceptance is overwritten by the rejection, as if it had never happened).
                self.state.withdraw();
                self.state.h = self.reject_bad(bad, t_prev, h_step)?;
                return Ok(false);
            }
            self.is_dense_ready = true;
        }
        let theta = (t - t_prev) / h_step;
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
    /// Stage derivatives: 12 of the method, the accepted point's, 3 for dense output.
    stages: [Vec<f64>; N_EXTENDED_STAGES],
    /// Solution at the start of the current step.
    y: Vec<f64>,
    /// 8th-order solution at the end of the current step.
    y_new: Vec<f64>,
    /// Argument of the stage being evaluated (kept on failure for the report).
    y_stage: Vec<f64>,
    /// `Σ (b_i - b̂_i) k_i` of the 5th-order estimator (without the factor `h`).
    error_fifth: Vec<f64>,
    /// `Σ (b_i - b̃_i) k_i` of the 3rd-order estimator (without the factor `h`).
    error_third: Vec<f64>,
    /// Terms `r2 … r8` of the dense-output polynomial (`r1` is `y`).
    dense: [Vec<f64>; 3 + N_DENSE_ROWS],
}

impl Workspace {
    fn resize(&mut self, n: usize) {
        let buffers = self.stages.iter_mut().chain(self.dense.iter_mut()).chain([
            &mut self.y,
            &mut self.y_new,
            &mut self.y_stage,
            &mut self.error_fifth,
            &mut self.error_third,
        ]);
        for buffer in buffers {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
    }
}

/// `y_stage = y + h Σ_j row[j] k_j` over the stages already evaluated. The sum is formed
/// before adding `y`, so the large cancelling coefficients round against the increment, not
/// against `y`.
fn stage_argument(
    y: &[f64],
    h: f64,
    row: &[f64; N_EXTENDED_STAGES],
    stages: &[Vec<f64>],
    y_stage: &mut [f64],
) {
    y_stage.fill(0.0);
    for (coefficient, stage) in row.iter().zip(stages) {
        if *coefficient == 0.0 {
            continue;
        }
        for (argument, derivative) in y_stage.iter_mut().zip(stage) {
            *argument += coefficient * derivative;
        }
    }
    for (argument, start) in y_stage.iter_mut().zip(y) {
        *argument = start + h * *argument;
    }
}

/// Stages 2..12 from `(t, ws.y)` with `ws.stages[0] = F(t, y)`: fills `ws.stages[1..12]`,
/// `ws.y_new` and both error estimates.
fn take_step(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    counts: &mut StepCounts,
) -> Result<(), RhsError> {
    for stage_idx in 1..N_STAGES {
        let (done, rest) = ws.stages.split_at_mut(stage_idx);
        stage_argument(&ws.y, h, &A[stage_idx], done, &mut ws.y_stage);
        counts.n_rhs_evals += 1;
        // The 12th node is exactly 1.
        let t_stage = if stage_idx == N_STAGES - 1 {
            t + h
        } else {
            t + C[stage_idx] * h
        };
        system.rhs(t_stage, &ws.y_stage, &mut rest[0])?;
    }

    let n = ws.y.len();
    for idx in 0..n {
        let mut increment = 0.0;
        let mut fifth = 0.0;
        let mut third = 0.0;
        for (stage_idx, stage) in ws.stages[..N_STAGES].iter().enumerate() {
            let derivative = stage[idx];
            increment += B[stage_idx] * derivative;
            fifth += E5[stage_idx] * derivative;
            third += B3[stage_idx] * derivative;
        }
        ws.y_new[idx] = ws.y[idx] + h * increment;
        ws.error_fifth[idx] = fifth;
        ws.error_third[idx] = increment - third;
    }
    Ok(())
}

/// Hairer's combined error `|h| err5² / sqrt(n (err5² + 0.01 err3²))`, with `err5²`, `err3²`
/// the sums of squares of the estimates scaled by `atol + rtol max(|y|, |y_new|)`.
fn combined_error_norm(ws: &Workspace, h: f64, atol: &[f64], rtol: f64) -> f64 {
    let n = ws.y.len();
    if n == 0 {
        return 0.0;
    }
    let mut fifth_squared = 0.0;
    let mut third_squared = 0.0;
    for ((((tolerance, start), end), fifth), third) in atol
        .iter()
        .zip(&ws.y)
        .zip(&ws.y_new)
        .zip(&ws.error_fifth)
        .zip(&ws.error_third)
    {
        let scale = tolerance + rtol * start.abs().max(end.abs());
        fifth_squared += (fifth / scale).powi(2);
        third_squared += (third / scale).powi(2);
    }
    let mut denominator = fifth_squared + THIRD_ORDER_WEIGHT * third_squared;
    // Both estimates zero (e.g. y' = 0): the error is zero, not 0/0.
    if denominator <= 0.0 {
        denominator = 1.0;
    }
    h.abs() * fifth_squared / (n as f64 * denominator).sqrt()
}

/// `ws.stages[12] = F(t_new, y_new)`.
fn evaluate_new_point(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    t_new: f64,
    counts: &mut StepCounts,
) -> Result<(), BadStep> {
    counts.n_rhs_evals += 1;
    let derivative = &mut ws.stages[NEW_POINT_STAGE];
    if let Err(error) = system.rhs(t_new, &ws.y_new, derivative) {
        ws.y_stage.copy_from_slice(&ws.y_new);
        return Err(BadStep::Rhs(error));
    }
    // Not part of the error estimate, so a NaN here would otherwise only surface a step later.
    if derivative.iter().all(|value| value.is_finite()) {
        Ok(())
    } else {
        Err(BadStep::NonFinite)
    }
}

/// The three extra stages and the terms `r2 … r8` for the step just accepted (`ws.y` still
/// holds its start, `ws.stages[12]` the derivative at its end).
fn prepare_dense_output(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    t: f64,
    h: f64,
    counts: &mut StepCounts,
) -> Result<(), BadStep> {
    for stage_idx in NEW_POINT_STAGE + 1..N_EXTENDED_STAGES {
        let (done, rest) = ws.stages.split_at_mut(stage_idx);
        stage_argument(&ws.y, h, &A[stage_idx], done, &mut ws.y_stage);
        counts.n_rhs_evals += 1;
        system
            .rhs(t + C[stage_idx] * h, &ws.y_stage, &mut rest[0])
            .map_err(BadStep::Rhs)?;
        if rest[0].iter().any(|value| !value.is_finite()) {
            return Err(BadStep::NonFinite);
        }
    }

    let [r2, r3, r4, corrections @ ..] = &mut ws.dense;
    for idx in 0..ws.y.len() {
        let difference = ws.y_new[idx] - ws.y[idx];
        let euler_defect = h * ws.stages[0][idx] - difference;
        r2[idx] = difference;
        r3[idx] = euler_defect;
        r4[idx] = difference - h * ws.stages[NEW_POINT_STAGE][idx] - euler_defect;
        for (term, weights) in corrections.iter_mut().zip(&D) {
            let mut sum = 0.0;
            for (weight, stage) in weights.iter().zip(&ws.stages) {
                sum += weight * stage[idx];
            }
            term[idx] = h * sum;
        }
    }
    Ok(())
}

/// Evaluate the dense-output polynomial at `theta ∈ (0, 1)` into `out`.
fn interpolate(ws: &Workspace, theta: f64, out: &mut [f64]) {
    let [r2, r3, r4, r5, r6, r7, r8] = &ws.dense;
    for idx in 0..ws.y.len() {
        let terms = [
            r2[idx], r3[idx], r4[idx], r5[idx], r6[idx], r7[idx], r8[idx],
        ];
        out[idx] = dense_polynomial(theta, ws.y[idx], &terms);
    }
}
