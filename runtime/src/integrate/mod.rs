//! Integrating a whole run: the one driver every stepper runs under, what it hands its
//! results to, and what a run returns.
//!
//! The driver ([`Integrate::integrate`]) sits above the steppers ([`crate::solvers`]) and the
//! events ([`crate::events`]): it takes the steps, delivers the output grid (interior times
//! from the stepper's dense output), lands on `t_end`, and runs the events of the system's
//! time diagram — detection after each step, the two rows and the rounds of every event
//! instant, and the restart after it. The samples and event records go to an [`Observer`].
//!
//! A run returns an [`Outcome`] (the work counters, [`Stats`], and the event summary), or a
//! [`Failure`] holding the error and the same counters up to it. Samples delivered before a
//! failure have already reached the observer, which is how a caller gets the partial
//! trajectory.

mod driver;
mod grid;
mod observer;
mod stats;

pub use observer::{Observer, Sample};
pub use stats::Stats;

use crate::error::SolveError;
use crate::events::EventSummary;
use crate::solvers::{Config, Solver};
use crate::system::OdeSystem;

/// The integration of a whole run with a stepper: every [`Solver`] has it.
pub trait Integrate {
    /// Integrate `system` from `(t0, y0)` to `t_end`, handing the samples of `config.output`
    /// and the rows and records of every event instant to `observer`. `t_end` itself is
    /// reached bitwise. See [`crate::events`] for the event semantics.
    fn integrate(
        &mut self,
        system: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        config: &Config,
        observer: &mut dyn Observer,
    ) -> RunResult;
}

impl<S: Solver + ?Sized> Integrate for S {
    fn integrate(
        &mut self,
        system: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        config: &Config,
        observer: &mut dyn Observer,
    ) -> RunResult {
        driver::run(self, system, (t0, t_end), y0, config, observer)
    }
}

/// What [`Integrate::integrate`] returns.
pub type RunResult = Result<Outcome, Box<Failure>>;

/// A run that reached `t_end` or was ended by an event's `stop`.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub stats: Stats,
    /// Per-event counts, conditions that held at the start, and the stop, if any.
    pub events: EventSummary,
}

/// An integration that stopped before `t_end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub error: SolveError,
    /// Work done up to the failure.
    pub stats: Stats,
    /// The events up to the failure.
    pub events: EventSummary,
}

impl Failure {
    /// A failure before anything ran (bad input).
    pub fn before_start(error: SolveError) -> Self {
        Failure {
            error,
            stats: Stats::default(),
            events: EventSummary::default(),
        }
    }
}
