//! Choosing a solver: by name, or automatically by a stiffness test at the initial state.
//!
//! The test ([`auto`]) compares two step sizes an explicit method would face at `(t0, y0)`:
//!
//! - the **stability limit** `3.3 / ρ`, with `ρ` the spectral radius of `∂F/∂y` (the
//!   system's Jacobian, or differences of its right-hand side): Dormand–Prince 5(4) is stable
//!   for `hλ` within about 3.3 of the origin, so no explicit step can be longer, however smooth
//!   the solution;
//! - the **accuracy step**: the larger of the step Hairer's starting-step heuristic picks for
//!   the requested tolerances (what the solution's current rate of change allows) and
//!   `span · rtol^(1/5) / 20` (the step of a solution that varies on the scale of the run).
//!
//! The system counts as stiff — and Radau IIA is chosen — when the stability limit is at
//! least [`STIFFNESS_RATIO`] times shorter than the accuracy step *and* would force more than
//! [`MIN_STIFF_STEPS`] explicit steps over the run: then the explicit method wastes most of
//! its steps on stability, while below that count it is cheap whatever the ratio.
//!
//! The test sees only the initial state: a system that becomes stiff later (Robertson's
//! kinetics start with a Jacobian of norm 0.04) is taken as non-stiff.

use faer::Mat;

use super::control::{InitialStepInputs, initial_step};
use super::jacobian::JacobianEvaluator;
use super::{Config, Dop853, Dopri5, Radau5, Solver, Stats};
use crate::error::{Number, SolveError};
use crate::system::OdeSystem;

/// Dormand–Prince 5(4)'s stability interval on the negative real axis (≈ 3.3).
pub const EXPLICIT_STABILITY_BOUND: f64 = 3.3;
/// Stiff when the stability limit is at least this many times shorter than the accuracy step.
pub const STIFFNESS_RATIO: f64 = 10.0;
/// … and would cost more than this many explicit steps over the run.
pub const MIN_STIFF_STEPS: f64 = 1000.0;

/// The solvers there are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolverKind {
    Dopri5,
    Dop853,
    Radau5,
}

impl SolverKind {
    pub const ALL: [SolverKind; 3] = [SolverKind::Dopri5, SolverKind::Dop853, SolverKind::Radau5];

    /// The solver of a name: its own ([`SolverKind::name`]) or `explicit` (Dopri5).
    pub fn by_name(name: &str) -> Option<SolverKind> {
        match name {
            "dopri5" | "explicit" => Some(SolverKind::Dopri5),
            "dop853" => Some(SolverKind::Dop853),
            "radau5" => Some(SolverKind::Radau5),
            _ => None,
        }
    }

    /// The name [`Solver::name`] gives.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Dop853 => "dop853",
            SolverKind::Radau5 => "radau5",
        }
    }

    /// Whether the solver is implicit (evaluates Jacobians and factors matrices).
    pub fn is_implicit(self) -> bool {
        matches!(self, SolverKind::Radau5)
    }

    /// A new solver of this kind.
    pub fn make(self) -> Box<dyn Solver> {
        match self {
            SolverKind::Dopri5 => Box::new(Dopri5::new()),
            SolverKind::Dop853 => Box::new(Dop853::new()),
            SolverKind::Radau5 => Box::new(Radau5::new()),
        }
    }
}

/// What [`auto`] found, and its choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverChoice {
    pub kind: SolverKind,
    /// `ρ(∂F/∂y)` at the initial state, in 1/s.
    pub spectral_radius: f64,
    /// `3.3 / ρ` (infinite for `ρ = 0`).
    pub explicit_step_limit: f64,
    /// The step accuracy alone would allow an explicit method.
    pub accuracy_step: f64,
    /// `t_end - t0`.
    pub span: f64,
}

impl SolverChoice {
    pub fn is_stiff(&self) -> bool {
        self.kind == SolverKind::Radau5
    }

    /// One line for the user, e.g. `radau5 (stiff: spectral radius 3.2e4 1/s, explicit step
    /// limit 1.0e-4 s over a 10 s run)`.
    pub fn describe(&self) -> String {
        let verdict = if self.is_stiff() {
            "stiff"
        } else {
            "not stiff"
        };
        let limit = if self.explicit_step_limit.is_finite() {
            format!("{:.1e} s", self.explicit_step_limit)
        } else {
            "none".to_string()
        };
        format!(
            "{} ({verdict}: spectral radius {:.1e} 1/s, explicit step limit {limit} over a {} s \
             run)",
            self.kind.name(),
            self.spectral_radius,
            Number(self.span)
        )
    }
}

/// The stiffness test of the module doc at `(t0, y0)` for a run to `t_end` with `config`'s
/// tolerances. Costs one Jacobian (`n` evaluations when differenced), two evaluations of the
/// right-hand side and a dense eigenvalue computation; fails only when the system cannot be
/// evaluated at the initial state or `config` is invalid.
pub fn auto(
    system: &mut dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    config: &Config,
) -> Result<SolverChoice, SolveError> {
    super::check_problem(system, t0, y0, t_end)?;
    let n = y0.len();
    let atol = config.atol_per_component(n)?;
    let span = t_end - t0;
    let mut stats = Stats::default();
    let mut f0 = vec![0.0; n];
    system
        .rhs(t0, y0, &mut f0)
        .map_err(|error| SolveError::Rhs {
            error,
            state: y0.to_vec(),
        })?;
    let mut jac = vec![0.0; n * n];
    let mut evaluator = JacobianEvaluator::default();
    evaluator.resize(n);
    evaluator.evaluate(system, (t0, y0, &f0), &mut jac, &mut stats)?;
    let spectral_radius = spectral_radius(&jac, n);
    let explicit_step_limit = if spectral_radius > 0.0 {
        EXPLICIT_STABILITY_BOUND / spectral_radius
    } else {
        f64::INFINITY
    };

    let mut y_trial = vec![0.0; n];
    let mut f_trial = vec![0.0; n];
    let inputs = InitialStepInputs {
        t0,
        y0,
        f0: &f0,
        atol: &atol,
        rtol: config.rtol,
        h_max: f64::INFINITY,
        order: 5,
    };
    let heuristic = initial_step(system, &inputs, &mut y_trial, &mut f_trial).unwrap_or(0.0);
    let smooth = span * config.rtol.max(super::MIN_RTOL).powf(0.2) / 20.0;
    let accuracy_step = heuristic.max(smooth).min(span);

    let is_stiff = explicit_step_limit * STIFFNESS_RATIO <= accuracy_step
        && span / explicit_step_limit > MIN_STIFF_STEPS;
    Ok(SolverChoice {
        kind: if is_stiff {
            SolverKind::Radau5
        } else {
            SolverKind::Dopri5
        },
        spectral_radius,
        explicit_step_limit,
        accuracy_step,
        span,
    })
}

/// `max |λ|` over the eigenvalues of the row-major `n × n` matrix `jac`; the largest absolute
/// row sum (an upper bound) if the eigen-solver does not converge.
pub fn spectral_radius(jac: &[f64], n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let matrix = Mat::<f64>::from_fn(n, n, |row, col| jac[row * n + col]);
    match matrix.eigenvalues() {
        Ok(eigenvalues) => eigenvalues
            .iter()
            .map(|lambda| lambda.re.hypot(lambda.im))
            .fold(0.0, f64::max),
        Err(_) => (0..n)
            .map(|row| jac[row * n..(row + 1) * n].iter().map(|v| v.abs()).sum())
            .fold(0.0, f64::max),
    }
}
