//! Wall time and work of the implicit solver on the stiff test-set problems, and the trade
//! against the explicit one as stiffness grows. Run with `cargo bench -p emtm-runtime --bench
//! stiff`; prints one line per case (median of repeated runs), asserts nothing.

use std::time::Instant;

use emtm_runtime::error::RhsError;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::model::Model;
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid, Radau5, Solver};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use emtm_runtime::test_models::{CartPendulum, Hires, Robertson, VanDerPol};

/// Counts samples without storing them, so the timing is the solver's.
struct Discard;

impl Observer for Discard {
    fn record(&mut self, _sample: &Sample<'_>) {}
}

struct WithoutJacobian<S>(S);

impl<S: OdeSystem> OdeSystem for WithoutJacobian<S> {
    fn n(&self) -> usize {
        self.0.n()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.0.rhs(t, y, dy)
    }
}

fn config(rtol: f64, atol: f64, t_end: f64) -> Config {
    Config::adaptive(rtol, atol, OutputGrid::Times(vec![t_end]))
}

/// Median wall time in seconds of `repeats` runs of `run`, and the work of one.
fn time(repeats: usize, mut run: impl FnMut() -> Stats) -> (f64, Stats) {
    let mut stats = Stats::default();
    let mut times: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            stats = std::hint::black_box(run());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], stats)
}

fn report(name: &str, (seconds, stats): (f64, Stats)) -> f64 {
    println!(
        "{name:<44} {:>10.3} ms  {:>6} steps ({:>4} rejected)  {:>8} rhs  {:>5} jac  {:>6} lu  \
         {:>7} newton  {:>6.2} µs/step",
        seconds * 1e3,
        stats.n_accepted_steps,
        stats.n_rejected_steps,
        stats.n_rhs_evals,
        stats.n_jacobian_evals,
        stats.n_lu_decompositions,
        stats.n_newton_iterations,
        seconds * 1e6 / stats.n_accepted_steps.max(1) as f64
    );
    seconds
}

fn integrate(
    solver: &mut dyn Solver,
    system: &mut dyn OdeSystem,
    y0: &[f64],
    t_end: f64,
    config: &Config,
) -> Stats {
    match solver.integrate(system, 0.0, y0, t_end, config, &mut Discard) {
        Ok(outcome) => outcome.stats,
        Err(failure) => {
            eprintln!("failed: {}", failure.error);
            failure.stats
        }
    }
}

fn test_set() {
    println!("-- the stiff test set with radau5 (exact Jacobians unless noted)");
    let mut radau = Radau5::new();
    let rober = config(1e-8, 1e-14, Robertson::T_END);
    report(
        "robertson to 1e11, rtol 1e-8, atol 1e-14",
        time(20, || {
            integrate(
                &mut radau,
                &mut Robertson,
                &Robertson::Y0,
                Robertson::T_END,
                &rober,
            )
        }),
    );
    let hires = config(1e-8, 1e-10, Hires::T_END);
    report(
        "hires, rtol 1e-8, atol 1e-10",
        time(20, || {
            integrate(&mut radau, &mut Hires, &Hires::Y0, Hires::T_END, &hires)
        }),
    );
    report(
        "hires, differenced Jacobian",
        time(20, || {
            integrate(
                &mut radau,
                &mut WithoutJacobian(Hires),
                &Hires::Y0,
                Hires::T_END,
                &hires,
            )
        }),
    );
    let vdp = config(1e-8, 1e-8, VanDerPol::T_END);
    report(
        "van der pol ε 1e-6, rtol = atol = 1e-8",
        time(20, || {
            integrate(
                &mut radau,
                &mut VanDerPol { epsilon: 1e-6 },
                &VanDerPol::Y0,
                VanDerPol::T_END,
                &vdp,
            )
        }),
    );
}

fn against_dopri5() {
    println!("-- radau5 against dopri5 as stiffness grows (rtol 1e-6, atol 1e-9)");
    for epsilon in [1e-1, 1e-2, 1e-3] {
        let vdp = config(1e-6, 1e-9, VanDerPol::T_END);
        let radau = report(
            &format!("van der pol ε {epsilon:e}, radau5"),
            time(10, || {
                integrate(
                    &mut Radau5::new(),
                    &mut VanDerPol { epsilon },
                    &VanDerPol::Y0,
                    VanDerPol::T_END,
                    &vdp,
                )
            }),
        );
        let explicit = report(
            &format!("van der pol ε {epsilon:e}, dopri5"),
            time(10, || {
                integrate(
                    &mut Dopri5::new(),
                    &mut VanDerPol { epsilon },
                    &VanDerPol::Y0,
                    VanDerPol::T_END,
                    &vdp,
                )
            }),
        );
        println!("   dopri5 / radau5 wall time: {:.2}", explicit / radau);
    }
    for tau in [1e-2, 1e-3, 1e-4] {
        let params = CartPendulum::params(tau);
        let cart = config(1e-6, 1e-9, 10.0);
        let run = |solver: &mut dyn Solver| {
            let mut system =
                MechanicalSystem::new(&CartPendulum, &CartPendulum.inputs(&params)).expect("valid");
            let y0 = system.initial_state();
            integrate(solver, &mut system, &y0, 10.0, &cart)
        };
        let radau = report(
            &format!("cart pendulum τ {tau:e} (mechanical), radau5"),
            time(10, || run(&mut Radau5::new())),
        );
        let explicit = report(
            &format!("cart pendulum τ {tau:e} (mechanical), dopri5"),
            time(10, || run(&mut Dopri5::new())),
        );
        println!("   dopri5 / radau5 wall time: {:.2}", explicit / radau);
    }
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument is accepted and ignored.
    test_set();
    against_dopri5();
}
