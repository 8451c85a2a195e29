//! Choosing a solver: by name, or automatically by a stiffness test near the initial state.
//!
//! The test ([`auto`]) compares two step sizes an explicit method would face:
//!
//! - the **stability limit** `3.3 / ρ`, with `ρ` the largest spectral radius of `∂F/∂y` (the
//!   system's Jacobian, or differences of its right-hand side) at the initial state and along
//!   a short explicit trial from it: Dormand–Prince 5(4) is stable for `hλ` within about 3.3
//!   of the origin, so no explicit step can be longer, however smooth the solution;
//! - the **accuracy step**: the larger of the step Hairer's starting-step heuristic picks for
//!   the requested tolerances (what the solution's current rate of change allows) and
//!   `span · rtol^(1/5) / 20` (the step of a solution that varies on the scale of the run).
//!
//! The system counts as stiff — and Radau IIA is chosen — when the stability limit is at
//! least [`STIFFNESS_RATIO`] times shorter than the accuracy step *and* would force more than
//! [`MIN_STIFF_STEPS`] explicit steps over the run: then the explicit method wastes most of
//! its steps on stability, while below that count it is cheap whatever the ratio.
//!
//! The trial: up to [`TRIAL_STEPS`] accepted Dormand–Prince 5(4) steps from the initial state
//! with the run's tolerances, the Jacobian probed after steps 1, 2, 4, … and the last. It
//! ends early at the first sign change of a root function, since an event could change the
//! dynamics there and the trial does not fire events. So a stiffness that builds up at once
//! is seen: Robertson's kinetics start with eigenvalues 0, 0 and -0.04 (the intermediate
//! species is absent), yet within a millisecond it reaches its quasi-steady level and the
//! Jacobian a spectral radius of about 2e3 1/s. A system that becomes stiff only later in
//! the run (a contact that engages after seconds) is still taken as non-stiff.

use faer::Mat;

use super::control::{InitialStepInputs, initial_step};
use super::jacobian::JacobianEvaluator;
use super::state::StepCounts;
use super::{Config, Dop853, Dopri5, Radau5, Solver, Tsit5, Vern7};
use crate::error::{Compact, SolveError};
use crate::system::OdeSystem;

/// Dormand–Prince 5(4)'s stability interval on the negative real axis (≈ 3.3).
pub const EXPLICIT_STABILITY_BOUND: f64 = 3.3;
/// Stiff when the stability limit is at least this many times shorter than the accuracy step.
pub const STIFFNESS_RATIO: f64 = 10.0;
/// … and would cost more than this many explicit steps over the run.
pub const MIN_STIFF_STEPS: f64 = 1000.0;
/// Accepted steps of the explicit trial along which the Jacobian is probed.
pub const TRIAL_STEPS: u64 = 200;
/// The description names where the largest spectral radius was found only when it exceeds
/// the initial state's by more than this factor (differenced Jacobians vary a little).
const NOTABLE_INCREASE: f64 = 1.1;

/// The loosest relative tolerance at which [`explicit_for`] still picks Tsitouras 5(4);
/// tighter runs get DOP853.
pub const TSIT5_MIN_RTOL: f64 = 1e-7;

/// The explicit pair for a run at relative tolerance `rtol` when the choice is left to emtm
/// (`--solver explicit`): Tsitouras 5(4) for `rtol ≥ 1e-7`, DOP853 below. In the
/// work–precision table of `benches/peers.rs` (the crane, 5 s) these are the fastest of the
/// explicit pairs at equal accuracy on either side of the threshold: at 1e-6 Tsit5 takes as
/// many steps as DOPRI5 for half its error, while at 1e-8 and 1e-10 DOP853's eighth order
/// beats both 5(4) pairs and Verner's 7(6) (whose interpolant also costs more per output row).
pub fn explicit_for(rtol: f64) -> SolverKind {
    if rtol >= TSIT5_MIN_RTOL {
        SolverKind::Tsit5
    } else {
        SolverKind::Dop853
    }
}

/// The solvers there are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolverKind {
    Dopri5,
    Tsit5,
    Vern7,
    Dop853,
    Radau5,
}

impl SolverKind {
    pub const ALL: [SolverKind; 5] = [
        SolverKind::Dopri5,
        SolverKind::Tsit5,
        SolverKind::Vern7,
        SolverKind::Dop853,
        SolverKind::Radau5,
    ];

    /// The solver of its own name ([`SolverKind::name`]). `explicit` names no solver: it is
    /// a choice by tolerance ([`explicit_for`]), made before a solver exists.
    pub fn by_name(name: &str) -> Option<SolverKind> {
        match name {
            "dopri5" => Some(SolverKind::Dopri5),
            "tsit5" => Some(SolverKind::Tsit5),
            "vern7" => Some(SolverKind::Vern7),
            "dop853" => Some(SolverKind::Dop853),
            "radau5" => Some(SolverKind::Radau5),
            _ => None,
        }
    }

    /// The name [`Solver::name`] gives.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Tsit5 => "tsit5",
            SolverKind::Vern7 => "vern7",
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
            SolverKind::Tsit5 => Box::new(Tsit5::new()),
            SolverKind::Vern7 => Box::new(Vern7::new()),
            SolverKind::Dop853 => Box::new(Dop853::new()),
            SolverKind::Radau5 => Box::new(Radau5::new()),
        }
    }
}

/// What [`auto`] found, and its choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverChoice {
    pub kind: SolverKind,
    /// The largest `ρ(∂F/∂y)` found, at the initial state or along the trial, in 1/s.
    pub spectral_radius: f64,
    /// Where it was found.
    pub spectral_radius_time: f64,
    /// `ρ(∂F/∂y)` at the initial state.
    pub initial_spectral_radius: f64,
    /// `t0` and the time the trial reached (equal if it took no step).
    pub trial: (f64, f64),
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
    /// limit 1.0e-4 s over a 10 s run)`, or where the trial found a larger spectral radius
    /// than the initial state has: `radau5 (stiff: spectral radius 2.2e3 1/s at t = 0.0012 s
    /// (4.0e-2 1/s at the start); explicit step limit 1.5e-3 s over a 1e11 s run)`.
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
        let radius = format!("spectral radius {:.1e} 1/s", self.spectral_radius);
        let found = if self.spectral_radius > NOTABLE_INCREASE * self.initial_spectral_radius {
            format!(
                "{radius} at t = {} s ({:.1e} 1/s at the start);",
                Compact(two_digits(self.spectral_radius_time)),
                self.initial_spectral_radius
            )
        } else {
            format!("{radius},")
        };
        format!(
            "{} ({verdict}: {found} explicit step limit {limit} over a {} s run)",
            self.kind.name(),
            Compact(self.span)
        )
    }
}

/// `x` rounded to two significant digits, for a number that is only indicative.
fn two_digits(x: f64) -> f64 {
    format!("{x:.1e}").parse().unwrap_or(x)
}

/// The stiffness test of the module doc from `(t0, y0)` for a run to `t_end` with `config`'s
/// tolerances. Costs at most [`TRIAL_STEPS`] explicit steps (7 evaluations each) and ten
/// Jacobians (`n` evaluations each when differenced) with their dense eigenvalues; fails only
/// when the system cannot be evaluated at the initial state or `config` is invalid. A trial
/// that cannot go on (a failed step or evaluation) ends there, its probes so far counting.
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
    let mut counts = StepCounts::default();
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
    evaluator.evaluate(system, (t0, y0, &f0), &mut jac, &mut counts)?;
    let initial_spectral_radius = spectral_radius(&jac, n);
    let probe = probe_along_trial(
        system,
        (t0, y0, t_end),
        config,
        (&mut evaluator, &mut jac),
        initial_spectral_radius,
    );
    let spectral_radius = probe.spectral_radius;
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
        spectral_radius_time: probe.time,
        initial_spectral_radius,
        trial: (t0, probe.trial_end),
        explicit_step_limit,
        accuracy_step,
        span,
    })
}

/// The largest spectral radius along the trial, and where.
struct Probe {
    spectral_radius: f64,
    time: f64,
    trial_end: f64,
}

/// Take the trial of the module doc from `(t0, y0)` towards `t_end` and probe the Jacobian
/// along it; `initial` is the spectral radius at `t0`.
fn probe_along_trial(
    system: &mut dyn OdeSystem,
    (t0, y0, t_end): (f64, &[f64], f64),
    config: &Config,
    (evaluator, jac): (&mut JacobianEvaluator, &mut [f64]),
    initial: f64,
) -> Probe {
    let mut probe = Probe {
        spectral_radius: initial,
        time: t0,
        trial_end: t0,
    };
    let n = y0.len();
    let mut trial_config = config.clone();
    trial_config.max_steps = 4 * TRIAL_STEPS;
    let mut stepper = Dopri5::new();
    let mut counts = StepCounts::default();
    if stepper.reset(&trial_config, n).is_err() || stepper.start(system, t0, y0).is_err() {
        return probe;
    }
    let n_roots = system.n_roots();
    let mut roots_at_start = vec![0.0; n_roots];
    let mut roots = vec![0.0; n_roots];
    system.eval_roots(t0, y0, &mut roots_at_start);
    let mut y = vec![0.0; n];
    let mut f = vec![0.0; n];
    for step in 1..=TRIAL_STEPS {
        if stepper.t() >= t_end || stepper.step(system, t_end).is_err() {
            break;
        }
        let t = stepper.t();
        y.copy_from_slice(stepper.y());
        system.eval_roots(t, &y, &mut roots);
        let crossed = roots_at_start
            .iter()
            .zip(&roots)
            .any(|(a, b)| a.signum() != b.signum() || b.is_nan());
        if crossed {
            break;
        }
        probe.trial_end = t;
        if !(step.is_power_of_two() || step == TRIAL_STEPS || t >= t_end) {
            continue;
        }
        let evaluated = system.rhs(t, &y, &mut f).is_ok()
            && evaluator
                .evaluate(system, (t, &y, &f), jac, &mut counts)
                .is_ok();
        if !evaluated {
            break;
        }
        let radius = spectral_radius(jac, n);
        if radius > probe.spectral_radius {
            probe.spectral_radius = radius;
            probe.time = t;
        }
    }
    probe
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
