//! Step-size control shared by explicit embedded Runge–Kutta methods: the scaled error norm,
//! the PI ("Lund-stabilised") controller and Hairer's starting-step heuristic.
//!
//! The formulas and constants follow Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.4 (starting step, error norm) and the PI controller of their
//! DOPRI5 code (Gustafsson's stabilisation, §IV.2), so step counts are comparable with that
//! well-studied code.

use super::Stats;
use super::config::{Config, StepSize};
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

/// Safety factor: aim for 90 % of the step the error estimate would allow.
const SAFETY: f64 = 0.9;
/// A step may shrink at most to 1/5 of the previous one …
const MIN_FACTOR: f64 = 0.2;
/// … and grow at most tenfold.
const MAX_FACTOR: f64 = 10.0;
/// Weight of the previous error in the PI controller (Hairer's `beta`; 0.04 for DOPRI5).
/// Zero would give the classical I-controller; larger values damp step-size oscillations at the
/// cost of slower reaction.
const PI_BETA: f64 = 0.04;
/// Floor for the remembered previous error, so one nearly exact step cannot blow up the next.
const MIN_PREVIOUS_ERROR: f64 = 1e-4;

/// The PI step-size controller for a method whose error estimate has order `error_order`
/// (the local error of the lower-order solution is `O(h^(error_order + 1))`: 4 for DOPRI5).
pub(crate) struct PiController {
    /// Exponent of the current error: `1/(q+1) - 0.75 β`.
    current_exponent: f64,
    /// `err` of the last accepted step.
    previous_error: f64,
    /// Set after a rejection: the next accepted step may not grow.
    was_rejected: bool,
}

impl PiController {
    pub(crate) fn new(error_order: u32) -> Self {
        PiController {
            current_exponent: 1.0 / f64::from(error_order + 1) - 0.75 * PI_BETA,
            previous_error: MIN_PREVIOUS_ERROR,
            was_rejected: false,
        }
    }

    /// Next step after accepting a step `h` with scaled error `error <= 1`.
    pub(crate) fn accept(&mut self, h: f64, error: f64, h_max: f64) -> f64 {
        let current_factor = error.powf(self.current_exponent);
        let factor = current_factor / self.previous_error.powf(PI_BETA);
        // `factor` divides h; clamping it to [1/MAX_FACTOR, 1/MIN_FACTOR] bounds h_new / h.
        let factor = (factor / SAFETY).clamp(1.0 / MAX_FACTOR, 1.0 / MIN_FACTOR);
        let mut h_new = (h / factor).min(h_max);
        if self.was_rejected {
            h_new = h_new.min(h);
        }
        self.previous_error = error.max(MIN_PREVIOUS_ERROR);
        self.was_rejected = false;
        h_new
    }

    /// Retry step after rejecting a step `h` with scaled error `error > 1` (finite).
    pub(crate) fn reject(&mut self, h: f64, error: f64) -> f64 {
        let current_factor = error.powf(self.current_exponent);
        self.was_rejected = true;
        h / (current_factor / SAFETY).min(1.0 / MIN_FACTOR)
    }

    /// Retry step after a step whose solution or error estimate was not finite: shrink as
    /// much as a rejection ever does.
    pub(crate) fn reject_non_finite(&mut self, h: f64) -> f64 {
        self.was_rejected = true;
        h * MIN_FACTOR
    }
}

/// Root-mean-square of `values[i] / (atol[i] + rtol · max(|y_old[i]|, |y_new[i]|))`.
pub(crate) fn scaled_rms_norm(
    values: &[f64],
    y_old: &[f64],
    y_new: &[f64],
    atol: &[f64],
    rtol: f64,
) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut sum = 0.0;
    for idx in 0..values.len() {
        let scale = atol[idx] + rtol * y_old[idx].abs().max(y_new[idx].abs());
        let ratio = values[idx] / scale;
        sum += ratio * ratio;
    }
    (sum / values.len() as f64).sqrt()
}

/// Scratch vectors and tolerances for [`initial_step`].
pub(crate) struct InitialStepInputs<'a> {
    pub(crate) t0: f64,
    pub(crate) y0: &'a [f64],
    /// `F(t0, y0)`, already evaluated (it becomes the method's first stage).
    pub(crate) f0: &'a [f64],
    pub(crate) atol: &'a [f64],
    pub(crate) rtol: f64,
    pub(crate) h_max: f64,
    /// Order of the propagated solution (5 for DOPRI5).
    pub(crate) order: u32,
}

/// Hairer's starting step (HNW I, §II.4, algorithm "starting step size"): an explicit Euler
/// step of size `h0 = 0.01 ‖y0‖/‖f0‖` estimates the second derivative, and the step is chosen
/// so that `h^(order+1) · max(‖f'‖, ‖f0‖) ≈ 0.01`. Costs one evaluation of `system`.
pub(crate) fn initial_step(
    system: &mut dyn OdeSystem,
    inputs: &InitialStepInputs<'_>,
    y_trial: &mut [f64],
    f_trial: &mut [f64],
) -> Result<f64, RhsError> {
    let n = inputs.y0.len();
    let mut norm_f0_squared = 0.0;
    let mut norm_y0_squared = 0.0;
    for idx in 0..n {
        let scale = inputs.atol[idx] + inputs.rtol * inputs.y0[idx].abs();
        norm_f0_squared += (inputs.f0[idx] / scale).powi(2);
        norm_y0_squared += (inputs.y0[idx] / scale).powi(2);
    }
    // Hairer uses sums, not means, here; kept so the heuristic matches the published code.
    let mut h = if norm_f0_squared <= 1e-10 || norm_y0_squared <= 1e-10 {
        1e-6
    } else {
        (norm_y0_squared / norm_f0_squared).sqrt() * 0.01
    };
    // With extreme tolerances both norms overflow and their ratio is NaN; `min` would then
    // pick `h_max`, which may be infinite.
    if !(h.is_finite() && h > 0.0) {
        h = 1e-6;
    }
    h = h.min(inputs.h_max);

    for ((trial, y0), f0) in y_trial.iter_mut().zip(inputs.y0).zip(inputs.f0) {
        *trial = y0 + h * f0;
    }
    // On failure `y_trial` holds the state the system refused, for the error report.
    system.rhs(inputs.t0 + h, y_trial, f_trial)?;

    let mut second_derivative_squared = 0.0;
    for (idx, f_at_trial) in f_trial.iter().enumerate() {
        let scale = inputs.atol[idx] + inputs.rtol * inputs.y0[idx].abs();
        second_derivative_squared += ((f_at_trial - inputs.f0[idx]) / scale).powi(2);
    }
    let second_derivative = second_derivative_squared.sqrt() / h;
    let largest_derivative = second_derivative.abs().max(norm_f0_squared.sqrt());
    let h_from_derivatives = if largest_derivative <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / largest_derivative).powf(1.0 / f64::from(inputs.order))
    };
    let h = (100.0 * h).min(h_from_derivatives).min(inputs.h_max);
    // A NaN here (NaN in f_trial) would poison every later step; fall back to the tiny step
    // and let the first step's finiteness check report the problem.
    Ok(if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6_f64.min(inputs.h_max)
    })
}

/// The step-size options of a run, checked, and what its first start decided from them.
#[derive(Clone, Debug, Default)]
pub(crate) struct StepSettings {
    /// Absolute tolerance per component.
    pub(crate) atol: Vec<f64>,
    pub(crate) rtol: f64,
    /// The configured first step (`None`: the starting-step heuristic).
    initial: Option<f64>,
    /// The configured fixed step, if steps are fixed.
    fixed: Option<f64>,
    /// Upper bound on any step (the step itself when steps are fixed).
    pub(crate) h_max: f64,
    pub(crate) is_fixed: bool,
    pub(crate) max_steps: u64,
    /// The first step of the run has been chosen; later starts are restarts.
    pub(crate) is_started: bool,
}

impl StepSettings {
    /// The tolerances and step-size options of `config` for `n` components, checked in that
    /// order.
    pub(crate) fn new(config: &Config, n: usize) -> Result<Self, SolveError> {
        let atol = config.atol_per_component(n)?;
        config.check_step_size()?;
        let (initial, fixed, h_max) = match config.step_size {
            StepSize::Adaptive { initial, max } => (initial, None, max),
            StepSize::Fixed(h) => (None, Some(h), h),
        };
        Ok(StepSettings {
            atol,
            rtol: config.rtol,
            initial,
            fixed,
            h_max,
            is_fixed: fixed.is_some(),
            max_steps: config.max_steps,
            is_started: false,
        })
    }

    /// The proposal for the step after an accepted step: the fixed step, or the controller's
    /// `proposal`. A step shortened to land on a limit (`lands`) does not shrink the
    /// proposal below the step that was planned (`h_planned`): the shortening was the
    /// caller's, not the error estimate's.
    pub(crate) fn next_step(&self, h_planned: f64, lands: bool, proposal: f64) -> f64 {
        match self.fixed {
            Some(h) => h,
            None if lands => proposal.max(h_planned),
            None => proposal,
        }
    }
}

/// Evaluates `f0 = F(t0, y0)` (the method's first stage), then chooses the first step of an
/// explicit method: the configured step, or Hairer's starting step of the given `order` (one
/// more evaluation). Marks `settings` as started. Evaluations are counted in `n_rhs_evals`;
/// `y_scratch` and `f_scratch` are work space, and on failure `y_scratch` holds the state
/// the system refused.
pub(crate) fn first_step(
    system: &mut dyn OdeSystem,
    settings: &mut StepSettings,
    (t0, y0, f0): (f64, &[f64], &mut [f64]),
    order: u32,
    y_scratch: &mut [f64],
    f_scratch: &mut [f64],
    n_rhs_evals: &mut u64,
) -> Result<f64, SolveError> {
    *n_rhs_evals += 1;
    system.rhs(t0, y0, f0).map_err(|error| SolveError::Rhs {
        error,
        state: y0.to_vec(),
    })?;
    let f0: &[f64] = f0;
    settings.is_started = true;
    if let Some(h) = settings.fixed {
        return Ok(h);
    }
    let h = match settings.initial {
        Some(h) => h,
        None => {
            let inputs = InitialStepInputs {
                t0,
                y0,
                f0,
                atol: &settings.atol,
                rtol: settings.rtol,
                h_max: settings.h_max,
                order,
            };
            *n_rhs_evals += 1;
            initial_step(system, &inputs, y_scratch, f_scratch).map_err(|error| {
                SolveError::Rhs {
                    error,
                    state: y_scratch.to_vec(),
                }
            })?
        }
    };
    Ok(h.min(settings.h_max))
}

/// `f0 = F(t, y)` at a restart, counted in `stats`.
pub(crate) fn restart_derivative(
    system: &mut dyn OdeSystem,
    (t, y, f0): (f64, &[f64], &mut [f64]),
    stats: &mut Stats,
) -> Result<(), SolveError> {
    stats.n_rhs_evals += 1;
    system.rhs(t, y, f0).map_err(|error| SolveError::Rhs {
        error,
        state: y.to_vec(),
    })
}

/// Why the last attempt was rejected, when the reason was not the error estimate: the model
/// refused a stage, or a value came out NaN or infinite. If the step then shrinks to nothing,
/// this is the error reported.
#[derive(Clone, Copy)]
pub(crate) enum BadStep {
    NonFinite,
    Rhs(RhsError),
}

impl BadStep {
    /// The error for this reason at time `t`: a refused stage reports the stage state
    /// `y_stage`, a non-finite value the last accepted state `y`.
    pub(crate) fn into_error(self, t: f64, y: &[f64], y_stage: &[f64]) -> SolveError {
        match self {
            // A stage state that is itself NaN or infinite means the step's stages overflowed
            // from a finite state: that is the state's overflow, not the model's refusal.
            BadStep::Rhs(error) if y_stage.iter().all(|value| value.is_finite()) => {
                SolveError::Rhs {
                    error,
                    state: y_stage.to_vec(),
                }
            }
            BadStep::Rhs(_) | BadStep::NonFinite => SolveError::NonFinite {
                time: t,
                state: y.to_vec(),
            },
        }
    }
}

/// The checks before every step attempt of an explicit method: the step budget, and a step
/// still resolvable at `t` (else the last reason a step failed, or `StepSizeTooSmall`).
pub(crate) fn check_attempt(
    (t, h): (f64, f64),
    n_attempts: u64,
    max_steps: u64,
    bad_step: &mut Option<BadStep>,
    (y, y_stage): (&[f64], &[f64]),
) -> Result<(), SolveError> {
    if n_attempts >= max_steps {
        return Err(SolveError::TooManySteps {
            time: t,
            max_steps,
            state: y.to_vec(),
        });
    }
    // Below this, t + h rounds to within a tenth of h of t: the step is not resolvable.
    if 0.1 * h <= t.abs() * f64::EPSILON || h < f64::MIN_POSITIVE {
        return Err(match bad_step.take() {
            Some(bad) => bad.into_error(t, y, y_stage),
            None => SolveError::StepSizeTooSmall {
                time: t,
                step: h,
                state: y.to_vec(),
            },
        });
    }
    Ok(())
}

/// Where a dense-output polynomial overflows although both ends of the step are finite (a
/// state growing towards the limit of `f64`, whose differences of stages overflow first),
/// interpolate that component linearly between the ends at `theta` instead: a state that
/// was finite over the whole step never comes out of the dense output as NaN or infinite.
pub(crate) fn keep_finite(theta: f64, (y_start, y_end): (&[f64], &[f64]), out: &mut [f64]) {
    if out.iter().all(|value| value.is_finite()) {
        return;
    }
    for ((value, &start), &end) in out.iter_mut().zip(y_start).zip(y_end) {
        if !value.is_finite() && start.is_finite() && end.is_finite() {
            // Each term is at most the larger end in magnitude, so the sum cannot overflow.
            *value = (1.0 - theta) * start + theta * end;
        }
    }
}
