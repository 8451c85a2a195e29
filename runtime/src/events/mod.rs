//! Events of a model's time diagram: how the driver detects, locates and fires them.
//!
//! A model ([`crate::model::Model`]) declares discrete variables (modes) and events
//! ([`crate::model::hybrid`]); the driver (the `integrate` module) runs them with these
//! semantics. This module sits between the steppers, whose dense output it reads
//! ([`crate::solvers::Solver`]), and the driver: it knows neither the driver nor the output.
//!
//! # Segments and instants
//!
//! Between two *event instants* the discrete values are constant and the state is integrated
//! as a smooth ODE: a *segment*. Segments are numbered from 0; the number goes up by one at
//! every instant at which at least one event fired. At an instant the driver records two rows
//! with the same time: the state just before (last row of segment `k`) and just after (first
//! row of segment `k + 1`). An output-grid time equal to the instant is not recorded
//! separately: the two rows stand for it. Grid times before the instant come from the dense
//! output of the step in which the instant was found; then the stepper restarts at the
//! instant from the state after the events' actions (the derivative there is evaluated anew,
//! the step-size proposal is kept).
//!
//! # Time events (`at`)
//!
//! The time slot is evaluated once, at the initial state (after the initial discrete values
//! are prepared). A time before `t0` or after `t_end` never fires; a time equal to `t0` fires
//! at the start; a non-finite time is [`SolveError::EventValue`]. Steps are limited so that
//! one lands on the event time bitwise: the event fires at exactly the time the slot holds.
//!
//! # After events (`after E + d`)
//!
//! Every firing of the referenced event `E` at time `t_E` schedules one occurrence at
//! `t_E + d` (the sum as computed in `f64`; the driver lands on it bitwise). The delay `d` is
//! evaluated with the values of `E`'s firing: at `E`'s instant, with the state and modes
//! *before* `E`'s actions (the same values `E`'s actions use). A negative or non-finite delay
//! is [`SolveError::EventValue`] naming the after event. Occurrences later than `t_end` are
//! dropped. Pending occurrences are ordered by (time, declaration index, scheduling order),
//! so simultaneous ones fire deterministically; an occurrence with delay 0 fires at the same
//! instant, in the next round (below), and an event that schedules itself with delay 0
//! therefore ends in [`SolveError::EventIteration`].
//!
//! # State events (`when`)
//!
//! With `g` the event's root function ([`crate::model::Model::eval_roots`]) and `H >= 0` its
//! hysteresis (0 without one), each state event is a small state machine evaluated at the
//! start, at every detection point and at every round of an instant:
//!
//! - **Rising** (`when a > b`): the *comparison* becomes true when `g > 0`, and once true it
//!   stays true until `g <= -H`. With `H = 0` the comparison is exactly `g > 0`.
//! - **Falling** (`when a < b`): mirrored — true when `g < 0`, false again once `g >= H`.
//! - The *condition* is `comparison && guard` (no guard: `guard = true`). The event fires on
//!   every false → true edge of the condition: when the comparison becomes true while the
//!   guard holds (cause [`Cause::State`]), or when the guard becomes true while the
//!   comparison holds (cause [`Cause::Guard`]). A crossing while the guard is false updates
//!   the comparison but does not fire.
//! - **Both** (`when a crosses b`): the event remembers the side of zero `g` was last on. It
//!   fires when `g` goes strictly to the other side (`g > 0` after the negative side, `g < 0`
//!   after the positive side) while the guard holds. After each such change of side (fired or
//!   not) it cannot change side again until `|g| >= H` on the new side; with `H = 0` it fires
//!   at every sign change. If `g` is exactly 0 at the start, the first strict sign fires. A
//!   guard becoming true never fires a `crosses` event by itself.
//! - At the start the comparison is evaluated as is (`g > 0` for Rising, `g < 0` for
//!   Falling, with no hysteresis). If the condition already holds at `t0` the event does not
//!   fire at `t0`; that is reported ([`EventCount::held_at_start`]), never silent.
//! - The guard and the hysteresis are evaluated at the start and after every round of an
//!   instant (the guard may depend on discrete values and parameters only, so it cannot
//!   change between instants). A guard is true when nonzero; a NaN guard, a NaN root value or
//!   a negative or non-finite hysteresis is [`SolveError::EventValue`].
//!
//! **Detection.** When the model has state events, after every accepted step the roots are
//! evaluated at three interior points of the step (`θ = 1/4, 1/2, 3/4`, from the dense
//! output) and at its end, together with each root's rate there (the sign of a one-sided
//! difference over `1e-7` of the step along the dense output). Between two adjacent points
//! where a root's rate has opposite signs, its turning point is located (to `1e-9` of the
//! step) and becomes a detection point of its own. The state machines advance through all
//! these points in time order.
//!
//! *Guarantee.* Between adjacent detection points every root function is monotone unless it
//! has two or more turning points there (its rate changes sign twice within a quarter step
//! or less), so a crossing — also the second of a double crossing inside one step, such as
//! a ball rising above the floor and falling back — is missed only (a) when some root turns
//! twice between adjacent detection points, or (b) when its excursion past zero is smaller
//! than what the turning point's location and the rate's difference resolve (about
//! `g''·(1e-7 h)²` for a step `h`), a grazing contact.
//!
//! *Re-arming after an instant.* A located state is inside the fired side by about the
//! travel over the final bracket (and the rounding of the state). After the actions of an
//! instant, a `when` event without hysteresis that fired there by a located crossing is
//! re-armed at once — its comparison false again, or (`crosses`) back on the side it came
//! from — when the state after the actions, still inside, moves outward along its
//! derivative (projected 64 location widths ahead, longer where that change rounds to
//! nothing): the actions reversed the motion the location found. So a `reinit` that
//! reverses a ball's velocity at the floor re-arms `when h < 0` for the next impact, however
//! short the next flight.
//!
//! **Location.** In the first subinterval where some event would fire, each such event's
//! crossing is located on the dense output by the Illinois method (regula falsi with
//! Illinois weighting, falling back to bisection when it stalls) until the bracket is at most
//! 1e-12 s wide, or four units in the last place of `t` where those are wider (beyond about
//! 1,100 s; 1.8e-12 s at an hour, 4.7e-10 s at 1e6 s). The event time is the bracket's right end, where the
//! condition already holds, and the state there is the dense output's. The earliest located
//! time wins; every event whose condition has an edge at that time fires there.
//!
//! # Firing, rounds and iteration
//!
//! At an instant events fire in rounds. The first round fires, in this order, the time and
//! after events due at the instant (in queue order: declaration order, then scheduling
//! order), then the state events with an edge there (declaration order). The events of a
//! round are determined when the round starts. Each firing event evaluates all its values
//! ([`crate::model::Model::eval_event_values`]) once, at the state and modes before its own
//! actions — so `reinit(v, -e * v)` sees the velocity before the impact — and then applies
//! its actions in order: `assign` sets a discrete variable (re-preparing the parameters once
//! per event, after its actions), `reinit` sets a state component, `stop` ends the run after
//! this round, `log` adds a line to the record and `warn` a warning (in
//! [`EventRecord::warnings`]; [`EventCount::warnings`] lists an event's warnings for the run's
//! summary). The next event of the round sees the updated
//! state and modes.
//!
//! After a round the guards, hysteresis and roots are evaluated at the new state and modes;
//! every state event whose condition now has an edge (from a `reinit` jump or a mode change)
//! fires in a further round, together with after events that came due at this instant. The
//! instant ends when a round fires nothing. Needing more than
//! [`crate::solvers::EventLimits::max_rounds`] rounds is [`SolveError::EventIteration`].
//!
//! An `assign` of a value the variable cannot hold ([`crate::model::hybrid::DiscreteVar::accepts`])
//! is [`SolveError::InvalidAssign`]; a `reinit` to a non-finite value is
//! [`SolveError::NonFiniteReinit`].
//!
//! # Stop
//!
//! An event with a `stop` action ends the run successfully at its instant, after the round it
//! fired in; the row after the instant is the last one, and the stop (event, time, reason) is
//! in [`EventSummary::stop`]. With several stops in one round the first one's reason is kept.
//!
//! # Chattering and runaway firing
//!
//! An event that fires at [`crate::solvers::EventLimits::chatter_count`] (`K`, default 50)
//! distinct instants within [`crate::solvers::EventLimits::chatter_window`] (`W`, default
//! `1e-6 · (t_end - t0)`) is [`SolveError::Chattering`]: a sliding mode or a Zeno run fails
//! after `K` firings instead of creeping on. (Repeated firings at one instant are the
//! iteration limit's business, not this one's.) More than
//! [`crate::solvers::EventLimits::max_firings`] firings in one run, all events together, is
//! [`SolveError::TooManyEvents`].
//!
//! # Records
//!
//! Every firing produces an [`EventRecord`], which the driver hands to
//! its observer (`Observer::event`); the run's result carries an [`EventSummary`]. A
//! run that fails keeps everything recorded before.

mod detect;
mod engine;
mod locate;
mod queue;
mod trigger;

pub(crate) use engine::{Detection, Events};

/// The work of the events of one run, part of the run's `Stats`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct EventCounts {
    /// Event firings.
    pub(crate) n_events: u64,
    /// Instants at which at least one event fired.
    pub(crate) n_event_instants: u64,
    /// Rounds of event iteration, over all instants.
    pub(crate) n_event_rounds: u64,
    /// Calls of [`crate::system::OdeSystem::eval_roots`].
    pub(crate) n_root_evals: u64,
    /// Calls of [`crate::system::OdeSystem::rhs`] (the re-arming test after an instant).
    pub(crate) n_rhs_evals: u64,
}

use crate::model::hybrid::Direction;

#[cfg(doc)]
use crate::error::SolveError;

/// Why an event fired.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// Its `at` time came.
    Time,
    /// Its delay after a firing of another event ran out.
    After {
        /// The event it follows (an index into the events).
        after: usize,
    },
    /// Its root function crossed zero in `direction` (Rising or Falling; a `crosses` event
    /// reports the direction of the actual crossing).
    State {
        /// The direction `g` crossed zero in.
        direction: Direction,
    },
    /// Its guard became true while its comparison held.
    Guard,
}

/// A value shown in the event log: a side of a state event's comparison as written.
#[derive(Clone, Debug, PartialEq)]
pub struct ShownValue {
    /// The expression as written.
    pub label: String,
    /// In `unit`.
    pub value: f64,
    /// Empty for dimensionless values.
    pub unit: String,
}

/// A `reinit` action as executed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReinitChange {
    /// The component of `y`.
    pub y_index: usize,
    /// The value before the reinit.
    pub before: f64,
    /// The value it was set to.
    pub after: f64,
}

/// One firing of one event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    /// 0 for the run's first firing, then counting up.
    pub seq: u64,
    /// The instant.
    pub time: f64,
    /// The round of the instant it fired in (1 for the first).
    pub round: u32,
    /// Index into the model's events.
    pub event: usize,
    /// The event's name.
    pub name: String,
    /// Why it fired.
    pub cause: Cause,
    /// The event's shown values ([`crate::model::hybrid::EventSpec::shown`]) at the instant,
    /// before its actions.
    pub shown: Vec<ShownValue>,
    /// The discrete values before and after this event's actions.
    pub discrete_before: Vec<f64>,
    pub discrete_after: Vec<f64>,
    /// Its `reinit` actions, in order.
    pub reinits: Vec<ReinitChange>,
    /// The texts of its `log` actions, in order.
    pub logs: Vec<String>,
    /// The texts of its `warn` actions, in order.
    pub warnings: Vec<String>,
    /// The reason of its `stop` action, if it has one.
    pub stop: Option<String>,
}

/// How often one event fired.
#[derive(Clone, Debug, PartialEq)]
pub struct EventCount {
    /// The event's name.
    pub name: String,
    /// A `when` event.
    pub is_state_event: bool,
    /// How often it fired.
    pub n_fired: u64,
    /// Time of the first and of the last firing (`None` if it never fired).
    pub first: Option<f64>,
    /// Time of the last firing.
    pub last: Option<f64>,
    /// A state event whose condition already held at the start, so it did not fire then.
    pub held_at_start: bool,
    /// The texts of the event's `warn` actions (empty for most events): a run reports every
    /// firing of such an event as a warning, even where it shows no per-event lines.
    pub warnings: Vec<String>,
}

/// The event that ended a run with `stop`.
#[derive(Clone, Debug, PartialEq)]
pub struct StopInfo {
    /// Index into the events.
    pub event: usize,
    /// The event's name.
    pub name: String,
    /// The instant the run ended at.
    pub time: f64,
    /// The `stop` action's text.
    pub reason: String,
}

/// The events of one run: counts per event (declaration order) and the stop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EventSummary {
    /// One entry per event, in declaration order.
    pub events: Vec<EventCount>,
    /// The event that ended the run, if one did.
    pub stop: Option<StopInfo>,
}

impl EventSummary {
    /// The `when` events that never fired (for a warning: the condition may be unreachable).
    pub fn never_fired_state_events(&self) -> impl Iterator<Item = &EventCount> {
        self.events
            .iter()
            .filter(|count| count.is_state_event && count.n_fired == 0)
    }

    /// The state events whose condition already held at the start.
    pub fn held_at_start(&self) -> impl Iterator<Item = &EventCount> {
        self.events.iter().filter(|count| count.held_at_start)
    }

    /// The events with `warn` actions that fired.
    pub fn fired_warnings(&self) -> impl Iterator<Item = &EventCount> {
        self.events
            .iter()
            .filter(|count| !count.warnings.is_empty() && count.n_fired > 0)
    }

    /// Firings of all events together.
    pub fn n_fired(&self) -> u64 {
        self.events.iter().map(|count| count.n_fired).sum()
    }
}
