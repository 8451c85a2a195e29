//! ODE solvers for [`OdeSystem`]s.
//!
//! Every solver implements [`Solver`]: integrate from `t0` to `t_end` (forward only), hand each
//! output-grid time to an [`Observer`], and return [`Stats`], or a [`Failure`] holding the
//! error and the stats so far. Grid times passed before a failure have already reached the
//! observer, which is how a caller gets the partial trajectory.
//!
//! Two explicit methods exist so far: Dormand–Prince 5(4) ([`Dopri5`]), the default, and the
//! 8th-order Dormand–Prince 8(5,3) ([`Dop853`]) for tight tolerances. A stiff solver slots in
//! as another `Solver` and extends [`OdeSystem`] with a Jacobian.

mod config;
mod control;
mod dop853;
mod dop853_tableau;
mod dopri5;

pub use config::{AbsoluteTolerance, Config, MAX_OUTPUT_ROWS, MIN_RTOL, OutputGrid, StepSize};
pub use dop853::Dop853;
pub use dopri5::Dopri5;

use crate::error::{InputError, SolveError};
use crate::output::Observer;
use crate::system::OdeSystem;

/// An integrator of first-order systems.
///
/// Object safe, so callers can choose a solver at run time (`Box<dyn Solver>`).
pub trait Solver {
    /// Short lowercase name, e.g. `"dopri5"`.
    fn name(&self) -> &'static str;

    /// Integrate `system` from `(t0, y0)` to `t_end`, calling `observer` at every time of
    /// `config.output`. `t_end` itself is reached bitwise (the last step is shortened to it).
    fn integrate(
        &mut self,
        system: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        config: &Config,
        observer: &mut dyn Observer,
    ) -> Result<Stats, Box<Failure>>;
}

/// Work counters of one integration. Deterministic for a given problem and config, so tests
/// snapshot them to notice controller changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub n_accepted_steps: u64,
    pub n_rejected_steps: u64,
    /// Calls of [`OdeSystem::rhs`], including the starting-step heuristic's.
    pub n_rhs_evals: u64,
    /// Observer calls.
    pub n_output_points: u64,
}

impl Stats {
    pub fn n_step_attempts(&self) -> u64 {
        self.n_accepted_steps + self.n_rejected_steps
    }
}

/// An integration that stopped before `t_end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub error: SolveError,
    /// Work done up to the failure.
    pub stats: Stats,
}

/// Every check an explicit solver makes before its first evaluation, in order: the problem
/// (`check_problem`), the tolerances, the step size, and a finite `y0`. Returns the absolute
/// tolerance of each component.
pub(crate) fn checked_start(
    system: &dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    config: &Config,
) -> Result<Vec<f64>, SolveError> {
    check_problem(system, t0, y0, t_end)?;
    let atol = config.atol_per_component(y0.len())?;
    config.check_step_size()?;
    if y0.iter().any(|value| !value.is_finite()) {
        return Err(SolveError::NonFinite {
            time: t0,
            state: y0.to_vec(),
        });
    }
    Ok(atol)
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
