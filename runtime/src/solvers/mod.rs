//! ODE steppers for [`OdeSystem`]s, and what they share.
//!
//! A solver is a *stepper* ([`Solver`]): it starts at a state, takes one accepted step at a
//! time (never beyond a limit the caller sets, landing on it bitwise when it reaches it), and
//! interpolates inside its last step with its dense output. Everything else — the output
//! grid, landing on `t_end`, the events of a model's time diagram — is the driver's
//! (the `integrate` module), which sits above the steppers and the events; so every
//! stepper gets the same output and event semantics, and a new method only implements the
//! stepping. Nothing here knows the driver, the events or the output.
//!
//! What the steppers share: the bookkeeping of the current step, attempts, acceptance and
//! rejection (`state.rs`: [`StepCounts`] among it), and one step-size controller,
//! configured per method (`control.rs`).
//!
//! Four explicit methods: Dormand–Prince 5(4) ([`Dopri5`]), the default, Tsitouras 5(4)
//! ([`Tsit5`]), Verner's 7(6) ([`Vern7`]) and the 8th-order Dormand–Prince 8(5,3)
//! ([`Dop853`]) for tight tolerances (Tsit5 and Vern7 run on the stepper of tableau-given
//! pairs, `explicit_rk.rs`); and one implicit method for stiff
//! systems, Radau IIA of order 5 ([`Radau5`]), which uses the Jacobian of the
//! [`OdeSystem`] (or differences it) and interpolates with its collocation polynomial.
//! [`select`] chooses among them by name or by a stiffness test at the initial state.

mod config;
mod control;
mod dop853;
mod dop853_tableau;
mod dopri5;
mod explicit_rk;
mod jacobian;
mod radau5;
mod radau5_matrices;
mod radau5_newton;
mod radau5_tableau;
pub mod select;
mod state;
mod tsit5;
mod vern7;
mod vern7_tableau;

pub use config::{
    AbsoluteTolerance, ChatterWindow, Config, DEFAULT_MAX_STEPS, EventLimits, MAX_OUTPUT_ROWS,
    MIN_RTOL, OutputGrid, StepSize,
};
pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use radau5::{JACOBIAN_REUSE_RATE, Radau5};
pub use select::{SolverChoice, SolverKind};
pub use tsit5::Tsit5;
pub use vern7::Vern7;

pub use state::StepCounts;

pub(crate) use config::ResolvedEventLimits;

use crate::error::{InputError, SolveError};
use crate::system::OdeSystem;

/// A time stepper with dense output.
///
/// Object safe, so callers can choose a solver at run time (`Box<dyn Solver>`); the driver
/// (`integrate::Integrate`) runs any of them. The calls of a run: [`Solver::reset`]
/// once, [`Solver::start`] at the initial state and again after every event instant that
/// changed the state or the modes, and between starts any number of [`Solver::step`]s, each
/// followed by any number of [`Solver::interpolate`]s inside it. The stepper counts its own
/// work ([`Solver::counts`]).
pub trait Solver {
    /// Short lowercase name, e.g. `"dopri5"`.
    fn name(&self) -> &'static str;

    /// Prepare a run of a system of dimension `n`: zero the counts, check the tolerances and
    /// step-size options of `config` and size the buffers. Evaluates nothing; forgets any
    /// previous run.
    fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError>;

    /// Start (or restart) at `(t, y)`: evaluate what the method needs there (an explicit
    /// method: the derivative `F(t, y)`, its first stage). The first start of a run chooses
    /// the first step (configured, or by a heuristic that may evaluate once more); a restart
    /// keeps the current step-size proposal, so a state jump does not cost a new start-up.
    fn start(&mut self, system: &mut dyn OdeSystem, t: f64, y: &[f64]) -> Result<(), SolveError>;

    /// Take one accepted step from [`Solver::t`], ending at most at `t_limit` (which must be
    /// later than [`Solver::t`]). A step that would stop within 1 % of its length short of
    /// `t_limit` is stretched to end there, and a step that reaches `t_limit` ends on it
    /// bitwise. Rejected attempts are retried inside; the step budget
    /// ([`Config::max_steps`]) counts attempts over the whole run.
    fn step(&mut self, system: &mut dyn OdeSystem, t_limit: f64) -> Result<(), SolveError>;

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
    ) -> Result<bool, SolveError>;

    /// The work since the last [`Solver::reset`].
    fn counts(&self) -> StepCounts;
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
