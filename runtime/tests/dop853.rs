//! DOP853 checked against independent references: the Runge–Kutta order conditions of its
//! published tableau (rooted trees up to order 8), observed convergence orders of the method
//! and of its dense output, analytic solutions (decay, oscillator), the periodic Arenstorf
//! orbit, exact landing on `t_end`, output grids, failure semantics and work snapshots.

mod common;

use common::order_conditions::{elementary_weights, rooted_trees, worst_order_residual};
use common::{
    Rotation, adaptive_config, fixed_step_config, nan_force_run, singular_mass_run, solve_with,
};
use emtm_runtime::error::{RhsError, SolveError};
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::output::{Recorder, Solution};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, Dop853, Dopri5, OutputGrid, Solver, StepSize};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::{Arenstorf, ExponentialDecay, HarmonicOscillator};

fn solve(system: &mut dyn OdeSystem, t0: f64, y0: &[f64], t_end: f64, config: &Config) -> Solution {
    solve_with(&mut Dop853::new(), system, (t0, y0), t_end, config)
}

// ---------------------------------------------------------------------------------------------
// Order conditions (`common::order_conditions`).

/// The coupling rows of the method's 12 stages.
fn method_coupling() -> Vec<&'static [f64]> {
    Dop853::COUPLING[..12]
        .iter()
        .map(|row| &row[..12])
        .collect()
}

/// The coupling rows of all 16 stages.
fn extended_coupling() -> Vec<&'static [f64]> {
    Dop853::COUPLING.iter().map(|row| &row[..]).collect()
}

#[test]
fn rooted_tree_counts_match_the_known_sequence() {
    // Cayley's numbers of rooted trees: 1, 1, 2, 4, 9, 20, 48, 115 (OEIS A000081).
    let trees = rooted_trees(8);
    let counts: Vec<usize> = (1..=8)
        .map(|order| trees.iter().filter(|tree| tree.order == order).count())
        .collect();
    assert_eq!(counts, vec![1, 1, 2, 4, 9, 20, 48, 115]);
}

#[test]
fn tableau_rows_sum_to_the_nodes_and_quadrature_has_order_8() {
    for (stage_idx, row) in Dop853::COUPLING.iter().enumerate() {
        let row_sum: f64 = row.iter().sum();
        let node = Dop853::NODES[stage_idx];
        // Measured ≤ 4e-15 (rounding of the 30-digit constants and of the sum).
        assert!(
            (row_sum - node).abs() <= 1e-13,
            "row {stage_idx}: {row_sum} vs {node}"
        );
        assert!(row[stage_idx..].iter().all(|a| *a == 0.0), "explicit");
    }
    for k in 1..=8 {
        let quadrature: f64 = Dop853::WEIGHTS
            .iter()
            .zip(&Dop853::NODES)
            .map(|(b, c)| b * c.powi(k - 1))
            .sum();
        assert!(
            (quadrature - 1.0 / f64::from(k)).abs() <= 1e-14,
            "Σ b c^{} = {quadrature}",
            k - 1
        );
    }
    // The 9th quadrature condition must fail, or the order would be higher than published.
    let ninth: f64 = Dop853::WEIGHTS
        .iter()
        .zip(&Dop853::NODES)
        .map(|(b, c)| b * c.powi(8))
        .sum();
    assert!((ninth - 1.0 / 9.0).abs() > 1e-6, "Σ b c^8 = {ninth}");
}

#[test]
fn all_200_order_conditions_up_to_order_8_hold() {
    let trees = rooted_trees(8);
    let weights = elementary_weights(&trees, &method_coupling());
    let residual = worst_order_residual(&Dop853::WEIGHTS, &weights, 8, |_| 1.0);
    println!("order-8 residual {residual:e}");
    assert!(residual <= 1e-13, "worst residual {residual:e}");
}

#[test]
fn embedded_solutions_have_orders_5_and_3() {
    let trees = rooted_trees(6);
    let weights = elementary_weights(&trees, &method_coupling());
    let fifth: Vec<f64> = Dop853::WEIGHTS
        .iter()
        .zip(&Dop853::FIFTH_ORDER_ERROR_WEIGHTS)
        .map(|(b, e)| b - e)
        .collect();
    let fifth_residual = worst_order_residual(&fifth, &weights, 5, |_| 1.0);
    let third_residual = worst_order_residual(&Dop853::THIRD_ORDER_WEIGHTS, &weights, 3, |_| 1.0);
    println!("embedded residuals: 5th {fifth_residual:e}, 3rd {third_residual:e}");
    assert!(fifth_residual <= 1e-13, "5th order: {fifth_residual:e}");
    assert!(third_residual <= 1e-14, "3rd order: {third_residual:e}");
    // Not higher: otherwise the estimates would not be O(h^6) and O(h^4).
    let fifth_at_6 = worst_order_residual(&fifth, &weights, 6, |_| 1.0);
    let third_at_4 = worst_order_residual(&Dop853::THIRD_ORDER_WEIGHTS, &weights, 4, |_| 1.0);
    assert!(
        fifth_at_6 > 1e-6 && third_at_4 > 1e-6,
        "{fifth_at_6:e} {third_at_4:e}"
    );
}

#[test]
fn dense_output_satisfies_the_order_7_conditions_at_every_theta() {
    let trees = rooted_trees(7);
    let weights = elementary_weights(&trees, &extended_coupling());
    let mut worst: f64 = 0.0;
    for theta in [0.1, 0.25, 0.5, 0.77, 0.9, 1.0] {
        let continuous = Dop853::dense_output_weights(theta);
        // y(t + θh) - y(t) = Σ_t θ^|t| h^|t| F(t) / (γ(t) σ(t)), so Σ b_i(θ) Φ_i = θ^|t| / γ.
        worst = worst.max(worst_order_residual(&continuous, &weights, 7, |order| {
            theta.powi(order as i32)
        }));
    }
    println!("dense residual {worst:e}");
    assert!(worst <= 1e-12, "worst residual {worst:e}");
    // At θ = 1 the interpolant is the step's own solution.
    let at_end = Dop853::dense_output_weights(1.0);
    for (stage_idx, weight) in at_end.iter().enumerate() {
        let b = Dop853::WEIGHTS.get(stage_idx).copied().unwrap_or(0.0);
        assert!(
            (weight - b).abs() <= 1e-15,
            "stage {stage_idx}: {weight} vs {b}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Convergence of the implementation.

#[test]
fn fixed_steps_converge_with_eighth_order() {
    let mut rotation = Rotation { omega: 4.0 };
    let errors: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&step| {
            let config = fixed_step_config(step, OutputGrid::Steps);
            let solution = solve(&mut rotation, 0.0, &[1.0, 0.0], 2.0, &config);
            assert!(solution.is_complete(), "{:?}", solution.failure);
            rotation.max_error(&solution)
        })
        .collect();
    println!("fixed-step errors {errors:?}");
    for pair in errors.windows(2) {
        let observed_order = (pair[0] / pair[1]).log2();
        // Measured 8.02 and 8.01; a wrong tableau entry drops the order to 7 or below.
        assert!(
            (7.7..=8.5).contains(&observed_order),
            "observed order {observed_order} from errors {errors:?}"
        );
    }
}

#[test]
fn dense_output_has_order_7_within_one_step() {
    // One step from the exact start, so the interpolation error is the local one, O(h^8) for a
    // 7th-order interpolant, while the step end is O(h^9).
    let mut rotation = Rotation { omega: 1.0 };
    let mut dense_errors = Vec::new();
    let mut end_errors = Vec::new();
    for step in [1.0, 0.5, 0.25] {
        let times = vec![0.3 * step, 0.7 * step, step];
        let config = fixed_step_config(step, OutputGrid::Times(times.clone()));
        let solution = solve(&mut rotation, 0.0, &[1.0, 0.0], step, &config);
        assert_eq!(solution.times, times);
        assert_eq!(solution.stats.n_accepted_steps, 1);
        dense_errors.push(
            rotation
                .error_at(&solution, 0)
                .max(rotation.error_at(&solution, 1)),
        );
        end_errors.push(rotation.error_at(&solution, 2));
    }
    println!("dense errors {dense_errors:?}, end errors {end_errors:?}");
    // Measured ratios 255 and 256 (local order 8, i.e. a 7th-order interpolant) for the
    // interpolated values, 450 and 496 (order 9) at the step end.
    for pair in dense_errors.windows(2) {
        let local_order = (pair[0] / pair[1]).log2();
        assert!((7.7..=8.4).contains(&local_order), "{dense_errors:?}");
    }
    for pair in end_errors.windows(2) {
        let local_order = (pair[0] / pair[1]).log2();
        assert!((8.5..=9.5).contains(&local_order), "{end_errors:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Adaptive runs against analytic solutions.

#[test]
fn decay_global_error_is_proportional_to_rtol() {
    let mut decay = ExponentialDecay { rate: 1.0 };
    for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
        // atol far below rtol · |y| on [0, 10], so the relative tolerance rules.
        let config = adaptive_config(rtol, rtol * 1e-8, OutputGrid::Interval(0.5));
        let solution = solve(&mut decay, 0.0, &[1.0], 10.0, &config);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let exact = decay.exact(1.0, 10.0);
        let last = solution.last_y().expect("t_end is recorded")[0];
        let relative_error = ((last - exact) / exact).abs();
        // Measured 0.49–0.62 · rtol; C = 5 leaves room for platform rounding, not for a bug.
        assert!(
            relative_error <= 5.0 * rtol && relative_error >= 0.01 * rtol,
            "rtol {rtol:e}: relative error {relative_error:e}"
        );
        for idx in 0..solution.n_samples() {
            let exact = decay.exact(1.0, solution.times[idx]);
            let value = solution.y(idx).expect("sample exists")[0];
            assert!(((value - exact) / exact).abs() <= 5.0 * rtol);
        }
    }
}

#[test]
fn harmonic_oscillator_error_is_proportional_to_rtol() {
    // ω = 2, ten periods; the velocity start makes both sin and cos terms matter.
    let params = [2.0, 8.0, 1.0, 0.5];
    let t_end = 10.0 * std::f64::consts::PI;
    for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
        let config = adaptive_config(rtol, rtol * 1e-2, OutputGrid::Interval(0.1));
        let solution = RunPlan::new(&HarmonicOscillator, t_end, config)
            .with_params(&params)
            .simulate(&mut Dop853::new());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let mut max_error: f64 = 0.0;
        for idx in 0..solution.n_samples() {
            let exact = HarmonicOscillator::exact(&params, solution.times[idx]);
            let y = solution.y(idx).expect("sample exists");
            max_error = max_error
                .max((y[0] - exact[0]).abs())
                .max((y[1] - exact[1]).abs());
        }
        // Amplitude ≈ 1.03; measured 8.8–9.4 · rtol after ten periods of error accumulation.
        assert!(max_error <= 30.0 * rtol, "rtol {rtol:e}: {max_error:e}");
    }
}

fn arenstorf_run(solver: &mut dyn Solver, rtol: f64, atol: f64) -> (f64, Solution) {
    let y0 = Arenstorf::initial_state();
    let mut recorder = Recorder::new(4);
    let config = adaptive_config(rtol, atol, OutputGrid::Steps);
    let result = solver.integrate(
        &mut Arenstorf,
        0.0,
        &y0,
        Arenstorf::PERIOD,
        &config,
        &mut recorder,
    );
    let solution = recorder.finish(result);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let y_end = solution.last_y().expect("t_end is recorded");
    let error = y_end
        .iter()
        .zip(y0)
        .map(|(value, start)| (value - start).abs())
        .fold(0.0, f64::max);
    (error, solution)
}

#[test]
fn arenstorf_orbit_closes_at_tolerance_1e_10_where_dopri5_does_not() {
    let (error, solution) = arenstorf_run(&mut Dop853::new(), 1e-10, 1e-10);
    let (dopri5_error, dopri5_solution) = arenstorf_run(&mut Dopri5::new(), 1e-10, 1e-10);
    println!(
        "dop853 {error:e} {:?}; dopri5 {dopri5_error:e} {:?}",
        solution.stats, dopri5_solution.stats
    );
    // Measured 8.6e-7 (in x') with 176 accepted + 61 rejected steps, 2785 evaluations;
    // DOPRI5 misses with 2.4e-6 after 841 + 2 steps and 5060 evaluations.
    assert!(error <= 1e-6, "return error {error:e}");
    assert!(dopri5_error > 1e-6, "dopri5 return error {dopri5_error:e}");
    assert!(solution.stats.n_rhs_evals * 3 <= dopri5_solution.stats.n_rhs_evals * 2);
}

#[test]
fn arenstorf_at_tolerance_1e_7_snapshot() {
    // Hairer's DR_DOP853 example driver integrates Van der Pol, not Arenstorf, so there is no
    // published count to compare with; this snapshot guards the controller. For scale, DOPRI5
    // needs 216 + 24 steps and 1442 evaluations here (tests/stats_snapshot.rs).
    let (error, solution) = arenstorf_run(&mut Dop853::new(), 1e-7, 1e-7);
    assert_eq!(
        solution.stats,
        Stats {
            n_accepted_steps: 83,
            n_rejected_steps: 33,
            // f0 and the starting step, 12 per accepted and 11 per rejected attempt.
            n_rhs_evals: 2 + 12 * 83 + 11 * 33,
            n_output_points: 84,
            ..Stats::default()
        }
    );
    // Measured 6.7e-4, half of DOPRI5's 1.4e-3 at this tolerance.
    assert!(error <= 1e-3, "return error {error:e}");
}

#[test]
fn exponential_decay_at_rtol_1e_8_snapshot() {
    let config = adaptive_config(1e-8, 1e-16, OutputGrid::Steps);
    let at_steps = solve(
        &mut ExponentialDecay { rate: 1.0 },
        0.0,
        &[1.0],
        10.0,
        &config,
    );
    assert_eq!(
        at_steps.stats,
        Stats {
            n_accepted_steps: 20,
            n_rejected_steps: 0,
            n_rhs_evals: 2 + 12 * 20,
            n_output_points: 21,
            ..Stats::default()
        }
    );
    // A grid inside the steps adds the three dense-output stages per step that holds a grid
    // time, and changes nothing else.
    let config = adaptive_config(1e-8, 1e-16, OutputGrid::Interval(0.5));
    let on_grid = solve(
        &mut ExponentialDecay { rate: 1.0 },
        0.0,
        &[1.0],
        10.0,
        &config,
    );
    let steps_with_interior_points = (1..at_steps.n_samples())
        .filter(|&idx| {
            let (start, end) = (at_steps.times[idx - 1], at_steps.times[idx]);
            (1..20).any(|k| {
                let t = 0.5 * f64::from(k);
                t > start && t < end
            })
        })
        .count() as u64;
    assert_eq!(on_grid.stats.n_accepted_steps, 20);
    assert_eq!(
        on_grid.stats.n_rhs_evals,
        at_steps.stats.n_rhs_evals + 3 * steps_with_interior_points
    );
    assert_eq!(on_grid.stats.n_output_points, 21);
}

// ---------------------------------------------------------------------------------------------
// Grid, t_end and failures.

#[test]
fn t_end_is_landed_bitwise_and_the_grid_is_honoured() {
    let mut decay = ExponentialDecay { rate: 0.3 };
    let t0 = 0.1;
    let t_end = 7.0 / 3.0;
    let times = vec![t0, 0.5, 1.0, 1.0, 2.0, t_end];
    let grids = [
        OutputGrid::Interval(0.3),
        OutputGrid::Steps,
        OutputGrid::Times(times.clone()),
    ];
    for grid in grids {
        let solution = solve(
            &mut decay,
            t0,
            &[2.0],
            t_end,
            &adaptive_config(1e-9, 1e-12, grid),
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
        for idx in 0..solution.n_samples() {
            let value = solution.y(idx).expect("sample exists")[0];
            let exact = 2.0 * (-0.3 * (solution.times[idx] - t0)).exp();
            assert!((value - exact).abs() <= 1e-8 * exact, "{value} vs {exact}");
        }
    }
    let interval = solve(
        &mut decay,
        t0,
        &[2.0],
        t_end,
        &adaptive_config(1e-9, 1e-12, OutputGrid::Interval(0.3)),
    );
    let expected: Vec<f64> = (0..8)
        .map(|k| t0 + 0.3 * f64::from(k))
        .chain([t_end])
        .collect();
    assert_eq!(interval.times, expected);
    let listed = solve(
        &mut decay,
        t0,
        &[2.0],
        t_end,
        &adaptive_config(1e-9, 1e-12, OutputGrid::Times(times.clone())),
    );
    assert_eq!(listed.times, times);
}

#[test]
fn nan_force_fails_near_its_onset_with_the_trajectory_before_it() {
    // Measured q error ≤ 1.6e-8 (1.6 · rtol, the dense output included).
    let _ = nan_force_run(&mut Dop853::new());
}

#[test]
fn degenerating_mass_matrix_fails_at_the_singular_time() {
    let _ = singular_mass_run(&mut Dop853::new());
}

/// `y' = -y`, but the model fails for `t` in `[0.77, 0.78]`: only the dense-output node
/// `c = 7/9` of a unit step from 0 falls inside, the twelve method nodes miss it.
struct FailsInWindow;

impl OdeSystem for FailsInWindow {
    fn n(&self) -> usize {
        1
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        if (0.77..=0.78).contains(&t) {
            return Err(RhsError::NonFinite {
                time: t,
                index: 0,
                value: f64::NAN,
            });
        }
        dy[0] = -y[0];
        Ok(())
    }
}

#[test]
fn failing_dense_stage_retries_the_step_without_losing_grid_times() {
    let grid = || OutputGrid::Times(vec![0.0, 0.5, 1.0]);
    let fixed = solve(
        &mut FailsInWindow,
        0.0,
        &[1.0],
        1.0,
        &fixed_step_config(1.0, grid()),
    );
    let Some(SolveError::Rhs { error, .. }) = fixed.failure else {
        panic!(
            "expected a right-hand-side failure, got {:?}",
            fixed.failure
        );
    };
    assert!(
        (error.time() - 7.0 / 9.0).abs() <= 1e-15,
        "at t = {}",
        error.time()
    );
    assert_eq!(fixed.times, vec![0.0]);

    let mut config = adaptive_config(1e-3, 1e-3, grid());
    config.step_size = StepSize::Adaptive {
        initial: Some(1.0),
        max: f64::INFINITY,
    };
    let adaptive = solve(&mut FailsInWindow, 0.0, &[1.0], 1.0, &config);
    // Whether the shorter steps step over the window or not, t = 0.5 lies before it and must
    // be delivered exactly once.
    assert_eq!(adaptive.times[..2], [0.0, 0.5]);
    assert!((adaptive.y(1).expect("sample exists")[0] - (-0.5_f64).exp()).abs() <= 1e-3);
    match &adaptive.failure {
        None => assert_eq!(adaptive.times, vec![0.0, 0.5, 1.0]),
        Some(SolveError::Rhs { error, .. }) => {
            assert!((0.77..=0.78).contains(&error.time()), "{error:?}");
            assert_eq!(adaptive.times, vec![0.0, 0.5]);
        }
        Some(other) => panic!("unexpected failure {other:?}"),
    }
    assert!(adaptive.stats.n_rejected_steps >= 1, "{:?}", adaptive.stats);
}
