//! Speed of the two tape back ends, and of the JIT itself.
//!
//! - `eval/random`: a few-hundred-op random tape (arithmetic with some `sin`/`cos`/`sqrt`/powers,
//!   values kept bounded so no denormal or NaN slow paths distort the timing), JIT vs
//!   interpreter.
//! - `eval/crane3`: mass matrix and forcing of a three-link planar crane arm (point masses,
//!   gravity, joint damping) built in the arena, JIT vs interpreter vs the same formulas written
//!   by hand in Rust: the JIT's target is within 1.5x of the hand-written code.
//! - `compile`: JIT compile time for tapes of about 100, 1000 and 10000 instructions.
//!
//! After the criterion groups a short fixed-iteration timing prints the JIT/interpreter and
//! JIT/hand-written ratios directly.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group};
use emtm_compiler::codegen::interp::Interpreter;
use emtm_compiler::codegen::jit;
use emtm_compiler::codegen::tape::{Input, Tape, VarLayout};
use emtm_compiler::symbolic::expr::{Arena, ExprId, Func1, Var};

/// `[q, q̇]` states; parameters as numbered by the builders below.
struct Layout {
    n_coord: u32,
}

impl VarLayout for Layout {
    fn input(&self, var: Var) -> Input {
        match var {
            Var::Time => Input::Time,
            Var::Coord(i) => Input::State(i),
            Var::Rate(i) => Input::State(self.n_coord + i),
            Var::State(k) => Input::State(2 * self.n_coord + k),
            Var::Param(j) => Input::Param(j),
        }
    }
}

/// xorshift64*, fixed seed: the benchmark tapes are the same on every run.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) % n as u64) as usize
    }
}

const RANDOM_STATES: u32 = 6;
const RANDOM_PARAMS: u32 = 4;

/// A random tape with about `n_nodes` instructions whose values stay in a moderate range:
/// sums are squashed by `sin`/`tanh` before they can grow, products are of bounded values.
fn random_tape(n_nodes: usize, seed: u64) -> Tape {
    let mut rng = Rng(seed);
    let mut arena = Arena::new();
    let mut pool: Vec<ExprId> = Vec::new();
    for i in 0..RANDOM_STATES / 2 {
        pool.push(arena.var(Var::Coord(i)));
        pool.push(arena.var(Var::Rate(i)));
    }
    for j in 0..RANDOM_PARAMS {
        pool.push(arena.var(Var::Param(j)));
    }
    pool.push(arena.var(Var::Time));
    let mut roots = Vec::new();
    while arena.len() < n_nodes {
        let operand = |rng: &mut Rng| {
            let window = pool.len().min(24);
            pool[pool.len() - 1 - rng.below(window)]
        };
        let a = operand(&mut rng);
        let b = operand(&mut rng);
        let id = match rng.below(20) {
            0..=6 => arena.mul(a, b),
            7..=10 => {
                let sum = arena.add(a, b);
                arena.func1(Func1::Tanh, sum)
            }
            11..=12 => arena.sub(a, b),
            13 => {
                let two = arena.constant(2.0);
                let denominator = arena.func1(Func1::Cosh, b);
                let scaled = arena.mul(two, a);
                arena.div(scaled, denominator)
            }
            14..=15 => arena.func1(Func1::Sin, a),
            16 => arena.func1(Func1::Cos, a),
            17 => {
                let magnitude = arena.func1(Func1::Abs, a);
                arena.func1(Func1::Sqrt, magnitude)
            }
            18 => arena.powi(a, 2 + rng.below(2) as i32),
            _ => {
                let c = arena.constant(0.5 + rng.below(100) as f64 / 64.0);
                let scaled = arena.mul(c, a);
                arena.sub(scaled, b)
            }
        };
        pool.push(id);
        if rng.below(8) == 0 {
            roots.push(id);
        }
    }
    roots.extend_from_slice(&pool[pool.len() - 8..]);
    Tape::build(
        &arena,
        &roots,
        &Layout {
            n_coord: RANDOM_STATES / 2,
        },
        RANDOM_STATES as usize,
        RANDOM_PARAMS as usize,
    )
}

const LINKS: usize = 3;
/// Parameters of the crane arm: masses, lengths, gravity, joint damping.
const CRANE_PARAMS: [f64; 2 * LINKS + 2] = [120.0, 80.0, 25.0, 4.5, 3.2, 1.8, 9.81, 15.0];
const CRANE_STATE: [f64; 2 * LINKS] = [0.3, -0.7, 1.1, 0.05, -0.4, 0.9];

/// `M(q)` (row-major, `LINKS²` entries) followed by `f(q, q̇)` for a planar chain of point
/// masses with absolute joint angles: `M_ij = μ_ij l_i l_j cos(q_i − q_j)` with
/// `μ_ij = Σ_{k ≥ max(i,j)} m_k`, `f_i = −Σ_j μ_ij l_i l_j sin(q_i − q_j) q̇_j² − g l_i sin q_i
/// μ_ii − d q̇_i`.
fn crane_tape() -> Tape {
    let mut arena = Arena::new();
    let q: Vec<ExprId> = (0..LINKS as u32)
        .map(|i| arena.var(Var::Coord(i)))
        .collect();
    let qd: Vec<ExprId> = (0..LINKS as u32).map(|i| arena.var(Var::Rate(i))).collect();
    let mass: Vec<ExprId> = (0..LINKS as u32)
        .map(|i| arena.var(Var::Param(i)))
        .collect();
    let length: Vec<ExprId> = (0..LINKS as u32)
        .map(|i| arena.var(Var::Param(LINKS as u32 + i)))
        .collect();
    let gravity = arena.var(Var::Param(2 * LINKS as u32));
    let damping = arena.var(Var::Param(2 * LINKS as u32 + 1));
    // μ_k = Σ_{k' ≥ k} m_k'
    let mut mass_beyond = [mass[LINKS - 1]; LINKS];
    for k in (0..LINKS - 1).rev() {
        mass_beyond[k] = arena.add(mass[k], mass_beyond[k + 1]);
    }
    let mut matrix = Vec::with_capacity(LINKS * LINKS);
    let mut forcing = Vec::with_capacity(LINKS);
    for i in 0..LINKS {
        let mut terms = Vec::new();
        for j in 0..LINKS {
            let mu = mass_beyond[i.max(j)];
            let ll = arena.mul(length[i], length[j]);
            let coupling = arena.mul(mu, ll);
            let angle = arena.sub(q[i], q[j]);
            let cos = arena.func1(Func1::Cos, angle);
            matrix.push(arena.mul(coupling, cos));
            if i != j {
                let sin = arena.func1(Func1::Sin, angle);
                let rate_sq = arena.powi(qd[j], 2);
                let partial = arena.mul(coupling, sin);
                terms.push(arena.mul(partial, rate_sq));
            }
        }
        let sin_q = arena.func1(Func1::Sin, q[i]);
        let weight = arena.mul(gravity, mass_beyond[i]);
        let lever = arena.mul(length[i], sin_q);
        terms.push(arena.mul(weight, lever));
        terms.push(arena.mul(damping, qd[i]));
        let total = arena.sum(terms);
        forcing.push(arena.neg(total));
    }
    let roots: Vec<ExprId> = matrix.into_iter().chain(forcing).collect();
    Tape::build(
        &arena,
        &roots,
        &Layout {
            n_coord: LINKS as u32,
        },
        2 * LINKS,
        CRANE_PARAMS.len(),
    )
}

/// The crane formulas written directly, as a hand-coded model would be.
fn crane_by_hand(y: &[f64], p: &[f64], out: &mut [f64]) {
    let (q, qd) = y.split_at(LINKS);
    let (mass, rest) = p.split_at(LINKS);
    let (length, rest) = rest.split_at(LINKS);
    let (gravity, damping) = (rest[0], rest[1]);
    let mut mass_beyond = [mass[LINKS - 1]; LINKS];
    for k in (0..LINKS - 1).rev() {
        mass_beyond[k] = mass[k] + mass_beyond[k + 1];
    }
    let (matrix, forcing) = out.split_at_mut(LINKS * LINKS);
    for i in 0..LINKS {
        let mut total = 0.0;
        for j in 0..LINKS {
            let coupling = mass_beyond[i.max(j)] * (length[i] * length[j]);
            let angle = q[i] - q[j];
            matrix[i * LINKS + j] = coupling * angle.cos();
            if i != j {
                total += coupling * angle.sin() * (qd[j] * qd[j]);
            }
        }
        total += gravity * mass_beyond[i] * (length[i] * q[i].sin());
        total += damping * qd[i];
        forcing[i] = -total;
    }
}

fn random_inputs(tape: &Tape) -> (Vec<f64>, Vec<f64>) {
    let y = (0..tape.n_state)
        .map(|i| 0.9 * ((i as f64) * 0.37).sin())
        .collect();
    let p = (0..tape.n_param).map(|j| 0.5 + 0.1 * j as f64).collect();
    (y, p)
}

fn eval_benches(c: &mut Criterion) {
    let random = random_tape(400, 0x5EED);
    let (y, p) = random_inputs(&random);
    let interpreter = Interpreter::new(random.clone()).expect("benchmark tape is valid");
    let compiled = jit::compile(&random).expect("benchmark tape compiles");
    let mut out = vec![0.0; random.outputs.len()];
    let mut registers = Vec::new();
    let mut group = c.benchmark_group("eval/random");
    group.bench_function("jit", |b| {
        b.iter(|| compiled.call(black_box(0.5), black_box(&y), black_box(&p), &mut out))
    });
    group.bench_function("interpreter", |b| {
        b.iter(|| {
            interpreter.eval_with(
                &mut registers,
                black_box(0.5),
                black_box(&y),
                black_box(&p),
                &mut out,
            )
        })
    });
    group.finish();

    let crane = crane_tape();
    let interpreter = Interpreter::new(crane.clone()).expect("crane tape is valid");
    let compiled = jit::compile(&crane).expect("crane tape compiles");
    let mut out = vec![0.0; crane.outputs.len()];
    let mut group = c.benchmark_group("eval/crane3");
    group.bench_function("jit", |b| {
        b.iter(|| {
            compiled.call(
                black_box(0.0),
                black_box(&CRANE_STATE),
                black_box(&CRANE_PARAMS),
                &mut out,
            )
        })
    });
    group.bench_function("interpreter", |b| {
        b.iter(|| {
            interpreter.eval_with(
                &mut registers,
                black_box(0.0),
                black_box(&CRANE_STATE),
                black_box(&CRANE_PARAMS),
                &mut out,
            )
        })
    });
    group.bench_function("hand_written", |b| {
        b.iter(|| crane_by_hand(black_box(&CRANE_STATE), black_box(&CRANE_PARAMS), &mut out))
    });
    group.finish();
}

fn compile_benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("compile");
    group.sample_size(10);
    for n_nodes in [100, 1000, 10000] {
        let tape = random_tape(n_nodes, 0xC0DE);
        group.bench_with_input(
            BenchmarkId::from_parameter(tape.ops.len()),
            &tape,
            |b, tape| b.iter(|| jit::compile(black_box(tape)).expect("benchmark tape compiles")),
        );
    }
    group.finish();
}

criterion_group!(benches, eval_benches, compile_benches);

/// Time per call of `f`: the best of several batches, since the fastest batch is the one
/// least disturbed by other work on the machine.
fn time_per_call(mut f: impl FnMut()) -> Duration {
    const BATCHES: usize = 60;
    const CALLS: u32 = 2_000;
    (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..CALLS {
                f();
            }
            start.elapsed() / CALLS
        })
        .min()
        .expect("invariant: at least one batch")
}

/// Best of a few compilations of `tape`.
fn compile_time(tape: &Tape) -> Duration {
    (0..5)
        .map(|_| {
            let start = Instant::now();
            let compiled = jit::compile(black_box(tape)).expect("benchmark tape compiles");
            let elapsed = start.elapsed();
            drop(compiled);
            elapsed
        })
        .min()
        .expect("invariant: at least one compilation")
}

#[expect(clippy::print_stdout, reason = "a benchmark reports on stdout")]
fn print_summary() {
    for (name, tape) in [
        ("random", random_tape(400, 0x5EED)),
        ("crane3", crane_tape()),
    ] {
        let (y, p) = if name == "crane3" {
            (CRANE_STATE.to_vec(), CRANE_PARAMS.to_vec())
        } else {
            random_inputs(&tape)
        };
        let interpreter = Interpreter::new(tape.clone()).expect("benchmark tape is valid");
        let compile_time = compile_time(&tape);
        let compiled = jit::compile(&tape).expect("benchmark tape compiles");
        let mut out = vec![0.0; tape.outputs.len()];
        let mut registers = Vec::new();
        interpreter.eval_with(&mut registers, 0.5, &y, &p, &mut out);
        let unusual = registers
            .iter()
            .filter(|v| !v.is_finite() || (**v != 0.0 && !v.is_normal()))
            .count();
        let jit_time = time_per_call(|| compiled.call(black_box(0.5), &y, &p, &mut out));
        let interp_time = time_per_call(|| {
            interpreter.eval_with(&mut registers, black_box(0.5), &y, &p, &mut out)
        });
        println!(
            "{name}: {} ops, {} outputs, {unusual} non-finite/subnormal registers, compile \
             {compile_time:.2?}; jit {jit_time:.2?}, interpreter {interp_time:.2?}, \
             interpreter/jit {:.1}x",
            tape.ops.len(),
            tape.outputs.len(),
            interp_time.as_secs_f64() / jit_time.as_secs_f64(),
        );
        if name == "crane3" {
            // The two must compute the same thing for the comparison to mean anything; they
            // differ only in the order of sums and products.
            let mut by_hand = vec![0.0; out.len()];
            crane_by_hand(&CRANE_STATE, &CRANE_PARAMS, &mut by_hand);
            compiled.call(0.0, &CRANE_STATE, &CRANE_PARAMS, &mut out);
            for (jit_value, hand_value) in out.iter().zip(&by_hand) {
                assert!(
                    (jit_value - hand_value).abs() <= 1e-12 * hand_value.abs().max(1.0),
                    "crane formulas disagree: jit {jit_value}, by hand {hand_value}"
                );
            }
            let hand_time =
                time_per_call(|| crane_by_hand(black_box(&CRANE_STATE), &CRANE_PARAMS, &mut out));
            println!(
                "crane3: hand-written {hand_time:.2?}, jit/hand-written {:.2}x",
                jit_time.as_secs_f64() / hand_time.as_secs_f64()
            );
        }
    }
    for n_nodes in [100, 1000, 10000] {
        let tape = random_tape(n_nodes, 0xC0DE);
        let elapsed = compile_time(&tape);
        println!("compile: {} ops in {elapsed:.2?}", tape.ops.len());
    }
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_summary();
}
