//! Solver options and their validation.
//!
//! There is deliberately no `Default`: tolerances and output spacing depend on the model's
//! units, so every caller states them. [`Config::adaptive`] fills in the rest as `emtm run`
//! does (and `run::RunSettings` also the tolerances and the grid).

use crate::error::InputError;

/// The smallest relative tolerance a run accepts (about 100 ε): below it the error control
/// chases rounding.
pub const MIN_RTOL: f64 = 1e-14;

/// The most output rows one run writes: beyond it a `dt_out` is almost surely a mistake (and
/// the file would be gigabytes).
pub const MAX_OUTPUT_ROWS: f64 = 20_000_000.0;

/// The step budget of [`Config::adaptive`]: attempts, accepted and rejected together, before a
/// run fails with [`crate::error::SolveError::TooManySteps`].
pub const DEFAULT_MAX_STEPS: u64 = 50_000_000;

/// Options shared by all solvers.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: AbsoluteTolerance,
    pub step_size: StepSize,
    /// Limit on step attempts, accepted and rejected together.
    pub max_steps: u64,
    /// Where the observer is called.
    pub output: OutputGrid,
    /// Limits on event handling (iteration at one instant, chattering, total firings).
    pub events: EventLimits,
}

/// Limits that turn runaway event handling into an error instead of a hang. They do not
/// depend on the model's units, so unlike the rest of [`Config`] they have a default.
#[derive(Clone, Debug, PartialEq)]
pub struct EventLimits {
    /// The most rounds of event iteration at one instant (a round fires every event due at
    /// that instant). Needing more is [`crate::error::SolveError::EventIteration`].
    pub max_rounds: u32,
    /// Chattering: an event that fires at this many distinct instants within
    /// [`EventLimits::chatter_window`] is [`crate::error::SolveError::Chattering`].
    pub chatter_count: u32,
    /// The window of the chattering test.
    pub chatter_window: ChatterWindow,
    /// The most event firings in one run, all events together. Exceeding it is
    /// [`crate::error::SolveError::TooManyEvents`].
    pub max_firings: u64,
}

impl Default for EventLimits {
    /// 100 rounds, 50 firings within a millionth of the run's span, a million firings.
    fn default() -> Self {
        EventLimits {
            max_rounds: 100,
            chatter_count: 50,
            chatter_window: ChatterWindow::FractionOfSpan(1e-6),
            max_firings: 1_000_000,
        }
    }
}

/// The time window of the chattering test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChatterWindow {
    /// This fraction of `t_end - t0`.
    FractionOfSpan(f64),
    /// This many seconds.
    Seconds(f64),
}

impl EventLimits {
    /// The checked limits, with the window in seconds for the run `[t0, t_end]`.
    pub(crate) fn resolve(&self, t0: f64, t_end: f64) -> Result<ResolvedEventLimits, InputError> {
        if self.max_rounds == 0 {
            return Err(InputError::EventLimit {
                what: "max_rounds",
                value: 0.0,
            });
        }
        if self.chatter_count < 2 {
            return Err(InputError::EventLimit {
                what: "chatter_count",
                value: f64::from(self.chatter_count),
            });
        }
        if self.max_firings == 0 {
            return Err(InputError::EventLimit {
                what: "max_firings",
                value: 0.0,
            });
        }
        let (what, value, window) = match self.chatter_window {
            ChatterWindow::FractionOfSpan(fraction) => {
                ("chatter_window fraction", fraction, fraction * (t_end - t0))
            }
            ChatterWindow::Seconds(seconds) => ("chatter_window", seconds, seconds),
        };
        if !(value >= 0.0 && value.is_finite()) {
            return Err(InputError::EventLimit { what, value });
        }
        Ok(ResolvedEventLimits {
            max_rounds: self.max_rounds,
            chatter_count: self.chatter_count as usize,
            chatter_window: window,
            max_firings: self.max_firings,
        })
    }
}

/// [`EventLimits`] checked, with the chattering window in seconds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ResolvedEventLimits {
    pub(crate) max_rounds: u32,
    pub(crate) chatter_count: usize,
    pub(crate) chatter_window: f64,
    pub(crate) max_firings: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AbsoluteTolerance {
    Scalar(f64),
    /// One entry per `y` component, for states of very different magnitude.
    PerComponent(Vec<f64>),
}

impl From<f64> for AbsoluteTolerance {
    fn from(atol: f64) -> Self {
        AbsoluteTolerance::Scalar(atol)
    }
}

impl From<Vec<f64>> for AbsoluteTolerance {
    fn from(atol: Vec<f64>) -> Self {
        AbsoluteTolerance::PerComponent(atol)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum StepSize {
    /// Error-controlled steps.
    Adaptive {
        /// First step; `None` uses Hairer's starting-step heuristic (two extra evaluations).
        initial: Option<f64>,
        /// Upper bound on any step; `f64::INFINITY` for none.
        max: f64,
    },
    /// Constant steps without error control (the last one is shortened to land on `t_end`).
    /// Meant for convergence-order checks, not for production runs.
    Fixed(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub enum OutputGrid {
    /// `t0, t0 + dt, t0 + 2 dt, …, t_end`. Each time is `t0 + k · dt` (not a running sum, so
    /// rounding does not accumulate); a grid time within `1e-9 · dt` of `t_end` is dropped in
    /// favour of `t_end` itself.
    Interval(f64),
    /// Exactly these times: sorted, within `[t0, t_end]`, repeats allowed.
    Times(Vec<f64>),
    /// `t0` and the end of every accepted step.
    Steps,
}

impl Config {
    /// Error-controlled steps with the tolerances `rtol` and `atol` and output on `output`,
    /// the rest as `emtm run` configures a run: the first step from Hairer's heuristic, no
    /// bound on the step, [`DEFAULT_MAX_STEPS`] and the default [`EventLimits`]. Change a
    /// field with struct update syntax (`Config { max_steps: 1000, ..Config::adaptive(...) }`).
    pub fn adaptive(rtol: f64, atol: impl Into<AbsoluteTolerance>, output: OutputGrid) -> Config {
        Config {
            rtol,
            atol: atol.into(),
            step_size: StepSize::Adaptive {
                initial: None,
                max: f64::INFINITY,
            },
            max_steps: DEFAULT_MAX_STEPS,
            output,
            events: EventLimits::default(),
        }
    }

    /// The absolute tolerance of each of the `n` components, checked.
    pub(crate) fn atol_per_component(&self, n: usize) -> Result<Vec<f64>, InputError> {
        if !(self.rtol >= 0.0 && self.rtol.is_finite()) {
            return Err(InputError::Tolerance {
                what: "rtol",
                value: self.rtol,
            });
        }
        let atol = match &self.atol {
            AbsoluteTolerance::Scalar(value) => vec![*value; n],
            AbsoluteTolerance::PerComponent(values) => {
                if values.len() != n {
                    return Err(InputError::Length {
                        what: "atol",
                        expected: n,
                        found: values.len(),
                    });
                }
                values.clone()
            }
        };
        for &value in &atol {
            let is_valid = value >= 0.0 && value.is_finite();
            // With both tolerances zero the error weight 1/(atol + rtol |y|) is infinite at y = 0.
            if !is_valid || (value == 0.0 && self.rtol == 0.0) {
                return Err(InputError::Tolerance {
                    what: "atol",
                    value,
                });
            }
        }
        Ok(atol)
    }

    pub(crate) fn check_step_size(&self) -> Result<(), InputError> {
        let is_positive = |value: f64| value > 0.0 && !value.is_nan();
        match self.step_size {
            StepSize::Adaptive { initial, max } => {
                if !is_positive(max) {
                    return Err(InputError::StepSize {
                        what: "maximum",
                        value: max,
                    });
                }
                if let Some(initial) = initial
                    && !(is_positive(initial) && initial.is_finite())
                {
                    return Err(InputError::StepSize {
                        what: "initial",
                        value: initial,
                    });
                }
            }
            StepSize::Fixed(step) => {
                if !(is_positive(step) && step.is_finite()) {
                    return Err(InputError::StepSize {
                        what: "fixed",
                        value: step,
                    });
                }
            }
        }
        Ok(())
    }
}
