//! Stiff problems: emtm's Radau IIA against diffsol's BDF, and against emtm's own explicit
//! Dormand–Prince on the same problems.
//!
//! Three problems of the Bari test set for IVP solvers, written in emtm
//! (`tests/stiff/{robertson,hires,van_der_pol}.emtm`) and run with the tolerances and end
//! time of their `simulation` blocks (rtol = 1e-8 in all three):
//!
//! - diffsol's BDF (variable order, its Newton and LU), the right-hand sides and exact
//!   Jacobian–vector products written by hand as closures below;
//! - emtm: the model file compiled to JIT code with its symbolic Jacobian
//!   (`BuildOptions { jacobian: true }`) and integrated by [`Radau5`] through
//!   [`MechanicalSystem`], as a model's run is;
//! - [`Radau5`] on the runtime's hand-written Rust systems with exact Jacobians
//!   ([`emtm_runtime::test_models`]), which separates the solver's cost from the model's;
//! - [`Dopri5`] on the compiled model, for how many steps an explicit method needs. Robertson
//!   to 1e11 is out of its reach (its step stays at the stability limit, about 3e-4 s), so an
//!   explicit run has a step budget, and beyond it the steps to `t_end` are extrapolated.
//!
//! Each figure is the best wall time of N solves after a warm-up solve, repeated until the N
//! solves have taken at least [`MIN_SECONDS`] (a solve longer than that is timed once). Work
//! counters come from the warm-up solve (they are deterministic), the error is the worst
//! relative error of the end state against the test set's reference solution.
//!
//! `cargo bench --bench stiff` prints the table; under `cargo test --benches` every case runs
//! once, the explicit runs with a small step budget.

mod common;

use std::hint::black_box;
use std::time::Instant;

use diffsol::{
    NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Op,
    Vector,
};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::{System, Timings};
use emtm_runtime::error::SolveError;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::model::Model;
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid, Radau5, Solver};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use emtm_runtime::test_models::{Hires, Robertson, VanDerPol};

/// The least total time of the timed solves of one case, in seconds.
const MIN_SECONDS: f64 = 0.3;
/// Step attempts an explicit run may take (`cargo bench`; Van der Pol needs 1.2 million).
const EXPLICIT_BUDGET: u64 = 5_000_000;
/// The same under `cargo test --benches`, where the point is only that the code runs.
const EXPLICIT_BUDGET_QUICK: u64 = 20_000;
/// diffsol is also run with both tolerances divided by these, for a comparison at equal
/// accuracy.
const TIGHTER: [f64; 2] = [10.0, 100.0];
/// Van der Pol's ε, as in the model file.
const EPSILON: f64 = 1e-6;

/// Which problem: picks the closures and the hand-written system.
#[derive(Clone, Copy)]
enum Kind {
    Robertson,
    Hires,
    VanDerPol,
}

/// One stiff problem: the model file and what the comparison needs from it.
struct Problem {
    kind: Kind,
    name: &'static str,
    file: &'static str,
    source: &'static str,
    /// The model's state names in `y` order, checked against the compiled model (the
    /// reference and the closures use this order).
    y_names: &'static [&'static str],
    y0: &'static [f64],
    reference: &'static [f64],
}

const PROBLEMS: [Problem; 3] = [
    Problem {
        kind: Kind::Robertson,
        name: "Robertson",
        file: "robertson.emtm",
        source: include_str!("../tests/stiff/robertson.emtm"),
        y_names: &["y1", "y2", "y3"],
        y0: &Robertson::Y0,
        reference: &Robertson::REFERENCE,
    },
    Problem {
        kind: Kind::Hires,
        name: "HIRES",
        file: "hires.emtm",
        source: include_str!("../tests/stiff/hires.emtm"),
        y_names: &["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8"],
        y0: &Hires::Y0,
        reference: &Hires::REFERENCE,
    },
    Problem {
        kind: Kind::VanDerPol,
        name: "Van der Pol",
        file: "van_der_pol.emtm",
        source: include_str!("../tests/stiff/van_der_pol.emtm"),
        y_names: &["y1", "y2"],
        y0: &VanDerPol::Y0,
        reference: &VanDerPol::REFERENCE,
    },
];

/// End time and tolerances, from the model's `simulation` block.
#[derive(Clone, Copy)]
struct Settings {
    t_end: f64,
    rtol: f64,
    atol: f64,
}

impl Settings {
    fn of(system: &System) -> Settings {
        let simulation = &system.simulation;
        let missing = |what: &str| panic!("{}: the simulation block sets no {what}", system.name);
        Settings {
            t_end: simulation.t_end.unwrap_or_else(|| missing("t_end")),
            rtol: simulation.rtol.unwrap_or_else(|| missing("rtol")),
            atol: simulation.atol.unwrap_or_else(|| missing("atol")),
        }
    }

    /// A run to `t_end` recording `output`, with at most `max_steps` attempts.
    fn config(&self, output: OutputGrid, max_steps: u64) -> Config {
        Config {
            max_steps,
            ..Config::adaptive(self.rtol, self.atol, output)
        }
    }
}

/// What one solve did, in the units both libraries count.
#[derive(Clone, Copy, Default)]
struct Work {
    accepted: u64,
    /// Attempts that were thrown away: error-test failures and Newton failures.
    rejected: u64,
    rhs: u64,
    jacobians: u64,
    factorizations: u64,
}

impl Work {
    fn of(stats: &Stats) -> Work {
        Work {
            accepted: stats.n_accepted_steps,
            rejected: stats.n_rejected_steps,
            rhs: stats.n_rhs_evals,
            jacobians: stats.n_jacobian_evals,
            factorizations: stats.n_lu_decompositions,
        }
    }
}

/// A case's figures: best time per solve, the counters and end state of one solve.
struct Measured {
    seconds: f64,
    repetitions: u32,
    work: Work,
    y_end: Vec<f64>,
}

/// Time `solve`: one warm-up solve (which gives the counters), then the best of repeated
/// solves until they have taken [`MIN_SECONDS`], at least three. With `quick`, or when one
/// solve already takes that long, the warm-up solve is the measurement.
fn measure(quick: bool, mut solve: impl FnMut() -> (Work, Vec<f64>)) -> Measured {
    let start = Instant::now();
    let (work, y_end) = solve();
    let first = start.elapsed().as_secs_f64();
    if quick || first >= MIN_SECONDS {
        return Measured {
            seconds: first,
            repetitions: 1,
            work,
            y_end,
        };
    }
    let (mut seconds, mut repetitions) = (f64::INFINITY, 0);
    let timed = Instant::now();
    while repetitions < 3 || timed.elapsed().as_secs_f64() < MIN_SECONDS {
        let start = Instant::now();
        black_box(solve());
        seconds = seconds.min(start.elapsed().as_secs_f64());
        repetitions += 1;
    }
    Measured {
        seconds,
        repetitions,
        work,
        y_end,
    }
}

/// The worst relative error of `y` against `reference`.
fn worst_relative_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(value, exact)| ((value - exact) / exact).abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// diffsol

/// diffsol's BDF on `rhs` with the Jacobian–vector product `jacobian_times` from `y0`.
/// The problem is built once; each solve creates the solver (its initial step, its first
/// Jacobian) and steps to `t_end`, landing on it as a stop time.
fn diffsol_case<F, G>(
    quick: bool,
    settings: Settings,
    y0: &'static [f64],
    rhs: F,
    jacobian_times: G,
) -> Measured
where
    F: Fn(&[f64], &[f64], f64, &mut [f64]),
    G: Fn(&[f64], &[f64], f64, &[f64], &mut [f64]),
{
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(settings.rtol)
        .atol([settings.atol])
        .rhs_implicit(rhs, jacobian_times)
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(y0),
            y0.len(),
        )
        .build()
        .expect("a valid diffsol problem");
    // The default budget, 5000 steps, is too small for Van der Pol at tight tolerances.
    problem.ode_options.max_number_timesteps = 10_000_000;
    measure(quick, || {
        let before = problem.eqn.rhs().statistics();
        let mut solver = problem
            .bdf::<NalgebraLU<f64>>()
            .expect("diffsol's BDF starts");
        solver
            .set_stop_time(settings.t_end)
            .expect("t_end is after t0");
        while !matches!(
            solver.step().expect("diffsol's BDF step"),
            OdeSolverStopReason::TstopReached
        ) {}
        let after = problem.eqn.rhs().statistics();
        let stats = solver.get_statistics();
        let work = Work {
            accepted: stats.number_of_steps as u64,
            rejected: (stats.number_of_error_test_failures + stats.number_of_nonlinear_solver_fails)
                as u64,
            rhs: (after.number_of_calls - before.number_of_calls) as u64,
            jacobians: (after.number_of_matrix_evals - before.number_of_matrix_evals) as u64,
            factorizations: stats.number_of_linear_solver_setups as u64,
        };
        (work, solver.state().y.clone_as_vec())
    })
}

/// `y1' = -k1 y1 + k2 y2 y3`, `y2' = k1 y1 - k2 y2 y3 - k3 y2²`, `y3' = k3 y2²`.
fn robertson_rhs(y: &[f64], _p: &[f64], _t: f64, dy: &mut [f64]) {
    let (slow, middle, fast) = (0.04 * y[0], 1e4 * y[1] * y[2], 3e7 * y[1] * y[1]);
    dy[0] = -slow + middle;
    dy[1] = slow - middle - fast;
    dy[2] = fast;
}

/// Robertson's `J v`, `J = [[-k1, k2 y3, k2 y2], [k1, -k2 y3 - 2 k3 y2, -k2 y2], [0, 2 k3 y2, 0]]`.
fn robertson_jacobian_times(y: &[f64], _p: &[f64], _t: f64, v: &[f64], jv: &mut [f64]) {
    let slow = 0.04 * v[0];
    let middle = 1e4 * (y[2] * v[1] + y[1] * v[2]);
    let fast = 6e7 * y[1] * v[1];
    jv[0] = -slow + middle;
    jv[1] = slow - middle - fast;
    jv[2] = fast;
}

/// HIRES as in the model file (and `hires.f` of the test set).
fn hires_rhs(y: &[f64], _p: &[f64], _t: f64, dy: &mut [f64]) {
    let binding = 280.0 * y[5] * y[7];
    dy[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
    dy[1] = 1.71 * y[0] - 8.75 * y[1];
    dy[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
    dy[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
    dy[4] = -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6];
    dy[5] = -binding + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
    dy[6] = binding - 1.81 * y[6];
    dy[7] = -binding + 1.81 * y[6];
}

/// HIRES's `J v`: linear except for the binding term `280 y6 y8`, whose derivative is
/// `280 (y8 v6 + y6 v8)`.
fn hires_jacobian_times(y: &[f64], _p: &[f64], _t: f64, v: &[f64], jv: &mut [f64]) {
    let binding = 280.0 * (y[7] * v[5] + y[5] * v[7]);
    jv[0] = -1.71 * v[0] + 0.43 * v[1] + 8.32 * v[2];
    jv[1] = 1.71 * v[0] - 8.75 * v[1];
    jv[2] = -10.03 * v[2] + 0.43 * v[3] + 0.035 * v[4];
    jv[3] = 8.32 * v[1] + 1.71 * v[2] - 1.12 * v[3];
    jv[4] = -1.745 * v[4] + 0.43 * v[5] + 0.43 * v[6];
    jv[5] = -binding + 0.69 * v[3] + 1.71 * v[4] - 0.43 * v[5] + 0.69 * v[6];
    jv[6] = binding - 1.81 * v[6];
    jv[7] = -binding + 1.81 * v[6];
}

/// Van der Pol, `y1' = y2`, `y2' = ((1 - y1²) y2 - y1) / ε`.
fn van_der_pol_rhs(y: &[f64], _p: &[f64], _t: f64, dy: &mut [f64]) {
    dy[0] = y[1];
    dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / EPSILON;
}

/// Van der Pol's `J v`, `J = [[0, 1], [(-2 y1 y2 - 1) / ε, (1 - y1²) / ε]]`.
fn van_der_pol_jacobian_times(y: &[f64], _p: &[f64], _t: f64, v: &[f64], jv: &mut [f64]) {
    jv[0] = v[1];
    jv[1] = ((-2.0 * y[0] * y[1] - 1.0) * v[0] + (1.0 - y[0] * y[0]) * v[1]) / EPSILON;
}

/// The closures for `kind`: the right-hand side and the Jacobian–vector product.
type Closures = (
    fn(&[f64], &[f64], f64, &mut [f64]),
    fn(&[f64], &[f64], f64, &[f64], &mut [f64]),
);

fn closures(kind: Kind) -> Closures {
    match kind {
        Kind::Robertson => (robertson_rhs, robertson_jacobian_times),
        Kind::Hires => (hires_rhs, hires_jacobian_times),
        Kind::VanDerPol => (van_der_pol_rhs, van_der_pol_jacobian_times),
    }
}

/// The hand-written closures against the compiled model (right-hand side and Jacobian) at
/// `y = (0.1, 0.2, …)`, where no component vanishes, so a typo in either shows: they must
/// agree to 1e-12 of the largest entry (the same formulas, evaluated in another order).
fn check_closures_match_the_model(problem: &Problem, model: &CompiledModel) {
    let (rhs, jacobian_times) = closures(problem.kind);
    let n = problem.y0.len();
    let y: Vec<f64> = (1..=n).map(|i| 0.1 * i as f64).collect();
    let mut system = MechanicalSystem::new(model, &model.default_inputs()).expect("parameters");
    let (mut ours, mut theirs) = (vec![0.0; n], vec![0.0; n]);
    system.rhs(0.0, &y, &mut ours).expect("a regular state");
    rhs(&y, &[], 0.0, &mut theirs);
    let agree = |a: &[f64], b: &[f64]| {
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        a.iter().zip(b).all(|(a, b)| (a - b).abs() <= 1e-12 * scale)
    };
    assert!(
        agree(&ours, &theirs),
        "{}: rhs {ours:?} vs closure {theirs:?}",
        problem.name
    );
    let mut jacobian = vec![0.0; n * n];
    system
        .jacobian(0.0, &y, &mut jacobian)
        .expect("a regular state");
    let mut columns = vec![0.0; n * n];
    let mut unit = vec![0.0; n];
    for j in 0..n {
        unit.fill(0.0);
        unit[j] = 1.0;
        jacobian_times(&y, &[], 0.0, &unit, &mut theirs);
        for (i, value) in theirs.iter().enumerate() {
            columns[i * n + j] = *value;
        }
    }
    assert!(
        agree(&jacobian, &columns),
        "{}: Jacobian {jacobian:?} vs closure {columns:?}",
        problem.name
    );
}

fn diffsol_solve(quick: bool, problem: &Problem, settings: Settings) -> Measured {
    let (rhs, jacobian_times) = closures(problem.kind);
    diffsol_case(quick, settings, problem.y0, rhs, jacobian_times)
}

// ---------------------------------------------------------------------------------------------
// emtm

/// Keeps the last sample only, so the timing is the solver's and not a recorder's.
struct LastSample(Vec<f64>);

impl Observer for LastSample {
    fn record(&mut self, sample: &Sample<'_>) {
        self.0.copy_from_slice(sample.y);
    }
}

/// One run of `solver` on `system` to `t_end`, recording only `t_end`.
fn solve_system(
    solver: &mut dyn Solver,
    system: &mut dyn OdeSystem,
    y0: &[f64],
    settings: Settings,
) -> (Work, Vec<f64>) {
    let config = settings.config(OutputGrid::Times(vec![settings.t_end]), 10_000_000);
    let mut last = LastSample(vec![0.0; y0.len()]);
    let outcome = solver
        .integrate(system, 0.0, y0, settings.t_end, &config, &mut last)
        .unwrap_or_else(|failure| panic!("{} failed: {}", solver.name(), failure.error));
    (Work::of(&outcome.stats), last.0)
}

/// Radau5 on the compiled model, as `emtm run` integrates it.
fn radau5_compiled(quick: bool, model: &CompiledModel, settings: Settings) -> Measured {
    measure(quick, || {
        let mut system = MechanicalSystem::new(model, &model.default_inputs()).expect("parameters");
        let y0 = system.initial_state();
        solve_system(&mut Radau5::new(), &mut system, &y0, settings)
    })
}

/// Radau5 on the runtime's hand-written system for `problem`.
fn radau5_hand_written(quick: bool, problem: &Problem, settings: Settings) -> Measured {
    measure(quick, || {
        let mut solver = Radau5::new();
        match problem.kind {
            Kind::Robertson => solve_system(&mut solver, &mut Robertson, problem.y0, settings),
            Kind::Hires => solve_system(&mut solver, &mut Hires, problem.y0, settings),
            Kind::VanDerPol => solve_system(
                &mut solver,
                &mut VanDerPol { epsilon: EPSILON },
                problem.y0,
                settings,
            ),
        }
    })
}

/// An explicit run's figures: finished, or where its step budget ran out.
struct Explicit {
    seconds: f64,
    work: Work,
    /// `None` if it reached `t_end`; else the time reached.
    stopped_at: Option<f64>,
    /// Step attempts to `t_end`: counted, or extrapolated from the run's last steps.
    attempts_to_end: f64,
    y_end: Vec<f64>,
}

/// Remembers the time of the last accepted step and of the last step whose count was a
/// power of two: the second lies within the run's last half, so the two give the recent step
/// size without storing the steps.
struct StepWatch {
    y: Vec<f64>,
    count: u64,
    t_last: f64,
    count_mark: u64,
    t_mark: f64,
}

impl Observer for StepWatch {
    fn record(&mut self, sample: &Sample<'_>) {
        self.count += 1;
        self.t_last = sample.t;
        if self.count.is_power_of_two() {
            self.count_mark = self.count;
            self.t_mark = sample.t;
        }
        self.y.copy_from_slice(sample.y);
    }
}

/// Dopri5 on the compiled model with a step budget (timed once: it is only here for its step
/// count). A run that exhausts the budget is extrapolated to `t_end` at its recent step size.
/// For Robertson that is a lower bound: the step sits at the stability limit, which keeps
/// shrinking as y3 → 1 (the Jacobian's largest eigenvalue tends to about -k2 = -1e4).
fn dopri5_compiled(model: &CompiledModel, settings: Settings, budget: u64) -> Explicit {
    let mut system = MechanicalSystem::new(model, &model.default_inputs()).expect("parameters");
    let y0 = system.initial_state();
    let config = settings.config(OutputGrid::Steps, budget);
    let mut watch = StepWatch {
        y: vec![0.0; y0.len()],
        count: 0,
        t_last: 0.0,
        count_mark: 0,
        t_mark: 0.0,
    };
    let start = Instant::now();
    let result =
        Dopri5::new().integrate(&mut system, 0.0, &y0, settings.t_end, &config, &mut watch);
    let seconds = start.elapsed().as_secs_f64();
    match result {
        Ok(outcome) => Explicit {
            seconds,
            work: Work::of(&outcome.stats),
            stopped_at: None,
            attempts_to_end: outcome.stats.n_step_attempts() as f64,
            y_end: watch.y,
        },
        Err(failure) => {
            let SolveError::TooManySteps { time, .. } = failure.error else {
                panic!("dopri5 failed: {}", failure.error);
            };
            let stats = failure.stats;
            let recent_step =
                (watch.t_last - watch.t_mark) / (watch.count - watch.count_mark).max(1) as f64;
            let remaining_accepted = (settings.t_end - time) / recent_step;
            let attempts_per_accepted =
                stats.n_step_attempts() as f64 / stats.n_accepted_steps.max(1) as f64;
            Explicit {
                seconds,
                work: Work::of(&stats),
                stopped_at: Some(time),
                attempts_to_end: stats.n_step_attempts() as f64
                    + remaining_accepted * attempts_per_accepted,
                y_end: watch.y,
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The table

fn print_header() {
    println!(
        "  {:<34} {:>10} {:>5} {:>9} {:>7} {:>9} {:>6} {:>6} {:>9} {:>8}",
        "solver",
        "ms/solve",
        "reps",
        "steps",
        "rejected",
        "rhs",
        "jac",
        "LU",
        "max error",
        "/diffsol"
    );
}

fn print_row(name: &str, measured: &Measured, reference: &[f64], diffsol_seconds: f64) {
    let work = &measured.work;
    println!(
        "  {:<34} {:>10.4} {:>5} {:>9} {:>7} {:>9} {:>6} {:>6} {:>9.1e} {:>8.2}",
        name,
        measured.seconds * 1e3,
        measured.repetitions,
        work.accepted,
        work.rejected,
        work.rhs,
        work.jacobians,
        work.factorizations,
        worst_relative_error(&measured.y_end, reference),
        measured.seconds / diffsol_seconds
    );
}

fn print_explicit_row(explicit: &Explicit, reference: &[f64], radau5: &Work) {
    let work = &explicit.work;
    let implicit_attempts = (radau5.accepted + radau5.rejected) as f64;
    match explicit.stopped_at {
        None => {
            println!(
                "  {:<34} {:>10.4} {:>5} {:>9} {:>7} {:>9} {:>6} {:>6} {:>9.1e}",
                "emtm Dopri5 (JIT)",
                explicit.seconds * 1e3,
                1,
                work.accepted,
                work.rejected,
                work.rhs,
                "-",
                "-",
                worst_relative_error(&explicit.y_end, reference),
            );
            println!(
                "    explicit/implicit step attempts: {:.0}",
                explicit.attempts_to_end / implicit_attempts
            );
        }
        Some(time) => {
            println!(
                "  {:<34} {:>10.4} {:>5} {:>9} {:>7} {:>9}   did not finish: stopped at \
                 t = {time:.3e}",
                "emtm Dopri5 (JIT), step budget",
                explicit.seconds * 1e3,
                1,
                work.accepted,
                work.rejected,
                work.rhs,
            );
            println!(
                "    attempts to t_end extrapolated at the last step size: {:.1e}; \
                 explicit/implicit step attempts {:.1e}",
                explicit.attempts_to_end,
                explicit.attempts_to_end / implicit_attempts
            );
        }
    }
}

/// Radau5's time against the loosest diffsol run that is at least as accurate: BDF and
/// Radau IIA turn the same requested tolerance into different accuracies (Radau5 tightens it
/// internally, see [`Radau5`]), so equal tolerances alone would flatter diffsol.
fn print_equal_accuracy(
    radau5: &Measured,
    diffsol: &Measured,
    tighter: &[(f64, Measured)],
    reference: &[f64],
) {
    let target = worst_relative_error(&radau5.y_end, reference);
    let runs = std::iter::once((1.0, diffsol)).chain(tighter.iter().map(|(f, m)| (*f, m)));
    match runs
        .into_iter()
        .find(|(_, measured)| worst_relative_error(&measured.y_end, reference) <= target)
    {
        Some((factor, measured)) => println!(
            "    at equal accuracy (diffsol at tolerances / {factor}): emtm Radau5 (JIT) / diffsol \
             time {:.2}",
            radau5.seconds / measured.seconds
        ),
        None => println!(
            "    no diffsol run here is as accurate as Radau5 ({target:.1e}); the tightest: \
             emtm Radau5 (JIT) / diffsol time {:.2}",
            radau5.seconds / tighter.last().map_or(diffsol, |(_, m)| m).seconds
        ),
    }
}

fn compile(problem: &Problem) -> (System, CompiledModel) {
    let system = common::compile_system(problem.file, problem.source, &mut Timings::default());
    let model = CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
        .expect("code generation");
    assert!(
        model.has_jacobian(),
        "{}: no compiled Jacobian",
        problem.name
    );
    assert_eq!(
        model.y_names(),
        problem.y_names,
        "{}: the state order the closures and the reference assume",
        problem.name
    );
    let initial = MechanicalSystem::new(&model, &model.default_inputs())
        .expect("parameters")
        .initial_state();
    assert_eq!(
        initial, problem.y0,
        "{}: the initial state the closures use",
        problem.name
    );
    check_closures_match_the_model(problem, &model);
    (system, model)
}

fn main() {
    let quick = !std::env::args().any(|arg| arg == "--bench");
    let budget = if quick {
        EXPLICIT_BUDGET_QUICK
    } else {
        EXPLICIT_BUDGET
    };
    println!(
        "\nstiff problems: wall time per solve (best of `reps` after a warm-up), work of one \
         solve, worst relative error at t_end against the test set's reference"
    );
    for problem in &PROBLEMS {
        let (system, model) = compile(problem);
        let settings = Settings::of(&system);
        let diffsol = diffsol_solve(quick, problem, settings);
        let diffsol_tighter = TIGHTER.map(|factor| {
            let tighter = Settings {
                rtol: settings.rtol / factor,
                atol: settings.atol / factor,
                ..settings
            };
            (factor, diffsol_solve(quick, problem, tighter))
        });
        let compiled = radau5_compiled(quick, &model, settings);
        let hand_written = radau5_hand_written(quick, problem, settings);
        let explicit = dopri5_compiled(&model, settings, budget);
        println!(
            "\n{} ({}: {} states), t_end = {:e}, rtol = {:e}, atol = {:e}",
            problem.name,
            problem.file,
            problem.y0.len(),
            settings.t_end,
            settings.rtol,
            settings.atol
        );
        print_header();
        print_row(
            "diffsol BDF (closures, exact J)",
            &diffsol,
            problem.reference,
            diffsol.seconds,
        );
        for (factor, measured) in &diffsol_tighter {
            print_row(
                &format!("diffsol BDF, tolerances / {factor}"),
                measured,
                problem.reference,
                diffsol.seconds,
            );
        }
        print_row(
            "emtm Radau5 (JIT, compiled J)",
            &compiled,
            problem.reference,
            diffsol.seconds,
        );
        print_row(
            "emtm Radau5 (hand-written Rust, J)",
            &hand_written,
            problem.reference,
            diffsol.seconds,
        );
        print_explicit_row(&explicit, problem.reference, &compiled.work);
        print_equal_accuracy(&compiled, &diffsol, &diffsol_tighter, problem.reference);
    }
    ast4a(quick);
    bulldozer(quick);
}

/// The AST-4-A crane's two scenarios (`examples/ast4a_crane.emtm`) as `emtm run` integrates
/// them (rtol 1e-6, atol 1e-9, rows every 10 ms, ended by the `settled` event): Radau5 with
/// the compiled Jacobian, with a differenced one, and Dopri5.
fn ast4a(quick: bool) {
    const SOURCE: &str = include_str!("../examples/ast4a_crane.emtm");
    println!(
        "\nAST-4-A crane (examples/ast4a_crane.emtm): wall time per run (best of `reps`), work \
         of one run; ratios against Radau5 with the compiled Jacobian"
    );
    for scenario in ["Separate", "Joint"] {
        let mut timings = Timings::default();
        let system =
            common::compile_model("ast4a_crane.emtm", SOURCE, Some(scenario), &mut timings);
        let compile = |jacobian: bool| {
            let start = Instant::now();
            let model = CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian })
                .expect("code generation");
            (model, start.elapsed().as_secs_f64())
        };
        let (with_jacobian, seconds_with) = compile(true);
        let (without_jacobian, seconds_without) = compile(false);
        let t_end = system.simulation.t_end.expect("t_end");
        let config = Config::adaptive(1e-6, 1e-9, OutputGrid::Interval(0.01));
        let run = |model: &CompiledModel, make: fn() -> Box<dyn Solver>| {
            scenario_run(quick, scenario, model, make, t_end, &config)
        };
        let cases = [
            (
                "radau5, compiled J",
                run(&with_jacobian, || Box::new(Radau5::new())),
            ),
            (
                "radau5, differenced J",
                run(&without_jacobian, || Box::new(Radau5::new())),
            ),
            ("dopri5", run(&without_jacobian, || Box::new(Dopri5::new()))),
        ];
        println!(
            "\n{scenario}: {} states, compile {:.1} ms with the Jacobian, {:.1} ms without",
            with_jacobian.dims().n_y(),
            seconds_with * 1e3,
            seconds_without * 1e3
        );
        print_scenario_runs(&cases);
    }
}

/// One timed run of a compiled scenario to `t_end` (or its `stop` event, whose time is the
/// run's single "end state" entry).
fn scenario_run(
    quick: bool,
    scenario: &str,
    model: &CompiledModel,
    make: fn() -> Box<dyn Solver>,
    t_end: f64,
    config: &Config,
) -> Measured {
    measure(quick, || {
        let mut system = MechanicalSystem::new(model, &model.default_inputs()).expect("parameters");
        let y0 = system.initial_state();
        let mut last = LastSample(vec![0.0; y0.len()]);
        let outcome = make()
            .integrate(&mut system, 0.0, &y0, t_end, config, &mut last)
            .unwrap_or_else(|failure| panic!("{scenario} failed: {}", failure.error));
        let stop = outcome.events.stop.map_or(f64::NAN, |stop| stop.time);
        (Work::of(&outcome.stats), vec![stop])
    })
}

/// The table of a scenario's runs, with ratios against the first.
fn print_scenario_runs(cases: &[(&str, Measured)]) {
    println!(
        "  {:<24} {:>9} {:>5} {:>7} {:>6} {:>8} {:>6} {:>6} {:>9} {:>7}",
        "solver", "ms/run", "reps", "steps", "rej.", "rhs", "J", "LU", "ends at", "ratio"
    );
    let base = cases[0].1.seconds;
    for (name, measured) in cases {
        let work = &measured.work;
        println!(
            "  {name:<24} {:>9.3} {:>5} {:>7} {:>6} {:>8} {:>6} {:>6} {:>8.3}s {:>7.2}",
            measured.seconds * 1e3,
            measured.repetitions,
            work.accepted,
            work.rejected,
            work.rhs,
            work.jacobians,
            work.factorizations,
            measured.y_end[0],
            measured.seconds / base
        );
    }
}

/// The wheeled bulldozer of paper 002 (`examples/bulldozer.emtm`) in its four transmission
/// variants: compile time from text to JIT code (best of repeated compilations, with the stage
/// times of the fastest), and the wall time and work of one run through the four segments of
/// its time diagram (to the `full` event) under Radau5 with the compiled Jacobian and under
/// Dopri5, rtol 1e-6 and rows every 20 ms as `emtm run` integrates it.
fn bulldozer(quick: bool) {
    const SOURCE: &str = include_str!("../examples/bulldozer.emtm");
    println!(
        "\nwheeled bulldozer (examples/bulldozer.emtm): compile time text -> JIT (best of \
         `reps`), wall time per 4-segment run (best of `reps`), work of one run; ratios \
         against Radau5"
    );
    for variant in [
        "TorqueConverterDrive",
        "FluidCouplingDrive",
        "MechanicalDrive",
        "HydrostaticDrive",
    ] {
        let mut stages = Timings::default();
        let compile = |jacobian: bool, stages: &mut Timings| {
            let start = Instant::now();
            let system = common::compile_model("bulldozer.emtm", SOURCE, Some(variant), stages);
            let model = CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian })
                .expect("code generation");
            (system, model, start.elapsed().as_secs_f64())
        };
        let (system, with_jacobian, _) = compile(true, &mut stages);
        let mut best = [f64::INFINITY; 2];
        let mut repetitions = 0;
        let timed = Instant::now();
        while repetitions < 3 || (!quick && timed.elapsed().as_secs_f64() < MIN_SECONDS) {
            for (jacobian, best) in [true, false].into_iter().zip(&mut best) {
                let mut timings = Timings::default();
                let (_, model, seconds) = compile(jacobian, &mut timings);
                if seconds < *best {
                    *best = seconds;
                    if jacobian {
                        stages = Timings {
                            codegen: model.codegen_seconds,
                            ..timings
                        };
                    }
                }
                black_box(model);
            }
            repetitions += 1;
            if quick {
                break;
            }
        }
        let without_jacobian = compile(false, &mut Timings::default()).1;
        let t_end = system.simulation.t_end.expect("t_end");
        let config = Config::adaptive(1e-6, 1e-9, OutputGrid::Interval(0.02));
        let run = |model: &CompiledModel, make: fn() -> Box<dyn Solver>| {
            scenario_run(quick, variant, model, make, t_end, &config)
        };
        let cases = [
            (
                "radau5, compiled J",
                run(&with_jacobian, || Box::new(Radau5::new())),
            ),
            ("dopri5", run(&without_jacobian, || Box::new(Dopri5::new()))),
        ];
        println!(
            "\n{variant}: {} states; compile {:.1} ms with the Jacobian (parse {:.1}, lower {:.1}, \
             derive {:.1}, simplify {:.1}, codegen {:.1}), {:.1} ms without; best of {repetitions}",
            with_jacobian.dims().n_y(),
            best[0] * 1e3,
            stages.parse * 1e3,
            stages.lower * 1e3,
            stages.derive * 1e3,
            stages.simplify * 1e3,
            stages.codegen * 1e3,
            best[1] * 1e3,
        );
        print_scenario_runs(&cases);
    }
}
