//! emtm's solvers against diffsol's on the same right-hand sides: a work–precision table.
//!
//! Models and what runs on them:
//!
//! - the loader crane (`examples/crane.emtm`, 5 s), its right-hand side once compiled to JIT
//!   code and once the hand-written Rust crane (`tests/hand_crane`), both through
//!   [`MechanicalSystem`] as `emtm run` evaluates a model: emtm's explicit pairs against
//!   diffsol's Tsitouras 5(4) (`tsit45`), the closures calling the very same
//!   `MechanicalSystem::rhs`;
//! - the stiff test problems of `benches/stiff.rs` (Robertson, HIRES, Van der Pol), compiled
//!   with their symbolic Jacobian: emtm's Radau5 against diffsol's BDF, whose closures call the
//!   compiled right-hand side and Jacobian (`J v` from the compiled `J`, evaluated once per
//!   state).
//!
//! Tolerances: the crane at rtol = atol = 1e-6, 1e-8, 1e-10. The stiff problems at rtol =
//! 1e-6, 1e-8, 1e-10 with atol scaled as in their model files (atol/rtol = 1e-6 for
//! Robertson, 1e-4 for HIRES, 1 for Van der Pol): at atol = 1e-6 Robertson's y1 and y2
//! (about 2e-8 and 8e-14 at the end) would be pure noise. The peer also runs at the tolerances
//! between and two decades beyond, so that its work–precision curve brackets emtm's errors.
//!
//! Errors are those of the end state: for the crane the worst `|y - ref| / (1 + |ref|)` (a
//! relative error for the pressures, an absolute one for angles and rates near zero) against
//! emtm's DOP853 at rtol = atol = 1e-13, whose own error the table states (its difference from
//! DOP853 at 1e-12); for the stiff problems the worst relative error against the test set's
//! reference solution (as `benches/stiff.rs`).
//!
//! Timing: every solve of a model runs once per round, the rounds interleaving all solvers
//! and tolerances so that they see the same machine load; the figure is the median over
//! [`ROUNDS`] rounds after a warm-up round. A solve includes creating the solver (diffsol's
//! initial step, emtm's reset and start), not building the problem or compiling the model.
//!
//! The crane's rows `explicit=…` are what `--solver explicit` runs at that tolerance
//! (`select::explicit_for`). Columns: `time/peer` and `error/peer` compare with the peer at
//! the same tolerance; `@ equal err` divides by the peer's time interpolated (log–log,
//! between the two peer runs whose errors bracket emtm's) at emtm's error: below 1, emtm
//! reaches that accuracy faster.
//!
//! `cargo bench --bench peers` prints the table; under `cargo test --benches` every solve runs
//! once.

mod common;
#[path = "../tests/hand_crane/mod.rs"]
mod hand_crane;

use std::cell::RefCell;
use std::hint::black_box;
use std::time::Instant;

use diffsol::{
    NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Op,
    Vector,
};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::Timings;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::model::Model;
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::solvers::{Config, OutputGrid, SolverKind, select};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use emtm_runtime::test_models::{Hires, Robertson, VanDerPol};
use hand_crane::HandCrane;

/// Timed rounds after the warm-up round (`cargo bench`).
const ROUNDS: usize = 51;
/// The tolerances of the table.
const TOLERANCES: [f64; 3] = [1e-6, 1e-8, 1e-10];
/// The peer's tolerances: the table's, those between, and two decades beyond either end.
const PEER_TOLERANCES: [f64; 9] = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12];
/// The crane's reference run, and the looser run that estimates the reference's own error.
const REFERENCE_TOLERANCE: f64 = 1e-13;
const REFERENCE_CHECK_TOLERANCE: f64 = 1e-12;
const CRANE_T_END: f64 = 5.0;
const CRANE_SOURCE: &str = include_str!("../examples/crane.emtm");

/// What one solve did and where it ended.
#[derive(Clone, Default)]
struct Run {
    steps: u64,
    rejected: u64,
    rhs: u64,
    y_end: Vec<f64>,
}

impl Run {
    fn of(stats: &Stats, y_end: Vec<f64>) -> Run {
        Run {
            steps: stats.n_accepted_steps,
            rejected: stats.n_rejected_steps,
            rhs: stats.n_rhs_evals,
            y_end,
        }
    }
}

/// One solver at one tolerance: how to solve, and what was measured.
struct Case<'a> {
    solver: String,
    tolerance: f64,
    is_peer: bool,
    solve: Box<dyn FnMut() -> Run + 'a>,
    seconds: Vec<f64>,
    run: Run,
}

impl<'a> Case<'a> {
    fn new(solver: &str, tolerance: f64, is_peer: bool, solve: impl FnMut() -> Run + 'a) -> Self {
        Case {
            solver: solver.to_string(),
            tolerance,
            is_peer,
            solve: Box::new(solve),
            seconds: Vec::new(),
            run: Run::default(),
        }
    }

    fn median_seconds(&self) -> f64 {
        let mut sorted = self.seconds.clone();
        sorted.sort_by(f64::total_cmp);
        sorted[sorted.len() / 2]
    }
}

/// The warm-up round (which gives each case's counters and end state), then `rounds` timed
/// rounds, each solving every case once in order.
fn measure(cases: &mut [Case<'_>], rounds: usize) {
    for case in cases.iter_mut() {
        let start = Instant::now();
        case.run = (case.solve)();
        case.seconds = vec![start.elapsed().as_secs_f64()];
    }
    if rounds == 0 {
        return;
    }
    for case in cases.iter_mut() {
        case.seconds.clear();
    }
    for _ in 0..rounds {
        for case in cases.iter_mut() {
            let start = Instant::now();
            black_box((case.solve)());
            case.seconds.push(start.elapsed().as_secs_f64());
        }
    }
}

/// Keeps the last sample only, so the timing is the solver's and not a recorder's.
struct LastSample(Vec<f64>);

impl Observer for LastSample {
    fn record(&mut self, sample: &Sample<'_>) {
        self.0.copy_from_slice(sample.y);
    }
}

/// An emtm run of `kind` on `system` from `y0` to `t_end`, recording only the end.
fn emtm_solve(
    kind: SolverKind,
    system: &mut dyn OdeSystem,
    y0: &[f64],
    t_end: f64,
    (rtol, atol): (f64, f64),
) -> Run {
    let config = Config::adaptive(rtol, atol, OutputGrid::Times(vec![t_end]));
    let mut last = LastSample(vec![0.0; y0.len()]);
    let outcome = kind
        .make()
        .integrate(system, 0.0, y0, t_end, &config, &mut last)
        .unwrap_or_else(|failure| panic!("{} failed: {}", kind.name(), failure.error));
    Run::of(&outcome.stats, last.0)
}

// ---------------------------------------------------------------------------------------------
// diffsol

/// diffsol's Tsitouras 5(4) on `system`'s right-hand side from `y0` to `t_end`. The problem is
/// built once; each solve creates the solver and steps to `t_end` as a stop time.
fn diffsol_tsit5<'a>(
    system: &'a RefCell<MechanicalSystem<'a>>,
    y0: &'a [f64],
    t_end: f64,
    (rtol, atol): (f64, f64),
) -> impl FnMut() -> Run + 'a {
    let rhs = move |y: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
        system
            .borrow_mut()
            .rhs(t, y, dy)
            .expect("the crane's right-hand side along diffsol's stages");
    };
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol([atol])
        .rhs(rhs)
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(y0),
            y0.len(),
        )
        .build()
        .expect("a valid diffsol problem");
    problem.ode_options.max_number_timesteps = 10_000_000;
    move || {
        let before = problem.eqn.rhs().statistics().number_of_calls;
        let mut solver = problem.tsit45().expect("diffsol's Tsit5 starts");
        solver.set_stop_time(t_end).expect("t_end is after t0");
        while !matches!(
            solver.step().expect("diffsol's Tsit5 step"),
            OdeSolverStopReason::TstopReached
        ) {}
        let stats = solver.get_statistics();
        Run {
            steps: stats.number_of_steps as u64,
            rejected: stats.number_of_error_test_failures as u64,
            rhs: (problem.eqn.rhs().statistics().number_of_calls - before) as u64,
            y_end: solver.state().y.clone_as_vec(),
        }
    }
}

/// The compiled Jacobian of a system, evaluated once per state: diffsol asks for `J v` column
/// by column at the same `(t, y)`.
struct CachedJacobian<'a> {
    system: MechanicalSystem<'a>,
    at: Option<(f64, Vec<f64>)>,
    jacobian: Vec<f64>,
}

impl CachedJacobian<'_> {
    fn times(&mut self, t: f64, y: &[f64], v: &[f64], jv: &mut [f64]) {
        let n = y.len();
        let is_current = matches!(&self.at, Some((t_at, y_at)) if *t_at == t && y_at == y);
        if !is_current {
            self.system
                .jacobian(t, y, &mut self.jacobian)
                .expect("the compiled Jacobian along diffsol's iterates");
            self.at = Some((t, y.to_vec()));
        }
        for (row, value) in jv.iter_mut().enumerate() {
            *value = (0..n)
                .map(|col| self.jacobian[row * n + col] * v[col])
                .sum();
        }
    }
}

/// diffsol's BDF on the compiled right-hand side and Jacobian of `model`, as
/// [`diffsol_tsit5`] builds its problem.
fn diffsol_bdf<'a>(
    model: &'a CompiledModel,
    y0: &'a [f64],
    t_end: f64,
    (rtol, atol): (f64, f64),
) -> impl FnMut() -> Run + 'a {
    let inputs = model.default_inputs();
    let system = RefCell::new(MechanicalSystem::new(model, &inputs).expect("parameters"));
    let n = y0.len();
    let jacobian = RefCell::new(CachedJacobian {
        system: MechanicalSystem::new(model, &inputs).expect("parameters"),
        at: None,
        jacobian: vec![0.0; n * n],
    });
    let rhs = move |y: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
        system
            .borrow_mut()
            .rhs(t, y, dy)
            .expect("the right-hand side along diffsol's iterates");
    };
    let jacobian_times = move |y: &[f64], _p: &[f64], t: f64, v: &[f64], jv: &mut [f64]| {
        jacobian.borrow_mut().times(t, y, v, jv);
    };
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol([atol])
        .rhs_implicit(rhs, jacobian_times)
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(y0),
            n,
        )
        .build()
        .expect("a valid diffsol problem");
    problem.ode_options.max_number_timesteps = 10_000_000;
    move || {
        let before = problem.eqn.rhs().statistics().number_of_calls;
        let mut solver = problem
            .bdf::<NalgebraLU<f64>>()
            .expect("diffsol's BDF starts");
        solver.set_stop_time(t_end).expect("t_end is after t0");
        while !matches!(
            solver.step().expect("diffsol's BDF step"),
            OdeSolverStopReason::TstopReached
        ) {}
        let stats = solver.get_statistics();
        Run {
            steps: stats.number_of_steps as u64,
            rejected: (stats.number_of_error_test_failures + stats.number_of_nonlinear_solver_fails)
                as u64,
            rhs: (problem.eqn.rhs().statistics().number_of_calls - before) as u64,
            y_end: solver.state().y.clone_as_vec(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The table

/// `|y - reference|` per component, reduced to one number.
type ErrorMeasure = fn(&[f64], &[f64]) -> f64;

/// The crane's: the worst `|y - ref| / (1 + |ref|)`.
fn mixed_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(value, exact)| (value - exact).abs() / (1.0 + exact.abs()))
        .fold(0.0, f64::max)
}

/// The stiff problems': the worst relative error.
fn relative_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(value, exact)| ((value - exact) / exact).abs())
        .fold(0.0, f64::max)
}

/// The peer's time at `error`, interpolated log–log between the two peer runs (ordered by
/// tolerance) whose errors bracket it; `None` outside their range.
fn peer_seconds_at(peer: &[(f64, f64)], error: f64) -> Option<f64> {
    peer.windows(2).find_map(|pair| {
        let [(error_a, seconds_a), (error_b, seconds_b)] = [pair[0], pair[1]];
        let (low, high) = (error_a.min(error_b), error_a.max(error_b));
        if !(error >= low && error <= high && low > 0.0) {
            return None;
        }
        if error_a == error_b {
            return Some(seconds_a.min(seconds_b));
        }
        let fraction = (error.ln() - error_a.ln()) / (error_b.ln() - error_a.ln());
        Some((seconds_a.ln() + fraction * (seconds_b.ln() - seconds_a.ln())).exp())
    })
}

fn print_table(title: &str, cases: &[Case<'_>], reference: &[f64], measure_error: ErrorMeasure) {
    println!("\n{title}");
    println!(
        "  {:>6} {:<16} {:>9} {:>7} {:>5} {:>8} {:>9} {:>9} {:>10} {:>12}",
        "tol",
        "solver",
        "ms",
        "steps",
        "rej",
        "rhs",
        "error",
        "time/peer",
        "error/peer",
        "@ equal err"
    );
    let error_of = |case: &Case<'_>| measure_error(&case.run.y_end, reference);
    // Ordered by tolerance, loosest first, as the cases were built.
    let peer_curve: Vec<(f64, f64)> = cases
        .iter()
        .filter(|case| case.is_peer)
        .map(|case| (error_of(case), case.median_seconds()))
        .collect();
    for tolerance in TOLERANCES {
        let peer = cases
            .iter()
            .find(|case| case.is_peer && case.tolerance == tolerance);
        let rows = cases
            .iter()
            .filter(|case| case.tolerance == tolerance)
            .filter(|case| case.is_peer || peer.is_some());
        for case in rows {
            let seconds = case.median_seconds();
            let error = error_of(case);
            let (time_ratio, error_ratio, equal) = match peer {
                Some(peer) if !case.is_peer => {
                    let at_equal = peer_seconds_at(&peer_curve, error).map_or_else(
                        || "out of range".to_string(),
                        |s| format!("{:.2}", seconds / s),
                    );
                    (
                        format!("{:.2}", seconds / peer.median_seconds()),
                        format!("{:.2}", error / error_of(peer)),
                        at_equal,
                    )
                }
                _ => ("-".into(), "-".into(), "-".into()),
            };
            println!(
                "  {:>6.0e} {:<16} {:>9.3} {:>7} {:>5} {:>8} {:>9.1e} {:>9} {:>10} {:>12}",
                tolerance,
                case.solver,
                seconds * 1e3,
                case.run.steps,
                case.run.rejected,
                case.run.rhs,
                error,
                time_ratio,
                error_ratio,
                equal
            );
        }
    }
    let beyond: Vec<String> = cases
        .iter()
        .filter(|case| case.is_peer && !TOLERANCES.contains(&case.tolerance))
        .map(|case| {
            format!(
                "{:.0e}: {:.3} ms, error {:.1e}",
                case.tolerance,
                case.median_seconds() * 1e3,
                error_of(case)
            )
        })
        .collect();
    println!(
        "  peer's other runs (for the equal-error column): {}",
        beyond.join("; ")
    );
}

// ---------------------------------------------------------------------------------------------
// The crane

/// emtm's explicit solvers compared on the crane.
const CRANE_SOLVERS: [SolverKind; 4] = [
    SolverKind::Dopri5,
    SolverKind::Tsit5,
    SolverKind::Vern7,
    SolverKind::Dop853,
];

/// The crane's end state with `model`'s right-hand side under DOP853 at `tolerance`.
fn crane_reference(model: &dyn Model, tolerance: f64) -> Vec<f64> {
    let mut system = MechanicalSystem::new(model, &model.default_inputs()).expect("parameters");
    let y0 = system.initial_state();
    emtm_solve(
        SolverKind::Dop853,
        &mut system,
        &y0,
        CRANE_T_END,
        (tolerance, tolerance),
    )
    .y_end
}

fn crane(rounds: usize) {
    let source = common::compile_system("crane.emtm", CRANE_SOURCE, &mut Timings::default());
    let jit = CompiledModel::build(&source, Backend::Jit).expect("the crane compiles to code");
    let variants: [(&str, &dyn Model); 2] = [("JIT", &jit), ("hand-written Rust", &HandCrane)];
    for (name, model) in variants {
        let reference = crane_reference(model, REFERENCE_TOLERANCE);
        let reference_check = crane_reference(model, REFERENCE_CHECK_TOLERANCE);
        let inputs = model.default_inputs();
        let y0 = MechanicalSystem::new(model, &inputs)
            .expect("parameters")
            .initial_state();
        let peer_systems: Vec<RefCell<MechanicalSystem<'_>>> = PEER_TOLERANCES
            .iter()
            .map(|_| RefCell::new(MechanicalSystem::new(model, &inputs).expect("parameters")))
            .collect();
        let mut cases = Vec::new();
        for (tolerance, system) in PEER_TOLERANCES.iter().zip(&peer_systems) {
            let tolerances = (*tolerance, *tolerance);
            cases.push(Case::new(
                "diffsol tsit5",
                *tolerance,
                true,
                diffsol_tsit5(system, &y0, CRANE_T_END, tolerances),
            ));
        }
        for tolerance in TOLERANCES {
            for kind in CRANE_SOLVERS {
                let mut system = MechanicalSystem::new(model, &inputs).expect("parameters");
                let y0 = &y0;
                cases.push(Case::new(
                    &format!("emtm {}", kind.name()),
                    tolerance,
                    false,
                    move || emtm_solve(kind, &mut system, y0, CRANE_T_END, (tolerance, tolerance)),
                ));
            }
            // What `--solver explicit` runs at this tolerance.
            let kind = select::explicit_for(tolerance);
            let mut system = MechanicalSystem::new(model, &inputs).expect("parameters");
            let y0 = &y0;
            cases.push(Case::new(
                &format!("explicit={}", kind.name()),
                tolerance,
                false,
                move || emtm_solve(kind, &mut system, y0, CRANE_T_END, (tolerance, tolerance)),
            ));
        }
        measure(&mut cases, rounds);
        print_table(
            &format!(
                "crane ({name} right-hand side through MechanicalSystem), {CRANE_T_END} s, \
                 rtol = atol = tol; error: worst |y - ref|/(1 + |ref|) at t_end against emtm \
                 dop853 at {REFERENCE_TOLERANCE:e} (its own error: {:.1e}, the difference from \
                 dop853 at {REFERENCE_CHECK_TOLERANCE:e})",
                mixed_error(&reference_check, &reference)
            ),
            &cases,
            &reference,
            mixed_error,
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The stiff problems

struct Stiff {
    name: &'static str,
    file: &'static str,
    source: &'static str,
    /// atol / rtol of the model file's `simulation` block.
    atol_ratio: f64,
    t_end: f64,
    y0: &'static [f64],
    reference: &'static [f64],
}

const STIFF: [Stiff; 3] = [
    Stiff {
        name: "Robertson",
        file: "robertson.emtm",
        source: include_str!("../tests/stiff/robertson.emtm"),
        atol_ratio: 1e-6,
        t_end: 1e11,
        y0: &Robertson::Y0,
        reference: &Robertson::REFERENCE,
    },
    Stiff {
        name: "HIRES",
        file: "hires.emtm",
        source: include_str!("../tests/stiff/hires.emtm"),
        atol_ratio: 1e-4,
        t_end: 321.8122,
        y0: &Hires::Y0,
        reference: &Hires::REFERENCE,
    },
    Stiff {
        name: "Van der Pol (ε = 1e-6)",
        file: "van_der_pol.emtm",
        source: include_str!("../tests/stiff/van_der_pol.emtm"),
        atol_ratio: 1.0,
        t_end: 2.0,
        y0: &VanDerPol::Y0,
        reference: &VanDerPol::REFERENCE,
    },
];

fn stiff(rounds: usize) {
    for problem in &STIFF {
        let system = common::compile_system(problem.file, problem.source, &mut Timings::default());
        let model =
            CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
                .expect("code generation");
        let inputs = model.default_inputs();
        let y0 = MechanicalSystem::new(&model, &inputs)
            .expect("parameters")
            .initial_state();
        assert_eq!(y0, problem.y0, "{}: the initial state", problem.name);
        let simulation = &system.simulation;
        assert_eq!(
            simulation.t_end,
            Some(problem.t_end),
            "{}: t_end",
            problem.name
        );
        let file_ratio = simulation.atol.zip(simulation.rtol).map(|(a, r)| a / r);
        assert!(
            file_ratio.is_some_and(|ratio| (ratio / problem.atol_ratio - 1.0).abs() < 1e-9),
            "{}: atol/rtol of the model file",
            problem.name
        );
        let tolerances = |tolerance: f64| (tolerance, tolerance * problem.atol_ratio);
        let mut cases = Vec::new();
        for tolerance in PEER_TOLERANCES {
            cases.push(Case::new(
                "diffsol bdf",
                tolerance,
                true,
                diffsol_bdf(&model, problem.y0, problem.t_end, tolerances(tolerance)),
            ));
        }
        for tolerance in TOLERANCES {
            let mut system = MechanicalSystem::new(&model, &inputs).expect("parameters");
            let y0 = &y0;
            cases.push(Case::new("emtm radau5", tolerance, false, move || {
                emtm_solve(
                    SolverKind::Radau5,
                    &mut system,
                    y0,
                    problem.t_end,
                    tolerances(tolerance),
                )
            }));
        }
        measure(&mut cases, rounds);
        print_table(
            &format!(
                "{} (JIT right-hand side and Jacobian), t_end = {:e}, rtol = tol, atol = {:e} \
                 tol; error: worst relative error at t_end against the test set's reference",
                problem.name, problem.t_end, problem.atol_ratio
            ),
            &cases,
            problem.reference,
            relative_error,
        );
    }
}

fn main() {
    let quick = !std::env::args().any(|arg| arg == "--bench");
    let rounds = if quick { 0 } else { ROUNDS };
    let start = Instant::now();
    println!(
        "\nemtm against diffsol 0.19 (nalgebra) on the same right-hand sides: median wall time \
         of {rounds} interleaved rounds after a warm-up, work and end-state error of one solve"
    );
    crane(rounds);
    stiff(rounds);
    println!("\n(total {:.1} s)", start.elapsed().as_secs_f64());
}
