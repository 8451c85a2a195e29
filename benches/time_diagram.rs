//! What a time diagram costs at run time: the crane's work cycle (`examples/crane_cycle.emtm`,
//! eight events, two of them located state events per stroke) against the same crane without
//! events (`examples/crane.emtm`) in the same process, per accepted step, and a bouncing ball
//! whose run is mostly events.
//!
//! `cargo bench --bench time_diagram` prints the figures; under `cargo test --benches` every
//! case runs once.

mod common;

use std::time::Instant;

use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_compiler::pipeline::Timings;
use emtm_runtime::integrate::Outcome;
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};

fn compile(name: &str, source: &str) -> CompiledModel {
    let system = common::compile_system(name, source, &mut Timings::default());
    CompiledModel::build(&system, Backend::Jit).expect("code generation")
}

/// Counts samples only, so the timing is the solver's and the events', not a recorder's.
struct Count(u64);

impl Observer for Count {
    fn record(&mut self, _sample: &Sample<'_>) {
        self.0 += 1;
    }
}

fn run(model: &CompiledModel, t_end: f64, rtol: f64, atol: f64, dt_out: f64) -> Outcome {
    let config = Config::adaptive(rtol, atol, OutputGrid::Interval(dt_out));
    let mut count = Count(0);
    RunPlan::new(model, t_end, config)
        .run(&mut Dopri5::new(), &mut count)
        .unwrap_or_else(|failure| panic!("run failed: {}", failure.error))
}

/// Best of `repeats` wall times of `work`, in seconds (the minimum drops interrupted runs).
fn best_seconds(repeats: u32, mut work: impl FnMut()) -> f64 {
    (0..repeats)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let quick = std::env::args()
        .any(|a| a == "--bench")
        .then_some(())
        .is_none();
    let repeats = if quick { 1 } else { 30 };
    let crane = compile("crane.emtm", include_str!("../examples/crane.emtm"));
    let cycle = compile(
        "crane_cycle.emtm",
        include_str!("../examples/crane_cycle.emtm"),
    );
    let ball = compile(
        "bouncing_ball.emtm",
        include_str!("../tests/events/bouncing_ball.emtm"),
    );

    let plain = run(&crane, 5.0, 1e-8, 1e-11, 0.01);
    let plain_s = best_seconds(repeats, || {
        run(&crane, 5.0, 1e-8, 1e-11, 0.01);
    });
    let timed = run(&cycle, 30.0, 1e-8, 1e-11, 0.01);
    let timed_s = best_seconds(repeats, || {
        run(&cycle, 30.0, 1e-8, 1e-11, 0.01);
    });
    let bounces = run(&ball, 3.9, 1e-10, 1e-12, 0.1);
    let ball_s = best_seconds(repeats, || {
        run(&ball, 3.9, 1e-10, 1e-12, 0.1);
    });

    let per_step =
        |seconds: f64, outcome: &Outcome| seconds * 1e9 / outcome.stats.n_accepted_steps as f64;
    let plain_ns = per_step(plain_s, &plain);
    let timed_ns = per_step(timed_s, &timed);
    println!("\ntime diagram cost (best of {repeats} runs, Dopri5, JIT)");
    println!(
        "  crane, no events, 5 s:        {:>8.3} ms  {:>5} steps  {:>7.0} ns/step",
        plain_s * 1e3,
        plain.stats.n_accepted_steps,
        plain_ns
    );
    println!(
        "  crane cycle, {} events, {:.2} s: {:>8.3} ms  {:>5} steps  {:>7.0} ns/step  ({} root evaluations, {} restarts)",
        timed.stats.n_events,
        timed.events.stop.as_ref().map_or(30.0, |s| s.time),
        timed_s * 1e3,
        timed.stats.n_accepted_steps,
        timed_ns,
        timed.stats.n_root_evals,
        timed.stats.n_restarts
    );
    println!(
        "  per-step cost with the time diagram / without: {:.2}",
        timed_ns / plain_ns
    );
    println!(
        "  bouncing ball, {} events in 3.9 s: {:>8.3} µs, {:.2} µs per event, {} steps",
        bounces.stats.n_events,
        ball_s * 1e6,
        ball_s * 1e6 / bounces.stats.n_events as f64,
        bounces.stats.n_accepted_steps
    );
}
