//! Solver options and their validation.
//!
//! There is deliberately no `Default`: tolerances and output spacing depend on the model's
//! units, so every caller states them.

use crate::error::InputError;

/// The smallest relative tolerance a run accepts (about 100 ε): below it the error control
/// chases rounding.
pub const MIN_RTOL: f64 = 1e-14;

/// The most output rows one run writes: beyond it a `dt_out` is almost surely a mistake (and
/// the file would be gigabytes).
pub const MAX_OUTPUT_ROWS: f64 = 20_000_000.0;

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
}

#[derive(Clone, Debug, PartialEq)]
pub enum AbsoluteTolerance {
    Scalar(f64),
    /// One entry per `y` component, for states of very different magnitude.
    PerComponent(Vec<f64>),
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

/// Walks the output grid in order; after each accepted step the solver takes every grid time
/// up to the step's end.
pub(crate) struct GridCursor<'g> {
    grid: &'g OutputGrid,
    t0: f64,
    t_end: f64,
    /// Index of the next grid time: `k` in `t0 + k dt`, or the position in `Times`.
    next_idx: usize,
    /// The last time handed out (`Interval` uses it to stop after `t_end`, `Steps` to hand out
    /// each step end once).
    last_taken: f64,
}

impl<'g> GridCursor<'g> {
    pub(crate) fn new(grid: &'g OutputGrid, t0: f64, t_end: f64) -> Result<Self, InputError> {
        match grid {
            OutputGrid::Interval(dt) => {
                if !(*dt > 0.0 && dt.is_finite()) {
                    return Err(InputError::OutputGrid {
                        reason: "interval must be a positive number",
                    });
                }
            }
            OutputGrid::Times(times) => {
                if times.iter().any(|time| !(*time >= t0 && *time <= t_end)) {
                    return Err(InputError::OutputGrid {
                        reason: "times must lie within [t0, t_end]",
                    });
                }
                if times.windows(2).any(|pair| pair[1] < pair[0]) {
                    return Err(InputError::OutputGrid {
                        reason: "times must be sorted",
                    });
                }
            }
            OutputGrid::Steps => {}
        }
        Ok(GridCursor {
            grid,
            t0,
            t_end,
            next_idx: 0,
            last_taken: f64::NEG_INFINITY,
        })
    }

    /// The next grid time if it is `<= t_step_end`, which is then consumed. Call with `t0`
    /// before the first step and with the end of every accepted step, until `None`.
    pub(crate) fn take_next(&mut self, t_step_end: f64) -> Option<f64> {
        let time = match self.grid {
            OutputGrid::Interval(dt) => {
                if self.last_taken == self.t_end {
                    return None;
                }
                let regular = self.t0 + self.next_idx as f64 * dt;
                // A last grid time within rounding of t_end becomes t_end; "rounding" is
                // relative to the smaller of the interval and the span, so that an interval
                // longer than the whole run still gives its first time, t0.
                let snap = 1e-9 * dt.min(self.t_end - self.t0);
                if self.next_idx == 0 || regular < self.t_end - snap {
                    regular
                } else {
                    self.t_end
                }
            }
            OutputGrid::Times(times) => *times.get(self.next_idx)?,
            OutputGrid::Steps => {
                if t_step_end <= self.last_taken {
                    return None;
                }
                t_step_end
            }
        };
        if time > t_step_end {
            return None;
        }
        self.next_idx += 1;
        self.last_taken = time;
        Some(time)
    }
}
