//! Radau IIA of order 5 (3 stages): the implicit, L-stable method for stiff systems, after
//! Hairer & Wanner's RADAU5 (*Solving Ordinary Differential Equations II*, 2nd ed., §IV.8).
//!
//! Per step: the stage equations are solved by a simplified Newton iteration
//! ([`super::radau5_newton`]) whose `3n × 3n` matrix splits into one real and one complex
//! `n × n` matrix ([`super::radau5_matrices`], LU by faer); the local error is estimated with
//! an embedded formula filtered by `(I - γhJ)⁻¹` (stiff components' estimates stay bounded),
//! re-filtered after a rejection or at a start; the next step comes from Gustafsson's
//! predictive controller. Work is saved the way RADAU5 saves it: the Jacobian is kept while
//! Newton converges fast (`θ <=` [`JACOBIAN_REUSE_RATE`]), the factorizations are kept while
//! the step stays within `[1, 1.2]` times the factored one, and Newton starts from the
//! previous step's collocation polynomial, which is also the dense output.
//!
//! Tolerances mean what they mean for the explicit solvers (the error of one step, relative
//! `rtol` and absolute `atol`, per component, with the scale `atol + rtol·max(|y0|, |y1|)` of
//! Dopri5 where RADAU5 uses `|y0|`), but — as RADAU5 does — they are converted to the
//! internal tolerance `rtol' = 0.1 rtol^(2/3)` (`atol` scaled by the same factor
//! `rtol'/rtol`). The embedded estimate is only of order 3, and this conversion calibrates it
//! so that the achieved accuracy follows the requested tolerance much as it does for Dopri5.
//! The dense output, a cubic between the step ends, is accurate to about the internal
//! tolerance: on a stiff problem, where the steps are long, grid values inside a step are
//! less accurate than the step ends.
//!
//! The Jacobian is the system's own ([`OdeSystem::jacobian`]) or forward differences
//! ([`super::jacobian`]). Steps never allocate: every buffer, the LU storage and faer's
//! scratch are sized in [`Solver::reset`].

use super::control::{Gains, StepController, keep_finite, scaled_rms_norm};
use super::jacobian::JacobianEvaluator;
use super::radau5_matrices::IterationMatrices;
use super::radau5_newton::{
    MAX_ITERATIONS, NewtonControl, NewtonOutcome, iterate, starting_values,
};
use super::radau5_tableau::{C1, C1_MINUS_1, C1_MINUS_C2, C2, C2_MINUS_1, DD1, DD2, DD3};
use super::state::{BadStep, StepCounts, StepState};
use super::{Config, Solver};
use crate::error::SolveError;
use crate::system::OdeSystem;

/// Keep the Jacobian for the next step when Newton contracted at least this fast (RADAU5's
/// `THET`): the old `J` is then evidently good enough. RADAU5 defaults to 0.001 for small
/// systems with cheap Jacobians and advises up to 0.1 for costly ones. Ours cost about `n`
/// right-hand sides (differenced, or assembled from a model's derivatives with `n` solves of
/// `M`). On Robertson, HIRES and Van der Pol at rtol 1e-8, 0.01 needed 1.3–2.6 times fewer
/// Jacobians and up to 1.6 times fewer factorizations than 0.001, for 2–8 % more
/// evaluations: the least total work of {0.001, 0.01, 0.03, 0.1} at that Jacobian cost.
pub const JACOBIAN_REUSE_RATE: f64 = 0.01;
/// Keep the step (and so the factorizations) when the controller's proposal is within this
/// range of it (RADAU5's `QUOT1`, `QUOT2`): a refactorization costs more than the gain.
const KEEP_STEP_RANGE: (f64, f64) = (1.0, 1.2);
/// Safety factor of the step-size formula (RADAU5 lowers it when Newton needed many
/// iterations).
const SAFETY: f64 = 0.9;
/// RADAU5's step-size control: exponent 1/4 (the error estimate is of order 3), the step
/// grows at most 8-fold and shrinks at most 5-fold per step, and Gustafsson's predictive
/// controller on top ([`StepController::predictive`]).
const GAINS: Gains = Gains {
    safety: SAFETY,
    exponent: 0.25,
    beta: 0.0,
    max_growth: 8.0,
    min_factor: 0.2,
};
/// Consecutive singular iteration matrices (each followed by halving the step) before giving up.
const MAX_SINGULAR: u32 = 5;
/// Order of the propagated solution, for the starting-step heuristic.
const SOLUTION_ORDER: u32 = 5;

/// Where the Jacobian in the workspace was evaluated, relative to the current step's start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum JacobianAge {
    /// None yet, or it must be recomputed before the next attempt.
    Stale,
    /// At the current step's start.
    Fresh,
    /// At an earlier point, kept because Newton converged fast with it.
    Reused,
}

/// The Radau IIA (order 5) stepper. Like the explicit steppers it keeps its buffers between
/// integrations of the same size, so Monte-Carlo workers allocate only for their first sample.
pub struct Radau5 {
    ws: Workspace,
    matrices: IterationMatrices,
    jacobian: JacobianEvaluator,
    jacobian_age: JacobianAge,
    /// Newton rates up to which the Jacobian is kept ([`JACOBIAN_REUSE_RATE`] by default).
    jacobian_reuse_rate: f64,
    /// The current step; while it has one, `ws.y`/`ws.f0` hold its start and
    /// `ws.y_new`/`ws.f_new` its end.
    state: StepState,
    /// The internal tolerances (see the module doc).
    rtol: f64,
    atol: Vec<f64>,
    newton: NewtonControl,
    controller: StepController,
    n_singular: u32,
    /// `ws.dense` holds the collocation polynomial of a step accepted since the last start.
    has_polynomial: bool,
}

impl Default for Radau5 {
    fn default() -> Self {
        Radau5 {
            ws: Workspace::default(),
            matrices: IterationMatrices::new(0),
            jacobian: JacobianEvaluator::default(),
            jacobian_age: JacobianAge::Stale,
            jacobian_reuse_rate: JACOBIAN_REUSE_RATE,
            state: StepState::default(),
            rtol: 0.0,
            atol: Vec::new(),
            newton: NewtonControl::new(1e-3),
            controller: StepController::new(GAINS),
            n_singular: 0,
            has_polynomial: false,
        }
    }
}

impl Radau5 {
    pub fn new() -> Self {
        Radau5::default()
    }

    /// Keep the Jacobian while Newton contracts at least at `rate` per iteration (RADAU5's
    /// `THET`; default [`JACOBIAN_REUSE_RATE`]). Larger values save Jacobians at the price of
    /// more iterations; a negative rate recomputes the Jacobian after every step.
    pub fn with_jacobian_reuse_rate(mut self, rate: f64) -> Self {
        self.jacobian_reuse_rate = rate;
        self
    }

    /// Make the end of the last accepted step the start of the next.
    fn advance(&mut self) {
        if self.state.has_step {
            let ws = &mut self.ws;
            std::mem::swap(&mut ws.y, &mut ws.y_new);
            std::mem::swap(&mut ws.f0, &mut ws.f_new);
            self.state.has_step = false;
            self.update_scale();
        }
    }

    /// Newton's weights `atol' + rtol' |y|` at the step's start.
    fn update_scale(&mut self) {
        for ((scale, y), atol) in self.ws.scale.iter_mut().zip(&self.ws.y).zip(&self.atol) {
            *scale = atol + self.rtol * y.abs();
        }
    }

    /// After a failed attempt (for `bad`, or by its error test or Newton): the Jacobian is
    /// recomputed unless it is the current point's.
    fn after_failed_attempt(&mut self, bad: Option<BadStep>) {
        self.state.reject(bad);
        self.controller.note_rejected();
        if self.jacobian_age != JacobianAge::Fresh {
            self.jacobian_age = JacobianAge::Stale;
        }
    }

    /// The error for an attempt that failed with fixed steps, which cannot be retried shorter.
    fn fixed_step_error(&self, t: f64, h: f64, outcome: NewtonOutcome) -> SolveError {
        match outcome {
            NewtonOutcome::Rhs(error) => SolveError::Rhs {
                error,
                state: self.ws.stage.clone(),
            },
            NewtonOutcome::NonFinite => SolveError::NonFinite {
                time: t,
                state: self.ws.y.clone(),
            },
            _ => SolveError::NewtonDivergence {
                time: t,
                step: h,
                state: self.ws.y.clone(),
            },
        }
    }
}

impl Solver for Radau5 {
    fn name(&self) -> &'static str {
        "radau5"
    }

    fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError> {
        self.state.reset(config, n)?;
        let settings = &self.state.settings;
        let reference = if settings.rtol > 0.0 {
            settings.rtol
        } else {
            // Absolute tolerances only: calibrate with the tightest of them.
            settings.atol.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let factor = 0.1 * reference.powf(-1.0 / 3.0);
        self.rtol = settings.rtol * factor;
        self.atol.clear();
        self.atol
            .extend(settings.atol.iter().map(|atol| atol * factor));
        self.newton = NewtonControl::new(if self.rtol > 0.0 {
            self.rtol
        } else {
            0.1 * reference.powf(2.0 / 3.0)
        });
        self.ws.resize(n);
        self.jacobian.resize(n);
        if self.matrices.n() != n {
            self.matrices = IterationMatrices::new(n);
        }
        self.matrices.invalidate();
        self.jacobian_age = JacobianAge::Stale;
        self.has_polynomial = false;
        self.controller = StepController::new(GAINS);
        Ok(())
    }

    fn start(&mut self, system: &mut dyn OdeSystem, t: f64, y: &[f64]) -> Result<(), SolveError> {
        let ws = &mut self.ws;
        ws.y.copy_from_slice(y);
        self.has_polynomial = false;
        self.n_singular = 0;
        // The system may have changed (modes): nothing about the old Jacobian carries over.
        self.jacobian_age = JacobianAge::Stale;
        self.matrices.invalidate();
        self.controller = if self.state.settings.is_started {
            StepController::new(GAINS)
        } else {
            StepController::first(GAINS)
        };
        self.state.start(
            system,
            (t, &ws.y, &mut ws.f0),
            SOLUTION_ORDER,
            (&mut ws.stage, &mut ws.f_new),
        )?;
        self.update_scale();
        Ok(())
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
            let attempt = self
                .state
                .attempt(h, t_limit, (&self.ws.y, &self.ws.stage))?;
            h = attempt.h;
            let t_end = attempt.t_end;

            if self.jacobian_age == JacobianAge::Stale {
                let ws = &mut self.ws;
                let counts = &mut self.state.counts;
                self.jacobian
                    .evaluate(system, (t, &ws.y, &ws.f0), &mut ws.jac, counts)?;
                self.jacobian_age = JacobianAge::Fresh;
                self.matrices.invalidate();
            }
            if self.matrices.h() != Some(h) {
                self.state.counts.n_lu_decompositions += 1;
                if self.matrices.factor(&self.ws.jac, h).is_err() {
                    self.n_singular += 1;
                    if self.n_singular >= MAX_SINGULAR || is_fixed {
                        return Err(SolveError::SingularIterationMatrix {
                            time: t,
                            step: h,
                            state: self.ws.y.clone(),
                        });
                    }
                    self.after_failed_attempt(None);
                    h *= 0.5;
                    continue;
                }
                self.n_singular = 0;
            }

            let extrapolate = self.has_polynomial.then(|| h / self.state.h_step);
            starting_values(&mut self.ws, extrapolate);
            let outcome = iterate(
                &mut self.ws,
                &mut self.matrices,
                system,
                (t, t_end, h),
                &mut self.newton,
                !is_fixed,
                &mut self.state.counts,
            );
            let (iterations, theta) = match outcome {
                NewtonOutcome::Converged { iterations, theta } => (iterations, theta),
                failed if is_fixed => return Err(self.fixed_step_error(t, h, failed)),
                NewtonOutcome::TooSlow { factor } => {
                    self.after_failed_attempt(None);
                    h *= factor;
                    continue;
                }
                NewtonOutcome::Diverged => {
                    self.after_failed_attempt(None);
                    h *= 0.5;
                    continue;
                }
                NewtonOutcome::NonFinite => {
                    self.after_failed_attempt(Some(BadStep::NonFinite));
                    h *= 0.5;
                    continue;
                }
                NewtonOutcome::Rhs(error) => {
                    // The failing stage lay beyond the accepted state; a shorter step may
                    // avoid it, and if it never does, the failure is pinned down to within
                    // rounding of its time.
                    self.after_failed_attempt(Some(BadStep::Rhs(error)));
                    h *= 0.5;
                    continue;
                }
            };

            let ws = &mut self.ws;
            for idx in 0..ws.y.len() {
                ws.y_new[idx] = ws.y[idx] + ws.z[2][idx];
            }
            let error_norm = if is_fixed {
                0.0
            } else {
                let is_refined = !self.has_polynomial || self.controller.was_rejected();
                estimate_error(
                    ws,
                    &mut self.matrices,
                    system,
                    (t, h),
                    (&self.atol, self.rtol),
                    is_refined,
                    &mut self.state.counts,
                )
            };
            if !(error_norm.is_finite() && ws.y_new.iter().all(|value| value.is_finite())) {
                if is_fixed {
                    return Err(SolveError::NonFinite {
                        time: t,
                        state: ws.y.clone(),
                    });
                }
                self.after_failed_attempt(Some(BadStep::NonFinite));
                h = self.controller.reject_bad(h);
                continue;
            }

            // RADAU5's step formula: a smaller safety factor the more iterations Newton took.
            let safety = SAFETY.min(
                SAFETY * f64::from(1 + 2 * MAX_ITERATIONS)
                    / f64::from(iterations + 2 * MAX_ITERATIONS),
            );
            let mut quotient = self.controller.quotient(error_norm, safety);

            if error_norm >= 1.0 {
                let is_first_step = self.controller.is_first_step();
                self.after_failed_attempt(None);
                h = if is_first_step { 0.1 * h } else { h / quotient };
                continue;
            }

            // Accepted by the error test; the derivative at the end is the next step's f0.
            self.state.counts.n_rhs_evals += 1;
            if let Err(error) = system.rhs(t_end, &ws.y_new, &mut ws.f_new) {
                if is_fixed {
                    return Err(SolveError::Rhs {
                        error,
                        state: ws.y_new.clone(),
                    });
                }
                ws.stage.copy_from_slice(&ws.y_new);
                self.after_failed_attempt(Some(BadStep::Rhs(error)));
                h *= 0.5;
                continue;
            }
            if !is_fixed {
                quotient = self.controller.predictive(h, error_norm, quotient);
            }
            prepare_dense_output(ws);
            self.has_polynomial = true;

            let is_jacobian_kept = theta <= self.jacobian_reuse_rate;
            self.jacobian_age = if is_jacobian_kept {
                JacobianAge::Reused
            } else {
                JacobianAge::Stale
            };
            let proposal = if is_fixed {
                h
            } else {
                let h_max = self.state.settings.h_max;
                let h_new = self
                    .controller
                    .accept_quotient(h, quotient, error_norm, h_max);
                let ratio = h_new / h;
                let keeps_factors =
                    is_jacobian_kept && ratio >= KEEP_STEP_RANGE.0 && ratio <= KEEP_STEP_RANGE.1;
                if keeps_factors { h } else { h_new }
            };
            self.controller.note_accepted();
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
            &self.ws.y_new
        } else {
            &self.ws.y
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
        if t == state.t_prev {
            out.copy_from_slice(&self.ws.y);
            return Ok(true);
        }
        // s ∈ [-1, 0]: the collocation polynomial is written around the step's end.
        let s = (t - state.t) / state.h_step;
        let [d1, d2, d3] = &self.ws.dense;
        for (idx, value) in out.iter_mut().enumerate() {
            *value = self.ws.y_new[idx]
                + s * (d1[idx] + (s - C2_MINUS_1) * (d2[idx] + (s - C1_MINUS_1) * d3[idx]));
        }
        keep_finite(1.0 + s, (&self.ws.y, &self.ws.y_new), out);
        Ok(true)
    }

    fn counts(&self) -> StepCounts {
        self.state.counts
    }
}

/// The scaled norm of the embedded error estimate `(I - γhJ)⁻¹ (γh f(y0) + Σ e_i z_i)`
/// (RADAU5's ESTRAD), floored at 1e-10. A step whose estimate fails while `is_refined`
/// (after a rejection, or at a start, where a stiff component's first estimate can be far
/// too pessimistic) is judged by a second, filtered again estimate that costs one
/// evaluation: `(I - γhJ)⁻¹` applied at `y0 + err`.
fn estimate_error(
    ws: &mut Workspace,
    matrices: &mut IterationMatrices,
    system: &mut dyn OdeSystem,
    (t, h): (f64, f64),
    (atol, rtol): (&[f64], f64),
    is_refined: bool,
    counts: &mut StepCounts,
) -> f64 {
    let n = ws.y.len();
    let (e1, e2, e3) = (DD1 / h, DD2 / h, DD3 / h);
    for idx in 0..n {
        let combination = e1 * ws.z[0][idx] + e2 * ws.z[1][idx] + e3 * ws.z[2][idx];
        ws.error_rhs[idx] = combination;
        ws.error[idx] = combination + ws.f0[idx];
    }
    matrices.solve_real(&mut ws.error);
    let norm = scaled_rms_norm(&ws.error, &ws.y, &ws.y_new, atol, rtol).max(1e-10);
    if norm < 1.0 || !is_refined || !norm.is_finite() {
        return norm;
    }
    for idx in 0..n {
        ws.stage[idx] = ws.y[idx] + ws.error[idx];
    }
    counts.n_rhs_evals += 1;
    // If the system refuses that point, the first estimate stands (and rejects the step).
    if system.rhs(t, &ws.stage, &mut ws.dz[0]).is_err() {
        return norm;
    }
    for idx in 0..n {
        ws.error[idx] = ws.dz[0][idx] + ws.error_rhs[idx];
    }
    matrices.solve_real(&mut ws.error);
    scaled_rms_norm(&ws.error, &ws.y, &ws.y_new, atol, rtol).max(1e-10)
}

/// The collocation polynomial of the step just accepted, in Newton form around its end
/// (`ws.y_new`, `s = 0`) through the stages at `s = c2 - 1`, `c1 - 1` and the start `s = -1`.
fn prepare_dense_output(ws: &mut Workspace) {
    let [z1, z2, z3] = &ws.z;
    let [d1, d2, d3] = &mut ws.dense;
    for idx in 0..z1.len() {
        d1[idx] = (z2[idx] - z3[idx]) / C2_MINUS_1;
        let first_difference = (z1[idx] - z2[idx]) / C1_MINUS_C2;
        let third = (first_difference - z1[idx] / C1) / C2;
        d2[idx] = (first_difference - d1[idx]) / C1_MINUS_1;
        d3[idx] = d2[idx] - third;
    }
}

/// Every vector a step uses, sized once per run.
#[derive(Default)]
pub(super) struct Workspace {
    /// Solution at the start of the current step, and `F` there.
    pub(super) y: Vec<f64>,
    pub(super) f0: Vec<f64>,
    /// Solution at the end of the current step, and `F` there once accepted.
    pub(super) y_new: Vec<f64>,
    pub(super) f_new: Vec<f64>,
    /// Argument of the evaluation in progress (kept on failure for the report).
    pub(super) stage: Vec<f64>,
    /// Newton's weights `atol' + rtol' |y|`.
    pub(super) scale: Vec<f64>,
    /// Stage increments `z_i = Y_i - y`.
    pub(super) z: [Vec<f64>; 3],
    /// Transformed stage increments `w = T⁻¹ z`.
    pub(super) w: [Vec<f64>; 3],
    /// Stage derivatives, then Newton's corrections of `w`.
    pub(super) dz: [Vec<f64>; 3],
    /// Collocation polynomial coefficients of the last accepted step.
    pub(super) dense: [Vec<f64>; 3],
    /// Error estimate, and the part of its right-hand side that does not depend on `f`.
    pub(super) error: Vec<f64>,
    pub(super) error_rhs: Vec<f64>,
    /// `∂F/∂y`, row-major.
    pub(super) jac: Vec<f64>,
}

impl Workspace {
    fn resize(&mut self, n: usize) {
        let vectors = self
            .z
            .iter_mut()
            .chain(self.w.iter_mut())
            .chain(self.dz.iter_mut())
            .chain(self.dense.iter_mut())
            .chain([
                &mut self.y,
                &mut self.f0,
                &mut self.y_new,
                &mut self.f_new,
                &mut self.stage,
                &mut self.scale,
                &mut self.error,
                &mut self.error_rhs,
            ]);
        for buffer in vectors {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
        self.jac.clear();
        self.jac.resize(n * n, 0.0);
    }
}
