//! Radau IIA on the stiff problems of the Bari test set for IVP solvers (Robertson, HIRES,
//! Van der Pol with ε = 1e-6), against the reference solutions published with the test set
//! (`rober.f`, `hires.f`, `vdpol.f`: computed with RADAU5 at rtol = atol = 1.1e-18 in
//! extended precision, unit roundoff 1.01e-19),
//! and the work-saving machinery (Jacobian and factorization reuse) on them.

mod common;

use common::adaptive_config;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::output::Recorder;
use emtm_runtime::solvers::{AbsoluteTolerance, OutputGrid, Radau5, StepSize};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::{Hires, Robertson, VanDerPol};

/// The state at `t_end` and the work counters.
fn run(
    system: &mut dyn OdeSystem,
    y0: &[f64],
    t_end: f64,
    (rtol, atol): (f64, AbsoluteTolerance),
) -> (Vec<f64>, Stats) {
    let mut config = adaptive_config(rtol, 0.0, OutputGrid::Times(vec![t_end]));
    config.atol = atol;
    let mut recorder = Recorder::new(y0.len());
    let result = Radau5::new().integrate(system, 0.0, y0, t_end, &config, &mut recorder);
    let solution = recorder.finish(result);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let y_end = solution.last_y().expect("t_end is recorded").to_vec();
    (y_end, solution.stats)
}

/// The worst relative error of `y` against `reference`, component by component.
fn worst_relative_error(y: &[f64], reference: &[f64]) -> f64 {
    y.iter()
        .zip(reference)
        .map(|(value, exact)| ((value - exact) / exact).abs())
        .fold(0.0, f64::max)
}

#[test]
fn robertson_to_1e11_matches_the_test_set_to_six_digits() {
    // y2 falls to 8e-14, so an absolute tolerance of 1e-14 is needed to resolve it relatively
    // (rtol = atol = 1e-8 gets y1 and y3 right but leaves y2 to the absolute tolerance).
    // Measured: every component within 3.9e-8 relative, in 558 steps.
    let (y, stats) = run(
        &mut Robertson,
        &Robertson::Y0,
        Robertson::T_END,
        (1e-8, AbsoluteTolerance::Scalar(1e-14)),
    );
    let error = worst_relative_error(&y, &Robertson::REFERENCE);
    assert!(error <= 1e-6, "relative error {error:e}: {y:?}");
    assert!(stats.n_accepted_steps < 1000, "{stats:?}");
}

#[test]
fn robertson_reuses_its_jacobian_and_factorizations() {
    // Newton contracts fast on Robertson's slow phase, so most steps keep the Jacobian
    // (measured 152 Jacobians and 255 factorizations for 558 steps), and steps whose size
    // barely changes keep the factorization too.
    let (_, stats) = run(
        &mut Robertson,
        &Robertson::Y0,
        Robertson::T_END,
        (1e-8, AbsoluteTolerance::Scalar(1e-14)),
    );
    assert!(
        stats.n_jacobian_evals * 3 < stats.n_accepted_steps,
        "{stats:?}"
    );
    assert!(
        stats.n_lu_decompositions * 3 < stats.n_step_attempts() * 2,
        "{stats:?}"
    );
    // Each Newton iteration evaluates the three stages.
    assert!(stats.n_rhs_evals >= 3 * stats.n_newton_iterations);
}

#[test]
fn hires_matches_the_test_set_to_six_digits() {
    // rtol 1e-8 with atol 1e-10 (the components are 6e-5 … 6e-3): measured 1.8e-7 worst
    // relative error; rtol = atol = 1e-8 gives 8.6e-7.
    let (y, _) = run(
        &mut Hires,
        &Hires::Y0,
        Hires::T_END,
        (1e-8, AbsoluteTolerance::Scalar(1e-10)),
    );
    let error = worst_relative_error(&y, &Hires::REFERENCE);
    assert!(error <= 1e-6, "relative error {error:e}: {y:?}");
}

#[test]
fn van_der_pol_with_epsilon_1e_6_matches_the_test_set_to_eight_digits() {
    // rtol = atol = 1e-8: measured 3.0e-9 worst relative error.
    let (y, stats) = run(
        &mut VanDerPol { epsilon: 1e-6 },
        &VanDerPol::Y0,
        VanDerPol::T_END,
        (1e-8, AbsoluteTolerance::Scalar(1e-8)),
    );
    let error = worst_relative_error(&y, &VanDerPol::REFERENCE);
    assert!(error <= 1e-7, "relative error {error:e}: {y:?}");
    // Two relaxation oscillations with jumps on a time scale of ε: an explicit method would
    // need ~1e6 steps at its stability limit.
    assert!(stats.n_accepted_steps < 2000, "{stats:?}");
}

#[test]
fn van_der_pol_at_tolerance_1e_4_takes_the_steps_radau5_takes() {
    // Hairer's RADAU5 (radau5.f) on this problem with rtol = atol = 1e-4 and h0 = 1e-6, its
    // THET = 0.001, reports 242 accepted steps, 162 Jacobians, 253 decompositions and 668
    // Newton solves, ending at y = (1.706163410178079, -0.8927971289301175) (the counts as
    // the russell_ode crate's port reproduces them in its test against radau5.f). With the
    // same reuse rate this code measures 242 / 161 / 258 / 691, ending within 2.2e-7 and
    // 2.2e-5 relative of the reference solution (RADAU5: 2.5e-6 and 1.4e-5). The attempts
    // differ (287 against 280) because the error norm's scale also looks at the step's end.
    let mut config = adaptive_config(1e-4, 1e-4, OutputGrid::Times(vec![VanDerPol::T_END]));
    config.step_size = StepSize::Adaptive {
        initial: Some(1e-6),
        max: f64::INFINITY,
    };
    let mut recorder = Recorder::new(2);
    let result = Radau5::new().with_jacobian_reuse_rate(0.001).integrate(
        &mut VanDerPol { epsilon: 1e-6 },
        0.0,
        &VanDerPol::Y0,
        VanDerPol::T_END,
        &config,
        &mut recorder,
    );
    let solution = recorder.finish(result);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let stats = solution.stats;
    let near = |value: u64, radau5: u64, fraction: f64| {
        (value as f64 - radau5 as f64).abs() <= fraction * radau5 as f64
    };
    assert!(near(stats.n_accepted_steps, 242, 0.05), "{stats:?}");
    assert!(near(stats.n_jacobian_evals, 162, 0.05), "{stats:?}");
    assert!(near(stats.n_lu_decompositions, 253, 0.05), "{stats:?}");
    assert!(near(stats.n_newton_iterations, 668, 0.1), "{stats:?}");
    let y = solution.last_y().expect("end");
    assert!((y[0] - 1.706_163_410_178_079).abs() <= 1e-5, "{y:?}");
    assert!((y[1] + 0.892_797_128_930_117_5).abs() <= 1e-4, "{y:?}");
    let error = worst_relative_error(y, &VanDerPol::REFERENCE);
    assert!(error <= 1e-4, "relative error {error:e}");
}

#[test]
fn hires_work_snapshot() {
    // Guards the controller, the Newton iteration and the reuse rules: any change to them
    // shows here first. (Each accepted step also evaluates F at its end.)
    let (_, stats) = run(
        &mut Hires,
        &Hires::Y0,
        Hires::T_END,
        (1e-8, AbsoluteTolerance::Scalar(1e-10)),
    );
    assert_eq!(
        stats,
        Stats {
            n_accepted_steps: 179,
            n_rejected_steps: 1,
            n_rhs_evals: 1528,
            n_output_points: 1,
            n_jacobian_evals: 54,
            n_lu_decompositions: 87,
            n_newton_iterations: 449,
            ..Stats::default()
        }
    );
}
