//! Step-size control: one controller for every stepper, configured per method by its
//! [`Gains`]; the scaled error norm; Hairer's starting-step heuristic; and the guard that keeps
//! dense output finite.
//!
//! The formulas and constants follow Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.4 (starting step, error norm) and the PI controller of their
//! DOPRI5 code (Gustafsson's stabilisation, §IV.2), and Hairer & Wanner, *Solving ODEs II*,
//! §IV.8 for the predictive controller of RADAU5, so step counts are comparable with those
//! well-studied codes.

use crate::error::RhsError;
use crate::system::OdeSystem;

/// Floor for the remembered previous error of the PI term, so one nearly exact step cannot
/// blow up the next: `ln(1e-4)`, as the PI term is kept as a logarithm (see
/// [`StepController`]).
const LOG_MIN_PREVIOUS_ERROR: f64 = -9.210340371976182;
/// Floor for the error the predictive controller remembers (RADAU5's).
const MIN_PREDICTIVE_ERROR: f64 = 1e-2;

/// How a method turns its error estimates into steps.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gains {
    /// Aim for this fraction of the step the error estimate would allow.
    pub(crate) safety: f64,
    /// Exponent of the current error in the quotient `h / h_new` (for a pure I-controller
    /// `1/(q+1)` with `q` the order of the error estimate).
    pub(crate) exponent: f64,
    /// Exponent of the previous accepted error (Hairer's `beta`, the PI term). Zero gives the
    /// classical I-controller; larger values damp step-size oscillations at the cost of slower
    /// reaction.
    pub(crate) beta: f64,
    /// A step grows at most by this factor …
    pub(crate) max_growth: f64,
    /// … and shrinks at most to this fraction, which is also the shrink after an attempt that
    /// failed for another reason than its error estimate.
    pub(crate) min_factor: f64,
}

/// The step-size controller of the steppers: PI control (`beta > 0`), the I-controller
/// (`beta = 0`), and Gustafsson's predictive control on top ([`StepController::predictive`]).
/// A step after a rejection may not grow.
///
/// The quotient `err^α / err_prev^β` is formed as `exp(α ln err - β ln err_prev)` with
/// `ln err_prev` remembered from the accepted step: one logarithm and one exponential per
/// attempt instead of two `powf`, which on small systems is a visible part of a step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepController {
    gains: Gains,
    /// `ln` of the error of the last accepted step (floored), for the PI term.
    log_previous_error: f64,
    /// The last accepted step and its error (floored), for the predictive controller.
    previous_step: Option<(f64, f64)>,
    /// The last attempt failed: the next accepted step may not grow.
    was_rejected: bool,
    /// No step of the run has been accepted yet (a method may then shrink harder: its
    /// starting step is only a guess).
    is_first_step: bool,
}

impl StepController {
    /// A controller with no memory, as at every start.
    pub(crate) fn new(gains: Gains) -> Self {
        StepController {
            gains,
            log_previous_error: LOG_MIN_PREVIOUS_ERROR,
            previous_step: None,
            was_rejected: false,
            is_first_step: false,
        }
    }

    /// [`StepController::new`] for the first start of a run.
    pub(crate) fn first(gains: Gains) -> Self {
        StepController {
            is_first_step: true,
            ..StepController::new(gains)
        }
    }

    pub(crate) fn was_rejected(&self) -> bool {
        self.was_rejected
    }

    pub(crate) fn is_first_step(&self) -> bool {
        self.is_first_step
    }

    /// The quotient `h / h_new` for the scaled error `error` of the last attempt with the
    /// safety factor `safety` (the method's, or one it adapts), bounded by the growth and
    /// shrink limits.
    pub(crate) fn quotient(&self, error: f64, safety: f64) -> f64 {
        self.quotient_of_log(error.ln(), safety)
    }

    /// [`StepController::quotient`] from `ln(error)` (`-∞` for an exact step).
    fn quotient_of_log(&self, log_error: f64, safety: f64) -> f64 {
        let Gains {
            exponent,
            beta,
            max_growth,
            min_factor,
            ..
        } = self.gains;
        let factor = (exponent * log_error - beta * self.log_previous_error).exp();
        (factor / safety).clamp(1.0 / max_growth, 1.0 / min_factor)
    }

    /// Next step after accepting a step `h` with scaled error `error <= 1`.
    pub(crate) fn accept(&mut self, h: f64, error: f64, h_max: f64) -> f64 {
        let log_error = error.ln();
        let quotient = self.quotient_of_log(log_error, self.gains.safety);
        self.accept_with_log(h, quotient, log_error, h_max)
    }

    /// Next step after accepting a step `h` with scaled error `error`, from the quotient
    /// `h / h_new` the method settled on.
    pub(crate) fn accept_quotient(&mut self, h: f64, quotient: f64, error: f64, h_max: f64) -> f64 {
        self.accept_with_log(h, quotient, error.ln(), h_max)
    }

    fn accept_with_log(&mut self, h: f64, quotient: f64, log_error: f64, h_max: f64) -> f64 {
        let mut h_new = (h / quotient).min(h_max);
        if self.was_rejected {
            h_new = h_new.min(h);
        }
        // `max` of a NaN-free pair; an exact step (`-∞`) takes the floor.
        self.log_previous_error = log_error.max(LOG_MIN_PREVIOUS_ERROR);
        self.was_rejected = false;
        h_new
    }

    /// Gustafsson's predictive quotient after accepting `h` with error `error`: the larger of
    /// the classical `quotient` and the one from the trend of the last two errors (Hairer &
    /// Wanner II, (IV.8.21)), which shrinks earlier when errors grow. Remembers the step.
    pub(crate) fn predictive(&mut self, h: f64, error: f64, quotient: f64) -> f64 {
        let Gains {
            safety,
            exponent,
            max_growth,
            min_factor,
            ..
        } = self.gains;
        let quotient = match self.previous_step {
            Some((h_previous, error_previous)) => {
                let predictive =
                    (h_previous / h) * (error * error / error_previous).powf(exponent) / safety;
                quotient.max(predictive.clamp(1.0 / max_growth, 1.0 / min_factor))
            }
            None => quotient,
        };
        self.previous_step = Some((h, error.max(MIN_PREDICTIVE_ERROR)));
        quotient
    }

    /// An accepted step ends the run's first step.
    pub(crate) fn note_accepted(&mut self) {
        self.was_rejected = false;
        self.is_first_step = false;
    }

    /// An attempt failed; the method chooses the retry itself.
    pub(crate) fn note_rejected(&mut self) {
        self.was_rejected = true;
    }

    /// Retry step after rejecting a step `h` with scaled error `error > 1` (finite).
    pub(crate) fn reject(&mut self, h: f64, error: f64) -> f64 {
        self.was_rejected = true;
        let Gains {
            safety,
            exponent,
            min_factor,
            ..
        } = self.gains;
        h / ((exponent * error.ln()).exp() / safety).min(1.0 / min_factor)
    }

    /// Retry step after an attempt that failed otherwise (the model refused a stage, a value
    /// was not finite): shrink as much as a rejection ever does.
    pub(crate) fn reject_bad(&mut self, h: f64) -> f64 {
        self.was_rejected = true;
        h * self.gains.min_factor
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_logarithmic_floor_is_the_floors_logarithm() {
        assert_eq!(LOG_MIN_PREVIOUS_ERROR, 1e-4_f64.ln());
    }

    #[test]
    fn the_quotient_is_the_pi_formula() {
        // err^α / err_prev^β / safety, bounded, against the direct `powf` form.
        let gains = Gains {
            safety: 0.9,
            exponent: 0.17,
            beta: 0.04,
            max_growth: 10.0,
            min_factor: 0.2,
        };
        let mut controller = StepController::new(gains);
        let _ = controller.accept(0.1, 0.3, f64::INFINITY);
        for error in [1e-9_f64, 1e-3, 0.3, 0.99, 2.5, 40.0] {
            let direct = (error.powf(0.17) / 0.3_f64.powf(0.04) / 0.9).clamp(0.1, 5.0);
            let quotient = controller.quotient(error, 0.9);
            // Measured within 2 ulp.
            assert!(
                (quotient - direct).abs() <= 1e-14 * direct,
                "{error}: {quotient} vs {direct}"
            );
        }
        // An exact step grows as much as allowed; the floor then bounds the PI term.
        assert_eq!(controller.quotient(0.0, 0.9), 0.1);
        let _ = controller.accept(0.1, 0.0, f64::INFINITY);
        let direct = 0.5_f64.powf(0.17) / 1e-4_f64.powf(0.04) / 0.9;
        assert!((controller.quotient(0.5, 0.9) - direct).abs() <= 1e-14 * direct);
    }
}
