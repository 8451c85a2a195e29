//! Monte-Carlo throughput on the loader crane's work cycle (`examples/crane_loading.emtm`,
//! random cargo, valve speeds and friction, one cycle of about 20 s per sample): samples per
//! second on one and on two threads, the scaling between them, the overhead of a sample over a
//! plain run of the nominal cycle in the same process, and the resident memory before and
//! after, which must not grow with the sample count.
//!
//! `cargo bench --bench monte_carlo` prints the figures (10,000 samples on two threads is the
//! product's target: under 60 s); under `cargo test --benches` every case runs once, small.

mod common;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_compiler::pipeline::Timings;
use emtm_runtime::monte_carlo::runner::{Accumulators, Sampler, Settings};
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::run::{RunPlan, RunSettings};
use emtm_runtime::solvers::{Config, Dopri5, Solver};

/// Counts samples only, so the baseline is the solver's and the events' time.
struct Count(u64);

impl Observer for Count {
    fn record(&mut self, _sample: &Sample<'_>) {
        self.0 += 1;
    }
}

/// The configuration of `emtm run`'s defaults here (rtol 1e-6, atol 1e-9) with rows every
/// `dt_out`.
fn config(dt_out: f64) -> Config {
    RunSettings {
        dt_out: Some(dt_out),
        ..RunSettings::default()
    }
    .config()
}

/// The resident set of this process in MiB (Linux), for the memory check.
fn resident_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn main() {
    let quick = std::env::args()
        .any(|a| a == "--bench")
        .then_some(())
        .is_none();
    let source = include_str!("../examples/crane_loading.emtm");
    let compile_start = Instant::now();
    let system = common::compile_system("crane_loading.emtm", source, &mut Timings::default());
    let model = CompiledModel::build(&system, Backend::Jit).expect("code generation");
    let compile_s = compile_start.elapsed().as_secs_f64();
    let plan = system.sampling_plan(Some(1));
    let t_end = system.simulation.t_end.unwrap_or(40.0);
    let dt_out = system.simulation.dt_out.unwrap_or(0.01);

    // The baseline: the nominal cycle, integrated alone.
    let cycle = RunPlan::new(&model, t_end, config(dt_out));
    let baseline = || {
        let mut count = Count(0);
        cycle
            .run(&mut Dopri5::new(), &mut count)
            .unwrap_or_else(|failure| panic!("nominal cycle failed: {}", failure.error))
    };
    let nominal = baseline();
    let repeats = if quick { 1 } else { 20 };
    let nominal_s = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            baseline();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let cycle_time = nominal.events.stop.as_ref().map_or(t_end, |s| s.time);

    let run = |threads: usize, n: u64| {
        let settings = Settings {
            seed: 2026,
            threads,
            batch: 64 * threads as u64,
        };
        let sampler = Sampler::new(cycle.clone(), &plan, settings).expect("sampler");
        let mut acc = Accumulators::new(&plan).expect("statistics");
        let cancel = AtomicBool::new(false);
        let make_solver = || -> Box<dyn Solver> { Box::new(Dopri5::new()) };
        let start = Instant::now();
        let complete = sampler
            .run(0..n, &make_solver, &cancel, &mut acc, &mut |_| {}, &|_| {})
            .expect("run");
        assert!(complete);
        (start.elapsed().as_secs_f64(), acc)
    };
    let n_small: u64 = if quick { 8 } else { 2000 };
    let rss_before = resident_mib();
    let (one_s, one) = run(1, n_small);
    let (two_s, two) = run(2, n_small);
    assert!(one == two, "statistics differ between 1 and 2 threads");
    let rss_small = resident_mib();
    let n_target: u64 = if quick { 16 } else { 10_000 };
    let (target_s, target) = run(2, n_target);
    let rss_target = resident_mib();
    assert_eq!(target.n_failed, 0);

    let rate = |n: u64, s: f64| n as f64 / s;
    println!(
        "\nMonte Carlo on the crane work cycle ({:.1} s nominal, 1 cycle per sample, Dopri5, rtol 1e-6, dt_out {} ms)",
        cycle_time,
        dt_out * 1e3
    );
    println!("  compile (text to JIT): {:.1} ms", compile_s * 1e3);
    println!(
        "  nominal cycle alone:   {:.3} ms  ({} steps)",
        nominal_s * 1e3,
        nominal.stats.n_accepted_steps
    );
    println!(
        "  1 thread:  {n_small} samples in {:.3} s = {:.0} samples/s  ({:.3} ms per sample = {:.2} x the nominal cycle)",
        one_s,
        rate(n_small, one_s),
        one_s * 1e3 / n_small as f64,
        one_s / n_small as f64 / nominal_s
    );
    println!(
        "  2 threads: {n_small} samples in {:.3} s = {:.0} samples/s  (scaling 1 -> 2 threads: {:.2}x)",
        two_s,
        rate(n_small, two_s),
        one_s / two_s
    );
    println!(
        "  2 threads: {n_target} samples in {:.2} s = {:.0} samples/s  (target: 10000 in under 60 s)",
        target_s,
        rate(n_target, target_s)
    );
    println!(
        "  work: {:.0} steps and {:.0} evaluations per sample",
        target.n_steps as f64 / n_target as f64,
        target.n_rhs_evals as f64 / n_target as f64
    );
    if let (Some(before), Some(small), Some(after)) = (rss_before, rss_small, rss_target) {
        println!(
            "  resident memory: {before:.1} MiB before, {small:.1} MiB after {} samples, {after:.1} MiB after {n_target} more",
            2 * n_small
        );
    }
}
