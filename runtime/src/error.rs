//! Structured runtime failures: what went wrong, at which time, in which state.
//!
//! Errors are plain values so the caller can write the partial trajectory first and report
//! afterwards. `Display` prints generic names (`y[3]`); [`RhsError::describe`] and
//! [`SolveError::describe`] take the model's `y` names so messages read `x = 1.5` instead.

use std::fmt;

use crate::linalg::spectrum::WeakestComponents;

/// A failure while evaluating the right-hand side `F(t, y)` of an [`crate::system::OdeSystem`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RhsError {
    /// The mass matrix has no Cholesky factor: a pivot of `L Lᵀ` was not clearly positive.
    SingularMass {
        time: f64,
        /// Coordinate (row of `M`) whose pivot failed.
        pivot_index: usize,
        /// The pivot `M_jj - Σ L_jk²` (NaN when `M` holds NaN).
        pivot: f64,
        /// The smallest pivot that would have been accepted for this row.
        threshold: f64,
        /// The coordinates along which `M` has (almost) no inertia: the eigenvector of its
        /// smallest eigenvalue (empty when `M` holds NaN).
        weakest: WeakestComponents,
        /// `λ_max / λ_min` of `M` (infinite when `λ_min <= 0`, NaN when unknown).
        condition_number: f64,
    },
    /// A derivative came out NaN or infinite.
    NonFinite {
        time: f64,
        /// Index into `dy` (equivalently: the `y` component whose derivative failed).
        index: usize,
        value: f64,
    },
    /// An entry `∂F_row/∂y_column` of the Jacobian came out NaN or infinite (an implicit
    /// solver cannot build its iteration matrix from it).
    NonFiniteJacobian {
        time: f64,
        row: usize,
        column: usize,
        value: f64,
    },
}

impl RhsError {
    pub fn time(&self) -> f64 {
        match self {
            RhsError::SingularMass { time, .. }
            | RhsError::NonFinite { time, .. }
            | RhsError::NonFiniteJacobian { time, .. } => *time,
        }
    }

    /// A one-line message using `y_names` (the model's names for `y`) where they fit.
    pub fn describe(&self, y_names: &[String]) -> String {
        match self {
            RhsError::SingularMass {
                time,
                pivot_index,
                pivot,
                threshold,
                weakest,
                condition_number,
            } => {
                let mut message = format!(
                    "mass matrix is not positive definite at t = {}: pivot of coordinate {} \
                     is {pivot:e} (needs > {threshold:e})",
                    Number(*time),
                    component_name(y_names, *pivot_index)
                );
                if !weakest.is_empty() {
                    message.push_str(&format!(
                        "; the direction {} carries (almost) no inertia (condition number {})",
                        weakest.describe(|index| component_name(y_names, index)),
                        Number(*condition_number)
                    ));
                }
                message
            }
            RhsError::NonFinite { time, index, value } => format!(
                "derivative of {} is {value} at t = {}",
                component_name(y_names, *index),
                Number(*time)
            ),
            RhsError::NonFiniteJacobian {
                time,
                row,
                column,
                value,
            } => format!(
                "Jacobian entry ∂ der({}) / ∂ {} is {value} at t = {}",
                component_name(y_names, *row),
                component_name(y_names, *column),
                Number(*time)
            ),
        }
    }
}

impl fmt::Display for RhsError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(&self.describe(&[]))
    }
}

impl std::error::Error for RhsError {}

/// Bad arguments to a solver or system, detected before any step is taken.
#[derive(Clone, Debug, PartialEq)]
pub enum InputError {
    /// A vector has the wrong length (`what` names it: "y0", "parameters", "atol").
    Length {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// `t0` or `t_end` is not finite, or `t_end < t0` (the solvers integrate forward only).
    TimeSpan { t0: f64, t_end: f64 },
    /// A tolerance is negative, NaN, or both `rtol` and `atol` are zero for some component.
    Tolerance { what: &'static str, value: f64 },
    /// A step size option (initial, maximum, fixed) is not a positive number.
    StepSize { what: &'static str, value: f64 },
    /// The output grid is empty, unsorted, or leaves `[t0, t_end]`.
    OutputGrid { reason: &'static str },
    /// An [`crate::solvers::EventLimits`] field is out of range.
    EventLimit { what: &'static str, value: f64 },
    /// An event's tables do not fit the model (a slot, root, variable or state index out of
    /// range): a defect of the model, reported instead of a panic.
    Event { event: String, problem: String },
    /// The initial value of a discrete variable is not one it can hold.
    DiscreteValue { variable: String, value: f64 },
    /// A quantity that must be positive (a mass) is not, for these parameters (in SI).
    NotPositive { what: String, value: f64 },
}

impl fmt::Display for InputError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::Length {
                what,
                expected,
                found,
            } => write!(formatter, "{what} has length {found}, expected {expected}"),
            InputError::TimeSpan { t0, t_end } => write!(
                formatter,
                "invalid time span [{t0}, {t_end}]: both ends must be finite and t_end >= t0"
            ),
            InputError::Tolerance { what, value } => {
                write!(formatter, "invalid tolerance {what} = {value}")
            }
            InputError::StepSize { what, value } => {
                write!(
                    formatter,
                    "invalid {what} step size {value}: must be positive"
                )
            }
            InputError::OutputGrid { reason } => write!(formatter, "invalid output grid: {reason}"),
            InputError::EventLimit { what, value } => {
                write!(formatter, "invalid event limit {what} = {value}")
            }
            InputError::NotPositive { what, value } => write!(
                formatter,
                "{what} is {} (SI) for these parameters: it must be positive",
                Number(*value)
            ),
            InputError::Event { event, problem } => {
                write!(
                    formatter,
                    "event `{event}` does not fit the model: {problem}"
                )
            }
            InputError::DiscreteValue { variable, value } => write!(
                formatter,
                "discrete variable `{variable}` cannot start at {}",
                Number(*value)
            ),
        }
    }
}

impl std::error::Error for InputError {}

/// Why an integration stopped before `t_end`.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The controller wanted a step below what `f64` can resolve at `time`.
    StepSizeTooSmall {
        time: f64,
        step: f64,
        state: Vec<f64>,
    },
    /// `max_steps` step attempts (accepted and rejected) were used up.
    TooManySteps {
        time: f64,
        max_steps: u64,
        state: Vec<f64>,
    },
    /// The state or its error estimate stayed NaN/infinite even for the smallest step.
    NonFinite { time: f64, state: Vec<f64> },
    /// An implicit solver's iteration matrix `I/(γh) - J` stayed singular although the step
    /// was halved again and again (`J` has an eigenvalue near `1/(γh)` for every step tried).
    SingularIterationMatrix {
        time: f64,
        step: f64,
        state: Vec<f64>,
    },
    /// With fixed steps, an implicit solver's Newton iteration did not converge (adaptive
    /// steps shorten the step instead, down to [`SolveError::StepSizeTooSmall`]).
    NewtonDivergence {
        time: f64,
        step: f64,
        state: Vec<f64>,
    },
    /// The system refused to evaluate; `state` is the `y` it was called with.
    Rhs { error: RhsError, state: Vec<f64> },
    /// The problem was rejected before integrating.
    Input(InputError),
    /// A value an event needs is unusable: an `at` time that is not finite, a delay that is
    /// negative or not finite, a hysteresis that is negative or not finite, a NaN guard, or a
    /// NaN root function (whose comparisons would silently never fire).
    EventValue {
        /// The event the value belongs to.
        event: String,
        what: EventValueKind,
        value: f64,
        time: f64,
        state: Vec<f64>,
    },
    /// An `assign` of a value the discrete variable cannot hold (not an integer, not a
    /// variant, not 0 or 1).
    InvalidAssign {
        event: String,
        variable: String,
        value: f64,
        time: f64,
        state: Vec<f64>,
    },
    /// A `reinit` to NaN or an infinity.
    NonFiniteReinit {
        event: String,
        /// The component of `y` being reinitialized.
        y_index: usize,
        value: f64,
        time: f64,
        /// The state before the reinit.
        state: Vec<f64>,
    },
    /// Events kept triggering each other at one instant for more than
    /// [`crate::solvers::EventLimits::max_rounds`] rounds.
    EventIteration {
        time: f64,
        rounds: u32,
        /// The events that fired in the last rounds, in declaration order.
        events: Vec<String>,
        state: Vec<f64>,
    },
    /// One event fired at `count` distinct instants within `span < window` seconds: a
    /// sliding mode or a Zeno run.
    Chattering {
        event: String,
        time: f64,
        count: u64,
        /// The limit ([`crate::solvers::EventLimits::chatter_window`], in seconds).
        window: f64,
        /// The time the `count` firings took.
        span: f64,
        state: Vec<f64>,
    },
    /// A state event that the actions of an instant re-armed (they sent the state back out of
    /// the fired side) holds again at a later detection point, with no crossing in between
    /// that the step's dense output resolves: the excursion outside was below the solver's
    /// resolution, so its end cannot be located (a Zeno-like run, a vanishing rebound).
    UnresolvedCrossing {
        event: String,
        /// The instant that re-armed the event.
        rearmed_at: f64,
        /// The detection point at which the condition was found to hold again.
        time: f64,
        /// The length of the step that contains it.
        step: f64,
        state: Vec<f64>,
    },
    /// More than `limit` event firings in one run.
    TooManyEvents {
        limit: u64,
        /// The event that fired most often, and how often.
        event: String,
        count: u64,
        time: f64,
        state: Vec<f64>,
    },
}

/// Which value of an event was unusable ([`SolveError::EventValue`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventValueKind {
    /// The time of an `at` event.
    AtTime,
    /// The delay of an `after` event.
    Delay,
    /// The hysteresis band of a `when` event.
    Hysteresis,
    /// The guard of a `when` event.
    Guard,
    /// The zero-crossing function of a `when` event.
    Root,
}

impl EventValueKind {
    /// What the value is, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            EventValueKind::AtTime => "its time",
            EventValueKind::Delay => "its delay",
            EventValueKind::Hysteresis => "its hysteresis",
            EventValueKind::Guard => "its guard",
            EventValueKind::Root => "its zero-crossing function",
        }
    }

    /// What a valid value is.
    fn requirement(self) -> &'static str {
        match self {
            EventValueKind::AtTime => "must be finite",
            EventValueKind::Delay | EventValueKind::Hysteresis => "must be finite and >= 0",
            EventValueKind::Guard | EventValueKind::Root => "must not be NaN",
        }
    }
}

impl SolveError {
    /// Time of the failure (`NaN` for input errors, which happen before time starts).
    pub fn time(&self) -> f64 {
        match self {
            SolveError::StepSizeTooSmall { time, .. }
            | SolveError::TooManySteps { time, .. }
            | SolveError::NonFinite { time, .. }
            | SolveError::SingularIterationMatrix { time, .. }
            | SolveError::NewtonDivergence { time, .. } => *time,
            SolveError::Rhs { error, .. } => error.time(),
            SolveError::Input(_) => f64::NAN,
            SolveError::EventValue { time, .. }
            | SolveError::InvalidAssign { time, .. }
            | SolveError::NonFiniteReinit { time, .. }
            | SolveError::EventIteration { time, .. }
            | SolveError::Chattering { time, .. }
            | SolveError::UnresolvedCrossing { time, .. }
            | SolveError::TooManyEvents { time, .. } => *time,
        }
    }

    /// The state at the failure, if there is one.
    pub fn state(&self) -> Option<&[f64]> {
        match self {
            SolveError::StepSizeTooSmall { state, .. }
            | SolveError::TooManySteps { state, .. }
            | SolveError::NonFinite { state, .. }
            | SolveError::SingularIterationMatrix { state, .. }
            | SolveError::NewtonDivergence { state, .. }
            | SolveError::Rhs { state, .. }
            | SolveError::EventValue { state, .. }
            | SolveError::InvalidAssign { state, .. }
            | SolveError::NonFiniteReinit { state, .. }
            | SolveError::EventIteration { state, .. }
            | SolveError::Chattering { state, .. }
            | SolveError::UnresolvedCrossing { state, .. }
            | SolveError::TooManyEvents { state, .. } => Some(state),
            SolveError::Input(_) => None,
        }
    }

    /// A message with the time and every state component named by `y_names`
    /// (components beyond `y_names` are printed as `y[i]`).
    pub fn describe(&self, y_names: &[String]) -> String {
        let headline = match self {
            SolveError::StepSizeTooSmall { time, step, .. } => {
                format!("step size {step:e} too small at t = {}", Number(*time))
            }
            SolveError::TooManySteps {
                time, max_steps, ..
            } => format!("gave up at t = {} after {max_steps} steps", Number(*time)),
            SolveError::NonFinite { time, .. } => {
                format!("state became NaN or infinite at t = {}", Number(*time))
            }
            SolveError::SingularIterationMatrix { time, step, .. } => format!(
                "the implicit solver's iteration matrix is singular at t = {} (last step \
                 tried: {step:e})",
                Number(*time)
            ),
            SolveError::NewtonDivergence { time, step, .. } => format!(
                "the implicit solver's Newton iteration does not converge at t = {} with the \
                 fixed step {step:e}",
                Number(*time)
            ),
            SolveError::Rhs { error, .. } => error.describe(y_names),
            SolveError::Input(error) => error.to_string(),
            SolveError::EventValue {
                event,
                what,
                value,
                time,
                ..
            } => format!(
                "event `{event}`: {} is {} at t = {} ({})",
                what.describe(),
                Number(*value),
                Number(*time),
                what.requirement()
            ),
            SolveError::InvalidAssign {
                event,
                variable,
                value,
                time,
                ..
            } => format!(
                "event `{event}` at t = {} assigns {} to `{variable}`, which cannot hold it",
                Number(*time),
                Number(*value)
            ),
            SolveError::NonFiniteReinit {
                event,
                y_index,
                value,
                time,
                ..
            } => format!(
                "event `{event}` at t = {} reinitializes {} to {value}",
                Number(*time),
                component_name(y_names, *y_index)
            ),
            SolveError::EventIteration {
                time,
                rounds,
                events,
                ..
            } => format!(
                "events keep triggering each other at t = {}: still firing after {rounds} \
                 rounds ({})",
                Number(*time),
                quoted_list(events)
            ),
            SolveError::Chattering {
                event,
                time,
                count,
                window,
                span,
                ..
            } => format!(
                "event `{event}` is chattering at t = {}: it fired {count} times within {} s \
                 (limit: {count} firings in {} s)",
                Number(*time),
                Number(*span),
                Number(*window)
            ),
            SolveError::UnresolvedCrossing {
                event,
                rearmed_at,
                time,
                step,
                ..
            } => format!(
                "event `{event}` cannot be located after t = {} s: its actions there sent the \
                 state back out of its condition, which holds again at t = {} s with no crossing \
                 in between that a step of {} s resolves (the excursion is below the solver's \
                 resolution, as in a Zeno run or a vanishing rebound)",
                Number(*rearmed_at),
                Number(*time),
                Number(*step)
            ),
            SolveError::TooManyEvents {
                limit,
                event,
                count,
                time,
                ..
            } => format!(
                "more than {limit} event firings by t = {}; `{event}` fired most often \
                 ({count} times)",
                Number(*time)
            ),
        };
        match self.state() {
            Some(state) => format!("{headline}; state: {}", format_state(state, y_names)),
            None => headline,
        }
    }
}

impl fmt::Display for SolveError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(&self.describe(&[]))
    }
}

impl std::error::Error for SolveError {}

impl From<InputError> for SolveError {
    fn from(error: InputError) -> Self {
        SolveError::Input(error)
    }
}

/// `` `a`, `b` `` for messages.
fn quoted_list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|name| format!("`{name}`")).collect();
    quoted.join(", ")
}

/// `name = value, ...` for every component of `state`.
pub fn format_state(state: &[f64], y_names: &[String]) -> String {
    let mut text = String::new();
    for (component_idx, value) in state.iter().enumerate() {
        if component_idx > 0 {
            text.push_str(", ");
        }
        text.push_str(&component_name(y_names, component_idx));
        text.push_str(" = ");
        text.push_str(&Number(*value).to_string());
    }
    text
}

fn component_name(y_names: &[String], component_idx: usize) -> String {
    match y_names.get(component_idx) {
        Some(name) => name.clone(),
        None => format!("y[{component_idx}]"),
    }
}

/// A number for summaries meant to be read at a glance: the shortest form that reads back
/// to the same value, in scientific notation from 1e6 up and below 1e-4, so that a long run
/// reads `1e11 s`, not `100000000000 s`.
pub struct Compact(pub f64);

impl fmt::Display for Compact {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
            write!(formatter, "{x:e}")
        } else {
            write!(formatter, "{x}")
        }
    }
}

/// A number for messages: plain decimals for everyday magnitudes, scientific notation for the
/// very small and very large, always the shortest form that reads back to the same value.
pub struct Number(pub f64);

impl fmt::Display for Number {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && x.is_finite() && !(1e-4..1e15).contains(&x.abs()) {
            write!(formatter, "{x:e}")
        } else {
            write!(formatter, "{x}")
        }
    }
}
