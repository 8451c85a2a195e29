//! Radau IIA (order 5) against closed-form solutions: the convergence order with fixed steps,
//! L-stability, tolerance proportionality, the dense output, the stepper contract (landing,
//! grids, bit-for-bit reruns), the finite-difference Jacobian path, and the failure paths.

mod common;

use common::{adaptive_config, fixed_step_config, nan_force_run, singular_mass_run, solve_with};
use emtm_runtime::error::{RhsError, SolveError};
use emtm_runtime::integrate::Integrate;
use emtm_runtime::output::{Recorder, Solution};
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid, Radau5, StepSize};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::stiff::ProtheroRobinson;
use emtm_runtime::test_models::{ExponentialDecay, Hires, StiffLinear, VanDerPol};

fn solve(system: &mut dyn OdeSystem, t0: f64, y0: &[f64], t_end: f64, config: &Config) -> Solution {
    solve_with(&mut Radau5::new(), system, (t0, y0), t_end, config)
}

/// The same system without its Jacobian, so the solver differences the right-hand side.
struct WithoutJacobian<S>(S);

impl<S: OdeSystem> OdeSystem for WithoutJacobian<S> {
    fn n(&self) -> usize {
        self.0.n()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.0.rhs(t, y, dy)
    }
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Two modes with rates 1 and 10: smooth enough that fixed steps of 0.2 … 0.025 are in the
/// asymptotic range.
fn mild() -> StiffLinear {
    StiffLinear {
        slow: 1.0,
        fast: 10.0,
    }
}

#[test]
fn fixed_steps_converge_with_fifth_order() {
    // Radau IIA with 3 stages is superconvergent: order 2s - 1 = 5 at the step ends.
    let exact = mild().exact([1.0, 0.0], 1.0);
    let errors: Vec<f64> = [0.2, 0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let config = fixed_step_config(h, OutputGrid::Times(vec![1.0]));
            let solution = solve(&mut mild(), 0.0, &[1.0, 0.0], 1.0, &config);
            assert!(solution.is_complete(), "{:?}", solution.failure);
            max_difference(solution.last_y().expect("t_end is recorded"), &exact)
        })
        .collect();
    for pair in errors.windows(2) {
        // Measured ratios 31.4, 30.4, 30.9 (2⁵ = 32).
        let order = (pair[0] / pair[1]).log2();
        assert!((order - 5.0).abs() < 0.2, "order {order} from {errors:?}");
    }
}

#[test]
fn dense_output_is_the_collocation_polynomial_of_local_order_4() {
    // The collocation polynomial has degree 3 (stage order 3), so inside a step it is off by
    // O(h⁴): halving h divides the error at the middle of the first step by about 16.
    let errors: Vec<f64> = [0.2, 0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let config = fixed_step_config(h, OutputGrid::Times(vec![0.5 * h]));
            let solution = solve(&mut mild(), 0.0, &[1.0, 0.0], 1.0, &config);
            let y = solution.y(0).expect("the grid time is recorded");
            max_difference(y, &mild().exact([1.0, 0.0], 0.5 * h))
        })
        .collect();
    for pair in errors.windows(2) {
        // Measured 10.6, 13.6, 15.0 (2⁴ = 16, approached from below).
        let ratio = pair[0] / pair[1];
        assert!(
            (10.0..17.0).contains(&ratio),
            "ratio {ratio} from {errors:?}"
        );
    }
}

#[test]
fn the_stiff_mode_is_damped_in_one_step_l_stability() {
    // Rate 1e8 with steps of 0.1: h λ = -1e7. An A-stable but not L-stable method (the
    // trapezoidal rule) would keep the fast mode's sign-flipping remainder; Radau IIA's
    // stability function vanishes at infinity, so after one step only the slow mode's error
    // is left (measured 1.5e-7 after the first step, then ≤ 3.6e-10).
    let stiff = StiffLinear {
        slow: 1.0,
        fast: 1e8,
    };
    let config = fixed_step_config(0.1, OutputGrid::Interval(0.1));
    let solution = solve(&mut StiffLinear { ..stiff }, 0.0, &[1.0, 0.0], 1.0, &config);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    for idx in 1..solution.n_samples() {
        let time = solution.times[idx];
        let error = max_difference(
            solution.y(idx).expect("sample"),
            &stiff.exact([1.0, 0.0], time),
        );
        let bound = if idx == 1 { 1e-6 } else { 1e-9 };
        assert!(error <= bound, "error {error:e} at t = {time}");
    }
}

#[test]
fn global_error_follows_the_tolerance() {
    // With RADAU5's internal tolerance 0.1 rtol^(2/3) the global error tracks the requested
    // tolerance: measured relative errors 0.05–0.1 · rtol, each factor 100 in rtol giving a
    // factor 33–62 in the error.
    let stiff = StiffLinear {
        slow: 1.0,
        fast: 1e3,
    };
    let exact = stiff.exact([1.0, 0.0], 5.0);
    let mut previous = f64::INFINITY;
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let config = adaptive_config(rtol, rtol * 1e-6, OutputGrid::Times(vec![5.0]));
        let solution = solve(&mut StiffLinear { ..stiff }, 0.0, &[1.0, 0.0], 5.0, &config);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let error = max_difference(solution.last_y().expect("recorded"), &exact) / exact[0].abs();
        assert!(
            error <= rtol && error >= 0.01 * rtol,
            "rtol {rtol:e}: {error:e}"
        );
        if previous.is_finite() {
            let ratio = previous / error;
            assert!((20.0..200.0).contains(&ratio), "ratio {ratio}");
        }
        previous = error;
    }
}

#[test]
fn dense_output_on_a_stiff_problem_is_bounded_by_the_polynomial_error() {
    // Prothero–Robinson with λ = -1e3: y = sin t. The steps are long (37 for 10 s at rtol
    // 1e-8), so between step ends the cubic collocation polynomial is off by up to
    // h⁴/384 · max|sin⁗| ≈ 1.5e-5 for h ≈ 0.27 (measured 4.6e-5 on the 0.01 grid, with the
    // order-reduced step-end error 1.4e-6 of this stiff problem added in).
    let config = adaptive_config(1e-8, 1e-8, OutputGrid::Interval(0.01));
    let solution = solve(
        &mut ProtheroRobinson { lambda: -1e3 },
        0.0,
        &[0.0],
        10.0,
        &config,
    );
    assert!(solution.is_complete(), "{:?}", solution.failure);
    assert_eq!(solution.n_samples(), 1001);
    let worst = (0..solution.n_samples())
        .map(|idx| (solution.y(idx).expect("sample")[0] - solution.times[idx].sin()).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-4, "dense output error {worst:e}");
}

/// The internal tolerance `0.1 rtol^(2/3)` the steps are controlled with (see the solver's
/// doc): the accuracy of the dense output between step ends.
fn internal_tolerance(rtol: f64) -> f64 {
    0.1 * rtol.powf(2.0 / 3.0)
}

#[test]
fn dense_output_on_a_smooth_problem_is_as_accurate_as_the_internal_tolerance() {
    // Decay at rate 1 on [0, 10]. The step ends are accurate to rtol (the step controller's
    // job), the cubic polynomial between them to the internal tolerance: measured relative
    // errors 1.4e-6 (rtol 1e-6, internal 1e-5) and 1.5e-8 (rtol 1e-9, internal 1e-7).
    let decay = ExponentialDecay { rate: 1.0 };
    for rtol in [1e-6, 1e-9] {
        let config = adaptive_config(rtol, 1e-14, OutputGrid::Interval(0.05));
        let solution = solve(
            &mut ExponentialDecay { rate: 1.0 },
            0.0,
            &[1.0],
            10.0,
            &config,
        );
        assert!(solution.is_complete(), "{:?}", solution.failure);
        for idx in 0..solution.n_samples() {
            let exact = decay.exact(1.0, solution.times[idx]);
            let error = (solution.y(idx).expect("sample")[0] - exact).abs() / exact;
            assert!(
                error <= internal_tolerance(rtol),
                "rtol {rtol:e}: {error:e} at {}",
                solution.times[idx]
            );
        }
    }
}

#[test]
fn t_end_is_landed_bitwise_and_the_grid_is_honoured() {
    let t0 = 0.1;
    let t_end = 7.0 / 3.0;
    let times = vec![t0, 0.5, 1.0, 1.0, 2.0, t_end];
    let grids = [
        OutputGrid::Interval(0.3),
        OutputGrid::Steps,
        OutputGrid::Times(times.clone()),
    ];
    for grid in grids {
        let mut decay = ExponentialDecay { rate: 0.3 };
        let config = adaptive_config(1e-9, 1e-12, grid);
        let solution = solve(&mut decay, t0, &[2.0], t_end, &config);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        assert_eq!(
            solution.times.first().map(|t| t.to_bits()),
            Some(t0.to_bits())
        );
        assert_eq!(
            solution.times.last().map(|t| t.to_bits()),
            Some(t_end.to_bits())
        );
        // Step ends measured within 7e-11, grid times inside steps within 1.5e-8.
        for idx in 0..solution.n_samples() {
            let value = solution.y(idx).expect("sample exists")[0];
            let exact = 2.0 * (-0.3 * (solution.times[idx] - t0)).exp();
            let bound = internal_tolerance(1e-9) * exact;
            assert!((value - exact).abs() <= bound, "{value} vs {exact}");
        }
    }
    let config = adaptive_config(1e-9, 1e-12, OutputGrid::Times(times.clone()));
    let listed = solve(
        &mut ExponentialDecay { rate: 0.3 },
        t0,
        &[2.0],
        t_end,
        &config,
    );
    assert_eq!(listed.times, times);
    let config = adaptive_config(1e-6, 1e-9, OutputGrid::Interval(0.3));
    let empty = solve(
        &mut ExponentialDecay { rate: 0.3 },
        1.0,
        &[2.0],
        1.0,
        &config,
    );
    assert!(empty.is_complete());
    assert_eq!(empty.times, vec![1.0]);
    assert_eq!(empty.stats.n_rhs_evals, 0);
}

#[test]
fn reruns_are_bit_for_bit_identical_and_one_solver_serves_many_runs() {
    let config = adaptive_config(1e-6, 1e-6, OutputGrid::Interval(0.1));
    let mut solver = Radau5::new();
    let run = |solver: &mut Radau5| {
        let mut recorder = Recorder::new(2);
        let mut system = VanDerPol { epsilon: 1e-3 };
        let result = solver.integrate(
            &mut system,
            0.0,
            &VanDerPol::Y0,
            2.0,
            &config,
            &mut recorder,
        );
        recorder.finish(result)
    };
    let first = run(&mut solver);
    let second = run(&mut solver);
    let fresh = run(&mut Radau5::new());
    assert!(first.is_complete(), "{:?}", first.failure);
    for other in [&second, &fresh] {
        assert_eq!(first.stats, other.stats);
        for idx in 0..first.n_samples() {
            let (a, b) = (first.y(idx).expect("sample"), other.y(idx).expect("sample"));
            assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
}

#[test]
fn differenced_jacobians_give_the_exact_jacobians_solution() {
    // Same step sequence up to the Newton rates the slightly different Jacobian gives;
    // measured differences 2.8e-11 (HIRES, values ~1e-3) and 7.0e-11 (Van der Pol, ~1), far
    // below the tolerance.
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Times(vec![Hires::T_END]));
    let exact = solve(&mut Hires, 0.0, &Hires::Y0, Hires::T_END, &config);
    let differenced = solve(
        &mut WithoutJacobian(Hires),
        0.0,
        &Hires::Y0,
        Hires::T_END,
        &config,
    );
    let (a, b) = (
        exact.last_y().expect("end"),
        differenced.last_y().expect("end"),
    );
    assert!(max_difference(a, b) <= 1e-9, "{a:?} vs {b:?}");
    // The differences cost n = 8 evaluations per Jacobian, counted with the rest.
    assert!(
        differenced.stats.n_rhs_evals
            >= exact.stats.n_rhs_evals + 8 * differenced.stats.n_jacobian_evals - 100,
        "{:?} vs {:?}",
        differenced.stats,
        exact.stats
    );

    let config = adaptive_config(1e-8, 1e-8, OutputGrid::Times(vec![VanDerPol::T_END]));
    let vdp = || VanDerPol { epsilon: 1e-6 };
    let exact = solve(&mut vdp(), 0.0, &VanDerPol::Y0, VanDerPol::T_END, &config);
    let differenced = solve(
        &mut WithoutJacobian(vdp()),
        0.0,
        &VanDerPol::Y0,
        VanDerPol::T_END,
        &config,
    );
    let (a, b) = (
        exact.last_y().expect("end"),
        differenced.last_y().expect("end"),
    );
    assert!(max_difference(a, b) <= 1e-8, "{a:?} vs {b:?}");
}

#[test]
fn explicit_solvers_leave_the_implicit_counters_at_zero() {
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Steps);
    let mut recorder = Recorder::new(1);
    let result = Dopri5::new().integrate(
        &mut ExponentialDecay { rate: 1.0 },
        0.0,
        &[1.0],
        1.0,
        &config,
        &mut recorder,
    );
    let stats = recorder.finish(result).stats;
    assert!(stats.n_accepted_steps > 0);
    assert_eq!(
        (
            stats.n_jacobian_evals,
            stats.n_lu_decompositions,
            stats.n_newton_iterations
        ),
        (0, 0, 0)
    );
    let radau = solve(
        &mut ExponentialDecay { rate: 1.0 },
        0.0,
        &[1.0],
        1.0,
        &config,
    )
    .stats;
    assert!(radau.n_jacobian_evals >= 1 && radau.n_lu_decompositions >= 1);
    assert!(radau.n_newton_iterations >= radau.n_accepted_steps);
}

#[test]
fn nan_force_fails_near_its_onset_with_the_trajectory_before_it() {
    let _ = nan_force_run(&mut Radau5::new());
}

#[test]
fn degenerating_mass_matrix_fails_at_the_singular_time() {
    let _ = singular_mass_run(&mut Radau5::new());
}

#[test]
fn too_many_steps_reports_where_it_stopped() {
    let mut config = adaptive_config(1e-10, 1e-12, OutputGrid::Steps);
    config.max_steps = 10;
    let solution = solve(
        &mut ExponentialDecay { rate: 1.0 },
        0.0,
        &[1.0],
        10.0,
        &config,
    );
    let Some(SolveError::TooManySteps {
        time,
        max_steps,
        state,
    }) = &solution.failure
    else {
        panic!("expected TooManySteps, got {:?}", solution.failure);
    };
    assert_eq!(*max_steps, 10);
    assert_eq!(solution.stats.n_step_attempts(), 10);
    assert_eq!(solution.times.last(), Some(time));
    assert!((state[0] - (-time).exp()).abs() <= 1e-9);
}

/// `y' = y²`, `y(0) = 1`: `y = 1 / (1 - t)` blows up at `t = 1`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn n(&self) -> usize {
        1
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn blow_up_stops_at_the_singularity_with_the_state() {
    let config = adaptive_config(1e-8, 1e-8, OutputGrid::Interval(0.1));
    let solution = solve(&mut BlowUp, 0.0, &[1.0], 2.0, &config);
    let Some(SolveError::StepSizeTooSmall { time, step, state }) = &solution.failure else {
        panic!("expected StepSizeTooSmall, got {:?}", solution.failure);
    };
    assert!((time - 1.0).abs() <= 1e-6, "failure at t = {time}");
    assert!(*step > 0.0 && *step < 1e-12, "step {step:e}");
    assert!(state[0] > 1e6, "state {state:?}");
    assert!(solution.n_samples() >= 10);
    for (sample_idx, t) in solution.times.iter().enumerate() {
        assert_eq!(*t, 0.1 * sample_idx as f64);
        assert!(t <= time);
    }
}

/// `y' = λ y` with `λ` the real eigenvalue `1/γ` of Radau IIA's `A⁻¹` divided by `h`: the
/// real iteration matrix `1/(γh) - λ` is exactly zero for that step.
struct ResonantGrowth {
    lambda: f64,
}

impl OdeSystem for ResonantGrowth {
    fn n(&self) -> usize {
        1
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = self.lambda * y[0];
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac[0] = self.lambda;
        Ok(())
    }
}

#[test]
fn a_singular_iteration_matrix_is_avoided_by_a_shorter_step_or_reported() {
    let h = 0.01;
    let lambda = 3.637_834_252_744_496 / h;
    // Fixed steps cannot dodge it.
    let config = fixed_step_config(h, OutputGrid::Steps);
    let solution = solve(&mut ResonantGrowth { lambda }, 0.0, &[1.0], 0.1, &config);
    let Some(SolveError::SingularIterationMatrix { time, step, .. }) = solution.failure else {
        panic!(
            "expected SingularIterationMatrix, got {:?}",
            solution.failure
        );
    };
    assert_eq!((time, step), (0.0, h));
    // Adaptive steps halve it and go on (y = e^{λt} grows by e^{3.6} per 0.01 s).
    let mut config = adaptive_config(1e-8, 1e-8, OutputGrid::Times(vec![0.02]));
    config.step_size = StepSize::Adaptive {
        initial: Some(h),
        max: f64::INFINITY,
    };
    let solution = solve(&mut ResonantGrowth { lambda }, 0.0, &[1.0], 0.02, &config);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let exact = (lambda * 0.02).exp();
    let value = solution.last_y().expect("end")[0];
    assert!((value - exact).abs() <= 1e-6 * exact, "{value} vs {exact}");
}

#[test]
fn a_nan_jacobian_entry_is_reported_by_row_and_column() {
    struct NanJacobian;
    impl OdeSystem for NanJacobian {
        fn n(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
            dy[0] = -y[0];
            dy[1] = -y[1];
            Ok(())
        }
        fn has_jacobian(&self) -> bool {
            true
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
            jac.copy_from_slice(&[-1.0, 0.0, f64::NAN, -1.0]);
            Ok(())
        }
    }
    let config = adaptive_config(1e-6, 1e-6, OutputGrid::Steps);
    let solution = solve(&mut NanJacobian, 0.0, &[1.0, 1.0], 1.0, &config);
    let Some(SolveError::Rhs {
        error:
            RhsError::NonFiniteJacobian {
                time,
                row,
                column,
                value,
            },
        ..
    }) = solution.failure
    else {
        panic!("expected NonFiniteJacobian, got {:?}", solution.failure);
    };
    assert_eq!((time, row, column), (0.0, 1, 0));
    assert!(value.is_nan());
}

#[test]
fn invalid_input_fails_before_any_evaluation() {
    let grid = || OutputGrid::Interval(0.1);
    let cases = [
        (adaptive_config(1e-6, 1e-6, grid()), vec![1.0, 2.0], 1.0),
        (adaptive_config(-1e-6, 1e-6, grid()), vec![1.0], 1.0),
        (adaptive_config(0.0, 0.0, grid()), vec![1.0], 1.0),
        (adaptive_config(1e-6, 1e-6, grid()), vec![1.0], -1.0),
    ];
    for (config, y0, t_end) in cases {
        let solution = solve(
            &mut ExponentialDecay { rate: 1.0 },
            0.0,
            &y0,
            t_end,
            &config,
        );
        assert!(
            matches!(solution.failure, Some(SolveError::Input(_))),
            "{:?}",
            solution.failure
        );
        assert_eq!(solution.stats.n_rhs_evals, 0);
    }
}
