//! DOPRI5 against analytic solutions: tolerance proportionality, convergence order of the
//! method and of its dense output, exact landing on `t_end`, and the failure paths that do not
//! involve a model.

mod common;

use common::{adaptive_config, fixed_step_config, solve_with};
use emtm_runtime::error::{InputError, RhsError, SolveError};
use emtm_runtime::output::Solution;
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::ExponentialDecay;

fn solve(system: &mut dyn OdeSystem, t0: f64, y0: &[f64], t_end: f64, config: &Config) -> Solution {
    solve_with(&mut Dopri5::new(), system, (t0, y0), t_end, config)
}

fn first_component(solution: &Solution, sample_idx: usize) -> f64 {
    solution.y(sample_idx).expect("sample exists")[0]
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
fn decay_global_error_is_proportional_to_rtol() {
    let mut decay = ExponentialDecay { rate: 1.0 };
    let mut previous_error = f64::INFINITY;
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
        // atol far below rtol · |y| everywhere on [0, 10], so the relative tolerance rules.
        let config = adaptive_config(rtol, rtol * 1e-8, OutputGrid::Interval(0.5));
        let solution = solve(&mut decay, 0.0, &[1.0], 10.0, &config);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let exact = decay.exact(1.0, 10.0);
        let last = solution.last_y().expect("t_end is recorded")[0];
        let relative_error = ((last - exact) / exact).abs();
        // Measured 1.5–2.4 · rtol: the local errors of ~50 steps per decade add up with the
        // damping of the decay. C = 5 leaves room for platform rounding, not for a bug.
        assert!(
            relative_error <= 5.0 * rtol,
            "rtol {rtol:e}: relative error {relative_error:e}"
        );
        // Each 100× tighter rtol must buy close to 100× accuracy (measured 103–127×).
        assert!(
            relative_error * 50.0 <= previous_error,
            "rtol {rtol:e}: error {relative_error:e} vs {previous_error:e} at 100× rtol"
        );
        previous_error = relative_error;
    }
}

#[test]
fn fixed_steps_converge_with_fifth_order() {
    let mut decay = ExponentialDecay { rate: 1.0 };
    let errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&step| {
            let solution = solve(
                &mut decay,
                0.0,
                &[1.0],
                1.0,
                &fixed_step_config(step, OutputGrid::Steps),
            );
            let last = solution.last_y().expect("t_end is recorded")[0];
            (last - decay.exact(1.0, 1.0)).abs()
        })
        .collect();
    for pair in errors.windows(2) {
        let observed_order = (pair[0] / pair[1]).log2();
        // Measured 5.12 and 5.06; a wrong tableau entry drops the order to 4 or below.
        assert!(
            (4.9..=5.3).contains(&observed_order),
            "observed order {observed_order} from errors {errors:?}"
        );
    }
    // On y' = -y one DOPRI5 step multiplies y by its stability polynomial
    // R(z) = Σ_{j≤5} z^j / j! + z⁶/600 at z = -h, so the exact fixed-step result after N steps
    // is R(-h)^N: the error is known in closed form, not just its order. Measured agreement is
    // 5e-17 (rounding), against errors of 1e-9 to 1e-12.
    for (step, error) in [0.1_f64, 0.05, 0.025].iter().zip(&errors) {
        let z = -step;
        let stability = 1.0
            + z
            + z.powi(2) / 2.0
            + z.powi(3) / 6.0
            + z.powi(4) / 24.0
            + z.powi(5) / 120.0
            + z.powi(6) / 600.0;
        let n_steps = (1.0 / step).round() as i32;
        let expected_error = (stability.powi(n_steps) - (-1.0_f64).exp()).abs();
        assert!(
            (error - expected_error).abs() <= 1e-14,
            "h = {step}: error {error:e}, closed form {expected_error:e}"
        );
    }
}

#[test]
fn dense_output_converges_with_fifth_order_between_steps() {
    // Times strictly inside the steps of both step sizes, so every value is interpolated.
    let times: Vec<f64> = (0..10).map(|k| 0.03 + 0.1 * f64::from(k)).collect();
    let mut decay = ExponentialDecay { rate: 1.0 };
    let max_errors: Vec<f64> = [0.1, 0.05]
        .iter()
        .map(|&step| {
            let config = fixed_step_config(step, OutputGrid::Times(times.clone()));
            let solution = solve(&mut decay, 0.0, &[1.0], 1.0, &config);
            assert_eq!(solution.times, times);
            (0..solution.n_samples())
                .map(|idx| (first_component(&solution, idx) - decay.exact(1.0, times[idx])).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let observed_order = (max_errors[0] / max_errors[1]).log2();
    // Without the d_i correction term the interpolant is a cubic Hermite one, order 4 locally
    // (observed ratio ≈ 16); with it the interpolation error is O(h⁵) like the steps.
    assert!(
        observed_order >= 4.6,
        "observed order {observed_order} from {max_errors:?}"
    );
}

#[test]
fn dense_output_is_as_accurate_as_step_points() {
    // y'' = -y as a first-order system, so the error oscillates instead of growing monotonically.
    struct Rotation;
    impl OdeSystem for Rotation {
        fn n(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
    }
    let max_error = |solution: &Solution| {
        (0..solution.n_samples())
            .map(|idx| {
                let t = solution.times[idx];
                let y = solution.y(idx).expect("sample exists");
                (y[0] - t.cos()).abs().max((y[1] + t.sin()).abs())
            })
            .fold(0.0, f64::max)
    };
    let rtol = 1e-8;
    let at_steps = solve(
        &mut Rotation,
        0.0,
        &[1.0, 0.0],
        10.0,
        &adaptive_config(rtol, rtol, OutputGrid::Steps),
    );
    let on_grid = solve(
        &mut Rotation,
        0.0,
        &[1.0, 0.0],
        10.0,
        &adaptive_config(rtol, rtol, OutputGrid::Interval(0.01)),
    );
    // The grid is ~20× denser than the steps, and output must not change the steps taken.
    assert_eq!(on_grid.n_samples(), 1001);
    assert_eq!(
        at_steps.stats.n_accepted_steps,
        on_grid.stats.n_accepted_steps
    );
    assert_eq!(at_steps.stats.n_rhs_evals, on_grid.stats.n_rhs_evals);
    let step_error = max_error(&at_steps);
    let grid_error = max_error(&on_grid);
    assert!(
        grid_error <= 2.0 * step_error && grid_error <= 10.0 * rtol,
        "grid error {grid_error:e}, step-point error {step_error:e}"
    );
}

#[test]
fn t_end_is_landed_bitwise_and_the_grid_has_both_ends() {
    let mut decay = ExponentialDecay { rate: 0.3 };
    let t0 = 0.1;
    let t_end = 7.0 / 3.0;
    let grids = [
        OutputGrid::Interval(0.3),
        OutputGrid::Steps,
        OutputGrid::Times(vec![t0, 1.0, 2.0, t_end]),
    ];
    for grid in grids {
        let solution = solve(
            &mut decay,
            t0,
            &[2.0],
            t_end,
            &adaptive_config(1e-6, 1e-9, grid),
        );
        assert!(solution.is_complete(), "{:?}", solution.failure);
        assert_eq!(
            solution.times.first().map(|t| t.to_bits()),
            Some(t0.to_bits())
        );
        assert_eq!(
            solution.times.last().map(|t| t.to_bits()),
            Some(t_end.to_bits())
        );
        assert!(solution.times.windows(2).all(|pair| pair[0] < pair[1]));
        let last = solution.last_y().expect("t_end is recorded")[0];
        let exact = 2.0 * (-0.3 * (t_end - t0)).exp();
        assert!((last - exact).abs() <= 1e-5 * exact, "{last} vs {exact}");
    }

    // 0.1 + 0.3 k for k = 0..7, then t_end = 2.333…, which is not on the regular grid.
    let interval = solve(
        &mut decay,
        t0,
        &[2.0],
        t_end,
        &adaptive_config(1e-6, 1e-9, OutputGrid::Interval(0.3)),
    );
    assert_eq!(interval.n_samples(), 9);

    let empty_span = solve(
        &mut decay,
        1.0,
        &[2.0],
        1.0,
        &adaptive_config(1e-6, 1e-9, OutputGrid::Interval(0.3)),
    );
    assert!(empty_span.is_complete());
    assert_eq!(empty_span.times, vec![1.0]);
    assert_eq!(empty_span.stats.n_rhs_evals, 0);
}

#[test]
fn blow_up_stops_at_the_singularity_with_the_state() {
    let solution = solve(
        &mut BlowUp,
        0.0,
        &[1.0],
        2.0,
        &adaptive_config(1e-8, 1e-8, OutputGrid::Interval(0.1)),
    );
    let Some(SolveError::StepSizeTooSmall { time, step, state }) = &solution.failure else {
        panic!("expected StepSizeTooSmall, got {:?}", solution.failure);
    };
    // The numerical solution lags the exact one slightly, so it may pass t = 1 by a hair
    // (measured 1 + 1.1e-9) before the step underflows.
    assert!((time - 1.0).abs() <= 1e-6, "failure at t = {time}");
    assert!(*step > 0.0 && *step < 1e-12, "step {step:e}");
    assert!(state[0] > 1e6, "state {state:?}");
    // Every grid point the integration passed was recorded, and nothing after it.
    assert!(solution.n_samples() >= 10);
    for (sample_idx, t) in solution.times.iter().enumerate() {
        assert_eq!(*t, 0.1 * sample_idx as f64);
        assert!(t <= time);
    }
}

#[test]
fn too_many_steps_reports_where_it_stopped() {
    let mut decay = ExponentialDecay { rate: 1.0 };
    let mut config = adaptive_config(1e-10, 1e-12, OutputGrid::Steps);
    config.max_steps = 10;
    let solution = solve(&mut decay, 0.0, &[1.0], 10.0, &config);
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
    assert!((state[0] - decay.exact(1.0, *time)).abs() <= 1e-9);
}

#[test]
fn invalid_input_fails_before_any_evaluation() {
    let mut decay = ExponentialDecay { rate: 1.0 };
    let grid = || OutputGrid::Interval(0.1);
    let cases = [
        (adaptive_config(1e-6, 1e-6, grid()), vec![1.0, 2.0], 1.0),
        (adaptive_config(-1e-6, 1e-6, grid()), vec![1.0], 1.0),
        (adaptive_config(0.0, 0.0, grid()), vec![1.0], 1.0),
        (adaptive_config(1e-6, 1e-6, grid()), vec![1.0], -1.0),
        (
            adaptive_config(1e-6, 1e-6, OutputGrid::Interval(0.0)),
            vec![1.0],
            1.0,
        ),
        (
            adaptive_config(1e-6, 1e-6, OutputGrid::Times(vec![0.5, 0.2])),
            vec![1.0],
            1.0,
        ),
    ];
    for (config, y0, t_end) in cases {
        let solution = solve(&mut decay, 0.0, &y0, t_end, &config);
        assert!(
            matches!(solution.failure, Some(SolveError::Input(_))),
            "{:?}",
            solution.failure
        );
        assert_eq!(solution.stats.n_rhs_evals, 0);
        assert_eq!(solution.n_samples(), 0);
    }
    let solution = solve(
        &mut decay,
        0.0,
        &[1.0, 2.0],
        1.0,
        &adaptive_config(1e-6, 1e-6, grid()),
    );
    assert_eq!(
        solution.failure,
        Some(SolveError::Input(InputError::Length {
            what: "y0",
            expected: 1,
            found: 2
        }))
    );
}
