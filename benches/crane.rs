//! The loader crane benchmark: how long `examples/crane.emtm` takes to compile, stage by stage,
//! and how fast the compiled right-hand side runs next to a hand-written native one
//! ([`HandCrane`]) and the reference interpreter; and what the exact Jacobian implicit solvers
//! ask for costs to derive and to evaluate.
//!
//! Criterion measures each case first (short measurement times, so the whole run stays under a
//! minute); a summary table with our own timing loops follows, with the ratios and the peer
//! figures we compare against. Under `cargo test --benches` every case runs once.

mod common;
#[path = "../tests/hand_crane/mod.rs"]
mod hand_crane;

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Criterion;
use emtm_compiler::codegen::jit::RawTapeFn;
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::{System, Timings};
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::model::{Model, Prepared};
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use hand_crane::{HandCrane, N_DYNAMICS, N_Y};

const CRANE_SOURCE: &str = include_str!("../examples/crane.emtm");

/// The example's `simulation` block: 5 s at rtol 1e-8, output every 10 ms; atol as `emtm run`
/// derives it (rtol · 1e-3).
const T_END: f64 = 5.0;
const RTOL: f64 = 1e-8;
const ATOL: f64 = 1e-11;
const DT_OUT: f64 = 0.01;

/// Peer figures for a comparable three-link crane (no hydraulic states).
const PEER_CASADI_QDD_NS: f64 = 270.0;
const PEER_DIFFSOL_TRAJECTORY_MS: f64 = 0.12;
const PEER_CASADI_DERIVATION_MS: f64 = 6.5;

fn compile_system(timings: &mut Timings) -> System {
    common::compile_system("crane.emtm", CRANE_SOURCE, timings)
}

fn build(system: &System, backend: Backend) -> CompiledModel {
    CompiledModel::build(system, backend).expect("the crane compiles to code")
}

fn build_with_jacobian(system: &System) -> CompiledModel {
    CompiledModel::build_with(system, Backend::Jit, BuildOptions { jacobian: true })
        .expect("the crane compiles to code with its Jacobian")
}

/// A representative moving state: the initial pose with all joints turning, the motor on.
fn moving_state(p: &[f64]) -> (f64, [f64; N_Y]) {
    let mut y = [0.0; N_Y];
    HandCrane.initial_state(p, &mut y);
    y[3..6].copy_from_slice(&[0.3, -0.2, 0.4]);
    (1.0, y)
}

fn trajectory_config() -> Config {
    Config::adaptive(RTOL, ATOL, OutputGrid::Interval(DT_OUT))
}

/// Keeps only the last sample, so the timing is the solver's and not a recorder's.
struct LastSample {
    y: [f64; N_Y],
}

impl Observer for LastSample {
    fn record(&mut self, sample: &Sample<'_>) {
        self.y.copy_from_slice(sample.y);
    }
}

/// One 5 s run from the model's initial state; its stats and final state.
fn run_trajectory(model: &dyn Model, p: &[f64], solver: &mut Dopri5) -> (Stats, [f64; N_Y]) {
    run_trajectory_with(model, p, solver, true)
}

/// [`run_trajectory`], optionally factoring M in the runtime even when the model solves it.
fn run_trajectory_with(
    model: &dyn Model,
    p: &[f64],
    solver: &mut Dopri5,
    generated_solve: bool,
) -> (Stats, [f64; N_Y]) {
    let mut system =
        MechanicalSystem::new(model, &model.inputs(p)).expect("parameter vector of the crane");
    system.set_solved_dynamics(generated_solve);
    let y0 = system.initial_state();
    let mut last = LastSample { y: [0.0; N_Y] };
    let stats = solver
        .integrate(
            &mut system,
            0.0,
            &y0,
            T_END,
            &trajectory_config(),
            &mut last,
        )
        .unwrap_or_else(|failure| panic!("the crane run failed: {}", failure.error))
        .stats;
    (stats, last.y)
}

/// Every case the benchmark times, built once.
struct Cases {
    jit: CompiledModel,
    /// The same model built with its Jacobian.
    jit_jacobian: CompiledModel,
    /// The dynamics entry point of `jit`, its lengths checked once in [`Cases::new`].
    jit_entry: RawTapeFn,
    interpreter: CompiledModel,
    /// The prepared parameter vector the evaluation functions take.
    p: Prepared,
    /// The prepared parameters of `jit_jacobian` (its prelude has more slots).
    jacobian_p: Prepared,
    /// The user's parameters, which `MechanicalSystem` prepares itself.
    user_p: Vec<f64>,
    t: f64,
    y: [f64; N_Y],
}

impl Cases {
    fn new() -> Cases {
        let system = compile_system(&mut Timings::default());
        let jit = build(&system, Backend::Jit);
        let jit_jacobian = build_with_jacobian(&system);
        let interpreter = build(&system, Backend::Interpreter);
        let p = jit.default_prepared();
        let jacobian_p = jit_jacobian.default_prepared();
        let user_p = jit.default_inputs().params().to_vec();
        let (t, y) = moving_state(&p);
        let function = jit.dynamics_jit().expect("the JIT model has JIT code");
        assert!(
            function.n_state() == N_Y
                && function.n_param() == p.len()
                && function.n_outputs() == N_DYNAMICS,
            "the compiled crane has the hand-written crane's dimensions"
        );
        let jit_entry = function.raw();
        Cases {
            jit,
            jit_jacobian,
            jit_entry,
            interpreter,
            p,
            jacobian_p,
            user_p,
            t,
            y,
        }
    }

    fn jit_raw(&self, out: &mut [f64; N_DYNAMICS]) {
        // SAFETY: `new` checked the lengths of `y`, `p` and `out` against the function's, `out`
        // is a unique borrow, and `self.jit` keeps the code alive for the call.
        unsafe {
            (self.jit_entry)(
                black_box(self.t),
                black_box(self.y.as_ptr()),
                self.p.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    }
}

fn criterion_benches(criterion: &mut Criterion, cases: &Cases) {
    let mut group = criterion.benchmark_group("crane_compile");
    group.bench_function("parse_to_jit", |b| {
        b.iter(|| build(&compile_system(&mut Timings::default()), Backend::Jit))
    });
    group.bench_function("parse_to_jit_with_jacobian", |b| {
        b.iter(|| build_with_jacobian(&compile_system(&mut Timings::default())))
    });
    group.finish();

    let mut group = criterion.benchmark_group("crane_jacobian");
    let mut jacobian = vec![0.0; cases.jit_jacobian.dims().n_jacobian()];
    group.bench_function("eval_jacobian", |b| {
        b.iter(|| {
            cases.jit_jacobian.eval_jacobian(
                black_box(cases.t),
                black_box(&cases.y),
                &cases.jacobian_p,
                &mut jacobian,
            );
            black_box(&jacobian);
        })
    });
    group.finish();

    let mut group = criterion.benchmark_group("crane_dynamics");
    let mut out = [0.0; N_DYNAMICS];
    group.bench_function("jit_raw", |b| {
        b.iter(|| {
            cases.jit_raw(&mut out);
            black_box(&out);
        })
    });
    let dynamics_cases: [(&str, &dyn Model); 3] = [
        ("jit_model", &cases.jit),
        ("interpreter", &cases.interpreter),
        ("hand_written", &HandCrane),
    ];
    for (name, model) in dynamics_cases {
        group.bench_function(name, |b| {
            b.iter(|| {
                model.eval_dynamics(black_box(cases.t), black_box(&cases.y), &cases.p, &mut out);
                black_box(&out);
            })
        });
    }
    group.finish();

    let mut group = criterion.benchmark_group("crane_qdd");
    let rhs_cases: [(&str, &dyn Model); 2] = [("jit", &cases.jit), ("hand_written", &HandCrane)];
    for (name, model) in rhs_cases {
        let mut system =
            MechanicalSystem::new(model, &model.inputs(&cases.user_p)).expect("crane parameters");
        let mut dy = [0.0; N_Y];
        group.bench_function(name, |b| {
            b.iter(|| {
                system
                    .rhs(black_box(cases.t), black_box(&cases.y), &mut dy)
                    .expect("a regular state");
                black_box(&dy);
            })
        });
    }
    group.finish();

    let mut group = criterion.benchmark_group("crane_trajectory_5s");
    group.sample_size(10);
    let mut solver = Dopri5::new();
    for (name, model) in rhs_cases {
        group.bench_function(name, |b| {
            b.iter(|| run_trajectory(model, &cases.user_p, &mut solver))
        });
    }
    group.finish();
}

/// Mean nanoseconds per call of `work`, the best of five batches of `n_calls` (the minimum
/// discards batches another process interrupted).
fn nanoseconds_per_call(n_calls: u32, mut work: impl FnMut()) -> f64 {
    (0..5)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..n_calls {
                work();
            }
            start.elapsed().as_secs_f64() * 1e9 / f64::from(n_calls)
        })
        .fold(f64::INFINITY, f64::min)
}

fn print_compile_table(n_compiles: u32) {
    let mut sum = [0.0_f64; 6];
    let mut best_total = f64::INFINITY;
    let mut last_ops = 0;
    let mut last_solved_ops = 0;
    for _ in 0..n_compiles {
        let start = Instant::now();
        let mut timings = Timings::default();
        let system = compile_system(&mut timings);
        let model = build(&system, Backend::Jit);
        let total = start.elapsed().as_secs_f64();
        let stages = [
            timings.parse,
            timings.lower,
            timings.derive,
            timings.simplify,
            model.codegen_seconds,
            total,
        ];
        for (acc, stage) in sum.iter_mut().zip(stages) {
            *acc += stage;
        }
        best_total = best_total.min(total);
        last_ops = model.dynamics_ops;
        last_solved_ops = model.solved_ops.unwrap_or(0);
    }
    let names = [
        "parse",
        "lower",
        "derive",
        "simplify",
        "codegen (JIT)",
        "total",
    ];
    println!("\ncrane compile time, mean of {n_compiles} compilations (parse → finalized JIT)");
    for (name, acc) in names.iter().zip(sum) {
        println!("  {name:<14} {:>8.3} ms", acc * 1e3 / f64::from(n_compiles));
    }
    println!(
        "  best total     {:>8.3} ms   (target < 20 ms)",
        best_total * 1e3
    );
    println!(
        "  dynamics tape: {last_ops} instructions; with the solve of M q̈ = f: {last_solved_ops}"
    );
    let derive_ms = (sum[2] + sum[3]) * 1e3 / f64::from(n_compiles);
    println!(
        "  derive + simplify {derive_ms:.3} ms vs CasADi derivation ~{PEER_CASADI_DERIVATION_MS} ms \
         (ratio {:.2})",
        derive_ms / PEER_CASADI_DERIVATION_MS
    );
}

/// Compile time with the Jacobian, and what it adds: the mean of `n_compiles` compilations
/// with it against as many without, interleaved so that both see the same machine load.
fn print_jacobian_compile_table(n_compiles: u32) {
    let mut plain_total = 0.0;
    let mut full_total = 0.0;
    let mut best_full = f64::INFINITY;
    let mut jacobian_seconds = 0.0;
    let mut ops = (0, 0, 0);
    for _ in 0..n_compiles {
        let start = Instant::now();
        black_box(build(
            &compile_system(&mut Timings::default()),
            Backend::Jit,
        ));
        plain_total += start.elapsed().as_secs_f64();
        let start = Instant::now();
        let model = build_with_jacobian(&compile_system(&mut Timings::default()));
        let total = start.elapsed().as_secs_f64();
        full_total += total;
        best_full = best_full.min(total);
        jacobian_seconds += model.jacobian_seconds.unwrap_or(0.0);
        ops = (
            model.dynamics_ops,
            model.solved_ops.unwrap_or(0),
            model.jacobian_ops.unwrap_or(0),
        );
    }
    let mean_ms = |seconds: f64| seconds * 1e3 / f64::from(n_compiles);
    println!(
        "\ncrane with its exact Jacobian, mean of {n_compiles} compilations (parse → finalized JIT)"
    );
    println!("  without Jacobian {:>8.3} ms", mean_ms(plain_total));
    println!("  with Jacobian    {:>8.3} ms", mean_ms(full_total));
    println!(
        "  Jacobian's part  {:>8.3} ms   (derivation, simplification, tape, JIT)",
        mean_ms(jacobian_seconds)
    );
    println!(
        "  best total with Jacobian {:>8.3} ms   (target < 50 ms)",
        best_full * 1e3
    );
    let (dynamics_ops, solved_ops, jacobian_ops) = ops;
    println!(
        "  tapes: dynamics {dynamics_ops}, solved {solved_ops}, Jacobian {jacobian_ops} \
         instructions (Jacobian/dynamics {:.2})",
        jacobian_ops as f64 / dynamics_ops as f64
    );
}

fn print_summary(cases: &Cases) {
    const N_CALLS: u32 = 200_000;
    let mut out = [0.0; N_DYNAMICS];
    let jit_raw = nanoseconds_per_call(N_CALLS, || {
        cases.jit_raw(&mut out);
        black_box(&out);
    });
    let mut eval = |model: &dyn Model, n_calls: u32| {
        nanoseconds_per_call(n_calls, || {
            model.eval_dynamics(black_box(cases.t), black_box(&cases.y), &cases.p, &mut out);
            black_box(&out);
        })
    };
    let jit_model = eval(&cases.jit, N_CALLS);
    let interpreter = eval(&cases.interpreter, N_CALLS / 10);
    let hand = eval(&HandCrane, N_CALLS);
    let qdd = |model: &dyn Model, generated_solve: bool| {
        let mut system =
            MechanicalSystem::new(model, &model.inputs(&cases.user_p)).expect("crane parameters");
        system.set_solved_dynamics(generated_solve);
        let mut dy = [0.0; N_Y];
        nanoseconds_per_call(N_CALLS, || {
            system
                .rhs(black_box(cases.t), black_box(&cases.y), &mut dy)
                .expect("a regular state");
            black_box(&dy);
        })
    };
    let jit_qdd = qdd(&cases.jit, true);
    let jit_qdd_runtime_solve = qdd(&cases.jit, false);
    let hand_qdd = qdd(&HandCrane, false);
    let mut jacobian = vec![0.0; cases.jit_jacobian.dims().n_jacobian()];
    let jacobian_ns = nanoseconds_per_call(N_CALLS, || {
        cases.jit_jacobian.eval_jacobian(
            black_box(cases.t),
            black_box(&cases.y),
            &cases.jacobian_p,
            &mut jacobian,
        );
        black_box(&jacobian);
    });

    println!("\ncrane dynamics [M, f, g], ns per evaluation (best of 5 batches)");
    println!("  JIT, raw entry point     {jit_raw:>9.1}");
    println!("  JIT, Model::eval_dynamics{jit_model:>9.1}");
    println!("  interpreter              {interpreter:>9.1}");
    println!("  hand-written Rust        {hand:>9.1}");
    println!(
        "  ratios: JIT/hand {:.2}, interpreter/JIT {:.1}",
        jit_model / hand,
        interpreter / jit_model
    );
    println!(
        "\ncrane q̈ (MechanicalSystem::rhs: dynamics and the solve of M q̈ = f), ns per evaluation"
    );
    println!("  JIT, solve generated in  {jit_qdd:>9.1}");
    println!("  JIT + runtime Cholesky   {jit_qdd_runtime_solve:>9.1}");
    println!("  hand-written Rust + runtime Cholesky {hand_qdd:>9.1}");
    println!(
        "  ratios: generated/runtime solve {:.2}, JIT/hand {:.2}; JIT vs CasADi generated C ~{PEER_CASADI_QDD_NS} ns: {:.2}",
        jit_qdd / jit_qdd_runtime_solve,
        jit_qdd / hand_qdd,
        jit_qdd / PEER_CASADI_QDD_NS
    );

    println!(
        "\ncrane exact Jacobian [M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q] ({} values), ns per evaluation",
        jacobian.len()
    );
    println!("  Model::eval_jacobian     {jacobian_ns:>9.1}");
    println!("  Model::eval_dynamics     {jit_model:>9.1}");
    println!(
        "  ratio jacobian/dynamics {:.2}; differencing q̈ instead: {N_Y} extra q̈ evaluations, \
         ~{:.0} ns",
        jacobian_ns / jit_model,
        N_Y as f64 * jit_qdd
    );

    println!(
        "\ncrane trajectory, {T_END} s, Dopri5, rtol {RTOL:e}, atol {ATOL:e}, output every {DT_OUT} s"
    );
    let mut solver = Dopri5::new();
    let mut finals = Vec::new();
    let trajectory_cases: [(&str, &dyn Model, bool); 3] = [
        ("JIT", &cases.jit, true),
        ("JIT, runtime solve", &cases.jit, false),
        ("hand-written", &HandCrane, false),
    ];
    let mut jit_ms = 0.0;
    for (name, model, generated_solve) in trajectory_cases {
        let (stats, final_y) =
            run_trajectory_with(model, &cases.user_p, &mut solver, generated_solve);
        let ms = nanoseconds_per_call(20, || {
            black_box(run_trajectory_with(
                model,
                &cases.user_p,
                &mut solver,
                generated_solve,
            ));
        }) * 1e-6;
        if name == "JIT" {
            jit_ms = ms;
        }
        println!(
            "  {name:<19} {ms:>8.3} ms   {} accepted + {} rejected steps, {} rhs evaluations",
            stats.n_accepted_steps, stats.n_rejected_steps, stats.n_rhs_evals
        );
        finals.push(final_y);
    }
    let largest_difference = finals[1..]
        .iter()
        .flat_map(|other| finals[0].iter().zip(other))
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0_f64, f64::max);
    println!("  final states of the runs differ by at most {largest_difference:e} (relative)");
    println!(
        "  JIT vs diffsol ~{PEER_DIFFSOL_TRAJECTORY_MS} ms at tol 1e-8: {:.2}",
        jit_ms / PEER_DIFFSOL_TRAJECTORY_MS
    );
    println!(
        "\nnote: the peer figures are for a comparable 3-link crane without hydraulics; this crane \
         also has two cylinder forces with pressure states and a slew drive ({} dynamics \
         outputs).",
        N_DYNAMICS
    );
}

/// The crane without hydraulics: the cylinders become linear springs, no drive or damping —
/// the kind of three-link crane the peer figures are for.
fn passive_crane_source() -> String {
    let start = CRANE_SOURCE
        .find("    // Stroke targets")
        .expect("crane layout");
    let end = CRANE_SOURCE.find("    output reach").expect("crane layout");
    let springs = "    spring lift_cyl(column.lift_base -> boom.lift_end) { stiffness = 4e5 N/m; free_length = 1.0 m; }\n    spring fold_cyl(boom.fold_base -> jib.fold_end) { stiffness = 1.5e5 N/m; free_length = 1.2 m; }\n";
    let mut source = String::new();
    source.push_str(&CRANE_SOURCE[..start]);
    source.push_str(springs);
    source.push_str(&CRANE_SOURCE[end..]);
    source
        .replace("output lift_force: kN = p_lift * area_lift;", "")
        .replace("output lift_length: m = length(lift_cyl);", "")
        .replace("init = 0 deg;", "init = 0 deg; rate = 0.8 rad/s;")
}

/// The passive crane: one trajectory, and many with the cargo mass varied (one compiled model,
/// only the parameter vector changes), as a Monte Carlo run on one core would do them.
fn print_passive_summary() {
    let system = common::compile_system(
        "passive_crane.emtm",
        &passive_crane_source(),
        &mut Timings::default(),
    );
    let model = build(&system, Backend::Jit);
    let cargo_idx = model
        .param_names
        .iter()
        .position(|n| n == "m_cargo")
        .expect("m_cargo parameter");
    let nominal = RunPlan::new(&model, T_END, trajectory_config());
    let n_y = model.dims().n_y();
    let mut solver = Dopri5::new();
    let mut run = |plan: &RunPlan<'_>| -> Stats {
        let mut last = vec![0.0; n_y];
        plan.run(&mut solver, &mut LastAny(&mut last))
            .unwrap_or_else(|failure| panic!("the passive crane run failed: {}", failure.error))
            .stats
    };
    let stats = run(&nominal);
    let ms = nanoseconds_per_call(20, || {
        black_box(run(&nominal));
    }) * 1e-6;
    println!(
        "
passive crane (springs for cylinders, no hydraulics), {T_END} s, Dopri5, rtol {RTOL:e}"
    );
    println!(
        "  one trajectory  {ms:>8.3} ms   {} accepted + {} rejected steps, {} rhs evaluations",
        stats.n_accepted_steps, stats.n_rejected_steps, stats.n_rhs_evals
    );
    println!(
        "  vs diffsol ~{PEER_DIFFSOL_TRAJECTORY_MS} ms at tol 1e-8: {:.2}",
        ms / PEER_DIFFSOL_TRAJECTORY_MS
    );
    let n_samples = 200;
    let start = Instant::now();
    let mut sample = nominal.clone();
    for k in 0..n_samples {
        sample.inputs.params_mut()[cargo_idx] = 150.0 + 200.0 * f64::from(k) / f64::from(n_samples);
        black_box(run(&sample));
    }
    let per_second = f64::from(n_samples) / start.elapsed().as_secs_f64();
    println!(
        "  {n_samples} samples with m_cargo from 150 to 350 kg: {per_second:.0} samples/s on one core (peer: ~8500)"
    );
}

/// Keeps only the last sample, for a state of any length.
struct LastAny<'a>(&'a mut [f64]);

impl Observer for LastAny<'_> {
    fn record(&mut self, sample: &Sample<'_>) {
        let n = self.0.len().min(sample.y.len());
        self.0[..n].copy_from_slice(&sample.y[..n]);
    }
}

fn main() {
    let is_bench = std::env::args().any(|arg| arg == "--bench");
    let cases = Cases::new();
    let mut criterion = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20)
        .configure_from_args();
    criterion_benches(&mut criterion, &cases);
    criterion.final_summary();
    if is_bench {
        print_compile_table(100);
        print_jacobian_compile_table(100);
        print_summary(&cases);
        print_passive_summary();
    }
}
