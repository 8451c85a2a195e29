//! ODE solvers for [`OdeSystem`]s: steppers and the one driver that runs them.
//!
//! A solver is a *stepper* ([`Solver`]): it starts at a state, takes one accepted step at a
//! time (never beyond a limit the caller sets, landing on it bitwise when it reaches it), and
//! interpolates inside its last step with its dense output. Everything else is the driver's
//! ([`Solver::integrate`]): the output grid, landing on `t_end`, and the events of a model's
//! time diagram ([`crate::events`]). So every stepper gets the same output and event
//! semantics, and a new method only implements the stepping.
//!
//! A run returns an [`Outcome`] (work counters and the event summary), or a [`Failure`]
//! holding the error and the same counters up to it. Samples delivered before a failure have
//! already reached the [`Observer`], which is how a caller gets the partial trajectory.
//!
//! Two explicit methods: Dormand–Prince 5(4) ([`Dopri5`]), the default, and the 8th-order
//! Dormand–Prince 8(5,3) ([`Dop853`]) for tight tolerances; and one implicit method for stiff
//! systems, Radau IIA of order 5 ([`Radau5`]), which uses the Jacobian of the
//! [`OdeSystem`] (or differences it) and interpolates with its collocation polynomial.
//! [`select`] chooses among them by name or by a stiffness test at the initial state.

mod config;
mod control;
mod dop853;
mod dop853_tableau;
mod dopri5;
mod driver;
mod jacobian;
mod radau5;
mod radau5_matrices;
mod radau5_newton;
mod radau5_tableau;
pub mod select;

pub use config::{
    AbsoluteTolerance, ChatterWindow, Config, EventLimits, MAX_OUTPUT_ROWS, MIN_RTOL, OutputGrid,
    StepSize,
};
pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use radau5::{JACOBIAN_REUSE_RATE, Radau5};
pub use select::{SolverChoice, SolverKind};

pub(crate) use config::ResolvedEventLimits;

use crate::error::{InputError, SolveError};
use crate::events::EventSummary;
use crate::output::Observer;
use crate::system::OdeSystem;

/// A time stepper with dense output, and (provided) the integration of a whole run.
///
/// Object safe, so callers can choose a solver at run time (`Box<dyn Solver>`). The calls of a
/// run: [`Solver::reset`] once, [`Solver::start`] at the initial state and again after every
/// event instant that changed the state or the modes, and between starts any number of
/// [`Solver::step`]s, each followed by any number of [`Solver::interpolate`]s inside it.
pub trait Solver {
    /// Short lowercase name, e.g. `"dopri5"`.
    fn name(&self) -> &'static str;

    /// Prepare a run of a system of dimension `n`: check the tolerances and step-size
    /// options of `config` and size the buffers. Evaluates nothing; forgets any previous run.
    fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError>;

    /// Start (or restart) at `(t, y)`: evaluate what the method needs there (an explicit
    /// method: the derivative `F(t, y)`, its first stage). The first start of a run chooses
    /// the first step (configured, or by a heuristic that may evaluate once more); a restart
    /// keeps the current step-size proposal, so a state jump does not cost a new start-up.
    /// Evaluations are counted in `stats`.
    fn start(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), SolveError>;

    /// Take one accepted step from [`Solver::t`], ending at most at `t_limit` (which must be
    /// later than [`Solver::t`]). A step that would stop within 1 % of its length short of
    /// `t_limit` is stretched to end there, and a step that reaches `t_limit` ends on it
    /// bitwise. Rejected attempts are retried inside; the step budget
    /// ([`Config::max_steps`]) counts attempts over the whole run (`stats`).
    fn step(
        &mut self,
        system: &mut dyn OdeSystem,
        t_limit: f64,
        stats: &mut Stats,
    ) -> Result<(), SolveError>;

    /// Start of the last step (equal to [`Solver::t`] right after a start).
    fn t_prev(&self) -> f64;

    /// End of the last step: the time of [`Solver::y`].
    fn t(&self) -> f64;

    /// The state at [`Solver::t`].
    fn y(&self) -> &[f64];

    /// Write the dense output at `t ∈ [t_prev, t]` into `out`. `Ok(true)`: written.
    /// `Ok(false)`: the method could not build its interpolant (an evaluation it needs
    /// failed); it has withdrawn the step — counted as a rejection, back at
    /// [`Solver::t_prev`] with a smaller step proposal — and the caller takes the step again.
    /// Only the first interpolation after a step can withdraw it.
    fn interpolate(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        out: &mut [f64],
        stats: &mut Stats,
    ) -> Result<bool, SolveError>;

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
    ) -> RunResult {
        driver::run(self, system, (t0, t_end), y0, config, observer)
    }
}

/// What [`Solver::integrate`] returns.
pub type RunResult = Result<Outcome, Box<Failure>>;

/// Work counters of one integration. Deterministic for a given problem and config, so tests
/// snapshot them to notice controller changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub n_accepted_steps: u64,
    pub n_rejected_steps: u64,
    /// Calls of [`OdeSystem::rhs`], including the starting-step heuristic's and restarts',
    /// and those of finite-difference Jacobians.
    pub n_rhs_evals: u64,
    /// Observer calls ([`Observer::record`]).
    pub n_output_points: u64,
    /// Event firings.
    pub n_events: u64,
    /// Instants at which at least one event fired (each starts a new segment).
    pub n_event_instants: u64,
    /// Rounds of event iteration, over all instants.
    pub n_event_rounds: u64,
    /// Calls of [`OdeSystem::eval_roots`] (detection and location of state events).
    pub n_root_evals: u64,
    /// Restarts of the stepper after event instants.
    pub n_restarts: u64,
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

impl Stats {
    pub fn n_step_attempts(&self) -> u64 {
        self.n_accepted_steps + self.n_rejected_steps
    }

    /// Add the counters of another run (a Monte-Carlo sample's work cycles, a batch).
    pub fn add(&mut self, more: &Stats) {
        self.n_accepted_steps += more.n_accepted_steps;
        self.n_rejected_steps += more.n_rejected_steps;
        self.n_rhs_evals += more.n_rhs_evals;
        self.n_output_points += more.n_output_points;
        self.n_events += more.n_events;
        self.n_event_instants += more.n_event_instants;
        self.n_event_rounds += more.n_event_rounds;
        self.n_root_evals += more.n_root_evals;
        self.n_restarts += more.n_restarts;
        self.n_jacobian_evals += more.n_jacobian_evals;
        self.n_lu_decompositions += more.n_lu_decompositions;
        self.n_newton_iterations += more.n_newton_iterations;
    }
}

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

/// Checks common to all solvers, before any evaluation.
pub(crate) fn check_problem(
    system: &dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    t_end: f64,
) -> Result<(), InputError> {
    if y0.len() != system.n() {
        return Err(InputError::Length {
            what: "y0",
            expected: system.n(),
            found: y0.len(),
        });
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
        return Err(InputError::TimeSpan { t0, t_end });
    }
    Ok(())
}
