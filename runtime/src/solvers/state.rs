//! The bookkeeping every stepper does the same way: the checked step-size options of a run,
//! the current step (its start and end, the proposal for the next one), the attempt towards a
//! limit (the budget, a step still resolvable, stretching to land on the limit), acceptance
//! and rejection, the start and restart, and the counts of the work.
//!
//! What differs between the methods stays in them: their stages and buffers, their error
//! estimates, and the step-size control they configure ([`super::control::StepController`]).

use super::config::{Config, StepSize};
use super::control::{InitialStepInputs, initial_step};
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

/// The work of one stepper since its last reset. Deterministic for a given problem and
/// config, so tests snapshot it (as part of a run's `Stats`) to notice controller
/// changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepCounts {
    pub n_accepted_steps: u64,
    pub n_rejected_steps: u64,
    /// Calls of [`OdeSystem::rhs`], including the starting-step heuristic's and restarts',
    /// and those of finite-difference Jacobians.
    pub n_rhs_evals: u64,
    /// Jacobians evaluated by an implicit solver (the system's own or by differences);
    /// 0 for explicit solvers.
    pub n_jacobian_evals: u64,
    /// Factorizations of an implicit solver's iteration matrix. For Radau IIA one
    /// decomposition is the pair of the real and the complex `n × n` matrices it splits
    /// into. 0 for explicit solvers.
    pub n_lu_decompositions: u64,
    /// Simplified Newton iterations of an implicit solver (each one evaluation per stage
    /// and one solve); 0 for explicit solvers.
    pub n_newton_iterations: u64,
}

impl StepCounts {
    pub fn n_step_attempts(&self) -> u64 {
        self.n_accepted_steps + self.n_rejected_steps
    }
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
    fn next_step(&self, h_planned: f64, lands: bool, proposal: f64) -> f64 {
        match self.fixed {
            Some(h) => h,
            None if lands => proposal.max(h_planned),
            None => proposal,
        }
    }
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

/// One attempt from [`StepState::t`]: the step tried and where it ends.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Attempt {
    /// The step taken: the proposal, or the distance to the limit when it lands there.
    pub(crate) h: f64,
    /// The step that was proposed.
    pub(crate) h_planned: f64,
    /// The step was stretched or shortened to end on the limit.
    pub(crate) lands: bool,
    /// The end of the step: the limit itself when it lands (bitwise, whatever `t + h` rounds
    /// to), else `t + h`.
    pub(crate) t_end: f64,
}

/// The current step of a stepper and the work it has done.
#[derive(Default)]
pub(crate) struct StepState {
    pub(crate) settings: StepSettings,
    pub(crate) counts: StepCounts,
    /// Start of the last accepted step.
    pub(crate) t_prev: f64,
    /// End of the last accepted step (the current time).
    pub(crate) t: f64,
    /// The proposal for the next step.
    pub(crate) h: f64,
    /// Length of the last accepted step (the dense output's unit).
    pub(crate) h_step: f64,
    /// A step has been accepted since the last start: the stepper's buffers hold its start
    /// and its end, and the next step first makes the end the start.
    pub(crate) has_step: bool,
    /// Why the last attempt failed, if not by its error estimate.
    pub(crate) bad_step: Option<BadStep>,
}

impl StepState {
    /// A new run of `n` components with `config`: zero counts, checked settings.
    pub(crate) fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError> {
        self.counts = StepCounts::default();
        self.has_step = false;
        self.settings = StepSettings::new(config, n)?;
        Ok(())
    }

    pub(crate) fn is_fixed(&self) -> bool {
        self.settings.is_fixed
    }

    /// Start (or restart) at `(t, y)`: evaluate `f0 = F(t, y)` (the method's first stage),
    /// and at the run's first start choose the first step — the configured one, or Hairer's
    /// starting step for a method of `order` (one more evaluation, with `y_scratch` and
    /// `f_scratch` as work space; on its failure `y_scratch` holds the state the system
    /// refused). A restart keeps the proposal.
    pub(crate) fn start(
        &mut self,
        system: &mut dyn OdeSystem,
        (t, y, f0): (f64, &[f64], &mut [f64]),
        order: u32,
        (y_scratch, f_scratch): (&mut [f64], &mut [f64]),
    ) -> Result<(), SolveError> {
        self.t_prev = t;
        self.t = t;
        self.has_step = false;
        self.bad_step = None;
        self.counts.n_rhs_evals += 1;
        system.rhs(t, y, f0).map_err(|error| SolveError::Rhs {
            error,
            state: y.to_vec(),
        })?;
        if self.settings.is_started {
            return Ok(());
        }
        self.h = self.first_step(system, (t, y, f0), order, (y_scratch, f_scratch))?;
        Ok(())
    }

    /// The configured first step, or Hairer's starting step; marks the run started.
    fn first_step(
        &mut self,
        system: &mut dyn OdeSystem,
        (t0, y0, f0): (f64, &[f64], &[f64]),
        order: u32,
        (y_scratch, f_scratch): (&mut [f64], &mut [f64]),
    ) -> Result<f64, SolveError> {
        let settings = &mut self.settings;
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
                self.counts.n_rhs_evals += 1;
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

    /// The next attempt from [`StepState::t`] with step `h` towards `t_limit`, after the
    /// checks every attempt passes: the step budget, and a step still resolvable at `t`
    /// (else the last reason a step failed, or `StepSizeTooSmall`; `y` is the state at `t`
    /// and `y_stage` the last stage state, for the report). A step that would stop within
    /// 1 % of its length short of `t_limit` is stretched to end there, so no sliver step
    /// follows.
    pub(crate) fn attempt(
        &mut self,
        h: f64,
        t_limit: f64,
        (y, y_stage): (&[f64], &[f64]),
    ) -> Result<Attempt, SolveError> {
        let t = self.t;
        let max_steps = self.settings.max_steps;
        if self.counts.n_step_attempts() >= max_steps {
            return Err(SolveError::TooManySteps {
                time: t,
                max_steps,
                state: y.to_vec(),
            });
        }
        // Below this, t + h rounds to within a tenth of h of t: the step is not resolvable.
        if 0.1 * h <= t.abs() * f64::EPSILON || h < f64::MIN_POSITIVE {
            return Err(match self.bad_step.take() {
                Some(bad) => bad.into_error(t, y, y_stage),
                None => SolveError::StepSizeTooSmall {
                    time: t,
                    step: h,
                    state: y.to_vec(),
                },
            });
        }
        let lands = t + 1.01 * h >= t_limit;
        let h_taken = if lands { t_limit - t } else { h };
        Ok(Attempt {
            h: h_taken,
            h_planned: h,
            lands,
            t_end: if lands { t_limit } else { t + h_taken },
        })
    }

    /// The attempt is accepted: it becomes the current step, and the proposal for the next
    /// one is the fixed step or `proposal` (see [`StepSettings::next_step`]).
    pub(crate) fn accept(&mut self, attempt: &Attempt, proposal: f64) {
        self.bad_step = None;
        self.counts.n_accepted_steps += 1;
        self.t_prev = self.t;
        self.t = attempt.t_end;
        self.h_step = attempt.h;
        self.has_step = true;
        self.h = self
            .settings
            .next_step(attempt.h_planned, attempt.lands, proposal);
    }

    /// An attempt is rejected, by its error estimate (`bad` is `None`) or for `bad`.
    pub(crate) fn reject(&mut self, bad: Option<BadStep>) {
        self.bad_step = bad;
        self.counts.n_rejected_steps += 1;
    }

    /// The last accepted step is withdrawn (its dense output could not be built): back at its
    /// start, no longer counted as accepted. The caller then rejects it.
    pub(crate) fn withdraw(&mut self) {
        self.counts.n_accepted_steps -= 1;
        self.has_step = false;
        self.t = self.t_prev;
    }
}
