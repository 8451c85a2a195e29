//! Tsitouras 5(4) and Verner 7(6) checked against independent references: the Runge–Kutta
//! order conditions of their published tableaus and interpolants (rooted trees), observed
//! convergence orders of the methods and their dense output against analytic solutions
//! (rotation, decay), tolerance proportionality, the periodic Arenstorf orbit, exact landing
//! on `t_end`, grid output and the work per step. Event location is checked with every
//! stepper in `events.rs`.

mod common;

use common::order_conditions::{elementary_weights, rooted_trees, worst_order_residual};
use common::{Rotation, adaptive_config, fixed_step_config, solve_with};
use emtm_runtime::output::Solution;
use emtm_runtime::solvers::{Config, OutputGrid, Solver, Tsit5, Vern7};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::{Arenstorf, ExponentialDecay};

/// What the tests need of a pair's tableau.
struct Tableau {
    name: &'static str,
    nodes: &'static [f64],
    coupling: &'static [&'static [f64]],
    weights: &'static [f64],
    error_weights: &'static [f64],
    n_stages: usize,
    dense: fn(f64) -> Vec<f64>,
    order: usize,
    embedded_order: usize,
    dense_order: usize,
}

const TSIT5: Tableau = Tableau {
    name: "tsit5",
    nodes: Tsit5::NODES,
    coupling: Tsit5::COUPLING,
    weights: Tsit5::WEIGHTS,
    error_weights: Tsit5::ERROR_WEIGHTS,
    n_stages: Tsit5::N_STAGES,
    dense: Tsit5::dense_output_weights,
    order: 5,
    embedded_order: 4,
    dense_order: 4,
};

const VERN7: Tableau = Tableau {
    name: "vern7",
    nodes: Vern7::NODES,
    coupling: Vern7::COUPLING,
    weights: Vern7::WEIGHTS,
    error_weights: Vern7::ERROR_WEIGHTS,
    n_stages: Vern7::N_STAGES,
    dense: Vern7::dense_output_weights,
    order: 7,
    embedded_order: 6,
    // Verner's published interpolant meets the conditions of order 7 only to 2.8e-7 (two
    // independent transcriptions of his table agree digit for digit), those up to 6 to
    // rounding: see `verners_interpolant_has_a_small_order_7_defect`.
    dense_order: 6,
};

const PAIRS: [Tableau; 2] = [TSIT5, VERN7];

impl Tableau {
    /// The method's stages and the new point (whose row is the weights).
    fn method_rows(&self) -> &'static [&'static [f64]] {
        &self.coupling[..=self.n_stages]
    }

    /// `b̂ = b - e`, over the method's stages and the new point.
    fn embedded_weights(&self) -> Vec<f64> {
        (0..=self.n_stages)
            .map(|idx| {
                let b = self.weights.get(idx).copied().unwrap_or(0.0);
                b - self.error_weights.get(idx).copied().unwrap_or(0.0)
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// The tableaus.

#[test]
fn rows_sum_to_the_nodes_and_the_tableaus_are_explicit() {
    for pair in &PAIRS {
        assert_eq!(pair.nodes.len(), pair.coupling.len(), "{}", pair.name);
        for (stage_idx, row) in pair.coupling.iter().enumerate() {
            assert_eq!(
                row.len(),
                stage_idx,
                "{}: row {stage_idx} is explicit",
                pair.name
            );
            let row_sum: f64 = row.iter().sum();
            let node = pair.nodes[stage_idx];
            // Measured ≤ 3e-16 (tsit5) and 4e-15 (vern7, rows of ±150 cancelling).
            assert!(
                (row_sum - node).abs() <= 2e-14,
                "{} row {stage_idx}: {row_sum} vs {node}",
                pair.name
            );
        }
        // The new point's row is the weights.
        assert_eq!(pair.coupling[pair.n_stages], pair.weights, "{}", pair.name);
        let sum: f64 = pair.weights.iter().sum();
        let error_sum: f64 = pair.error_weights.iter().sum();
        assert!((sum - 1.0).abs() <= 1e-15, "{}: Σ b = {sum}", pair.name);
        assert!(error_sum.abs() <= 1e-15, "{}: Σ e = {error_sum}", pair.name);
    }
}

#[test]
fn quadrature_conditions_hold_up_to_the_order_and_not_beyond() {
    for pair in &PAIRS {
        let quadrature = |k: i32| -> f64 {
            pair.weights
                .iter()
                .zip(pair.nodes)
                .map(|(b, c)| b * c.powi(k - 1))
                .sum()
        };
        for k in 1..=pair.order as i32 {
            let value = quadrature(k);
            assert!(
                (value - 1.0 / f64::from(k)).abs() <= 1e-14,
                "{}: Σ b c^{} = {value}",
                pair.name,
                k - 1
            );
        }
        let beyond = pair.order as i32 + 1;
        let value = quadrature(beyond);
        assert!(
            (value - 1.0 / f64::from(beyond)).abs() > 1e-6,
            "{}: Σ b c^{} = {value}, the order would be higher than published",
            pair.name,
            beyond - 1
        );
    }
}

#[test]
fn all_order_conditions_of_solution_and_estimate_hold() {
    for pair in &PAIRS {
        let trees = rooted_trees(pair.order + 1);
        let weights = elementary_weights(&trees, pair.method_rows());
        let residual = worst_order_residual(pair.weights, &weights, pair.order, |_| 1.0);
        let embedded = pair.embedded_weights();
        let embedded_residual =
            worst_order_residual(&embedded, &weights, pair.embedded_order, |_| 1.0);
        let n_conditions = weights.iter().filter(|w| w.0 <= pair.order).count();
        println!(
            "{}: {n_conditions} conditions, residual {residual:e}, embedded {embedded_residual:e}",
            pair.name
        );
        // Measured 1.0e-14 and 8.9e-15 (tsit5, 16 published digits), 3e-16 (vern7, 40 digits).
        assert!(residual <= 5e-14, "{}: {residual:e}", pair.name);
        assert!(
            embedded_residual <= 5e-14,
            "{}: {embedded_residual:e}",
            pair.name
        );
        // One order more fails for both, so the estimate is of order p̂ + 1 exactly.
        let above = worst_order_residual(pair.weights, &weights, pair.order + 1, |_| 1.0);
        let embedded_above =
            worst_order_residual(&embedded, &weights, pair.embedded_order + 1, |_| 1.0);
        assert!(
            above > 1e-6 && embedded_above > 1e-6,
            "{}: {above:e} {embedded_above:e}",
            pair.name
        );
    }
}

#[test]
fn dense_output_satisfies_its_order_conditions_at_every_theta() {
    for pair in &PAIRS {
        let trees = rooted_trees(pair.dense_order + 1);
        let weights = elementary_weights(&trees, pair.coupling);
        let mut worst: f64 = 0.0;
        let mut above: f64 = f64::INFINITY;
        for theta in [0.1, 0.25, 0.5, 0.77, 0.9] {
            let continuous = (pair.dense)(theta);
            // y(t + θh) - y(t) = Σ_t θ^|t| h^|t| F(t) / (γ(t) σ(t)), so Σ b_i(θ) Φ_i = θ^|t| / γ.
            let scale = |order: usize| theta.powi(order as i32);
            worst = worst.max(worst_order_residual(
                &continuous,
                &weights,
                pair.dense_order,
                scale,
            ));
            above = above.min(worst_order_residual(
                &continuous,
                &weights,
                pair.dense_order + 1,
                scale,
            ));
        }
        println!(
            "{} dense residual {worst:e} (order {})",
            pair.name, pair.dense_order
        );
        // Measured 7.6e-15 (tsit5) and 8.7e-14 (vern7).
        assert!(worst <= 5e-13, "{}: {worst:e}", pair.name);
        assert!(
            above > 1e-8,
            "{}: of higher order than published",
            pair.name
        );
        // At θ = 1 the interpolant is the step's own solution.
        let at_end = (pair.dense)(1.0);
        for (stage_idx, weight) in at_end.iter().enumerate() {
            let b = pair.weights.get(stage_idx).copied().unwrap_or(0.0);
            assert!(
                (weight - b).abs() <= 1e-13,
                "{} stage {stage_idx}: {weight} vs {b}",
                pair.name
            );
        }
    }
}

#[test]
fn verners_interpolant_has_a_small_order_7_defect() {
    let trees = rooted_trees(8);
    let weights = elementary_weights(&trees, VERN7.coupling);
    for theta in [0.1, 0.5, 0.9] {
        let continuous = Vern7::dense_output_weights(theta);
        let scale = |order: usize| theta.powi(order as i32);
        let seventh = worst_order_residual(&continuous, &weights, 7, scale);
        let eighth = worst_order_residual(&continuous, &weights, 8, scale);
        println!("θ = {theta}: order-7 residual {seventh:e}, order-8 {eighth:e}");
        // Measured 1.2e-7, 9.0e-8, 1.5e-7: a hundred times below the order-8 terms
        // (1.5e-5 … 4.1e-5), so in practice the interpolant's error is that of order 7.
        assert!(seventh <= 5e-7, "θ = {theta}: {seventh:e}");
        assert!(
            eighth >= 30.0 * seventh,
            "θ = {theta}: {eighth:e} vs {seventh:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Convergence of the implementation.

fn new_solver(name: &str) -> Box<dyn Solver> {
    match name {
        "tsit5" => Box::new(Tsit5::new()),
        _ => Box::new(Vern7::new()),
    }
}

fn solve(
    name: &str,
    system: &mut dyn OdeSystem,
    (t0, y0): (f64, &[f64]),
    t_end: f64,
    config: &Config,
) -> Solution {
    solve_with(new_solver(name).as_mut(), system, (t0, y0), t_end, config)
}

/// Observed orders `log2(e(h) / e(h/2))` of `error(step)` over `steps`, each halving.
fn observed_orders(steps: &[f64], mut error: impl FnMut(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let errors: Vec<f64> = steps.iter().map(|&step| error(step)).collect();
    let orders = errors
        .windows(2)
        .map(|pair| (pair[0] / pair[1]).log2())
        .collect();
    (errors, orders)
}

#[test]
fn fixed_steps_converge_with_the_published_orders() {
    // Steps chosen so the errors stay far above rounding: 1e-7 … 1e-10 (tsit5), 6e-9 …
    // 3e-13 (vern7).
    let cases = [
        ("tsit5", 5.0, [0.05, 0.025, 0.0125]),
        ("vern7", 7.0, [0.1, 0.05, 0.025]),
    ];
    for (name, order, steps) in cases {
        let mut rotation = Rotation { omega: 4.0 };
        let (errors, orders) = observed_orders(&steps, |step| {
            let config = fixed_step_config(step, OutputGrid::Steps);
            let solution = solve(name, &mut rotation, (0.0, &[1.0, 0.0]), 2.0, &config);
            assert!(solution.is_complete(), "{:?}", solution.failure);
            rotation.max_error(&solution)
        });
        println!("{name} rotation: errors {errors:?}, orders {orders:?}");
        for observed in &orders {
            assert!(
                (observed - order).abs() <= 0.3,
                "{name}: observed order {observed}, published {order}"
            );
        }
    }
}

#[test]
fn dense_output_converges_with_its_order_inside_a_step() {
    // The interpolant's error at mid-step is O(h^(q+1)) for a q-th order interpolant (the
    // step's own error is O(h^(p+1)) with p ≥ q, and smaller).
    let cases = [
        ("tsit5", 4.0, [0.4, 0.2, 0.1]),
        ("vern7", 7.0, [1.0, 0.5, 0.25]),
    ];
    for (name, dense_order, steps) in cases {
        let rotation = Rotation { omega: 1.0 };
        let (errors, orders) = observed_orders(&steps, |step| {
            let mut solver = new_solver(name);
            let config = fixed_step_config(step, OutputGrid::Times(vec![0.0, 0.37 * step, step]));
            let mut system = Rotation { omega: 1.0 };
            let solution = solve_with(
                solver.as_mut(),
                &mut system,
                (0.0, &[1.0, 0.0]),
                step,
                &config,
            );
            assert!(solution.is_complete(), "{:?}", solution.failure);
            rotation.error_at(&solution, 1)
        });
        println!("{name} dense: errors {errors:?}, orders {orders:?}");
        for observed in orders {
            assert!(
                observed >= dense_order + 1.0 - 0.3 && observed <= dense_order + 2.5,
                "{name}: interpolation error order {observed}, expected {}",
                dense_order + 1.0
            );
        }
    }
}

#[test]
fn global_error_follows_the_tolerance() {
    for name in ["tsit5", "vern7"] {
        let mut rotation = Rotation { omega: 2.0 };
        for rtol in [1e-6, 1e-8, 1e-10] {
            let config = adaptive_config(rtol, rtol, OutputGrid::Interval(0.1));
            let solution = solve(name, &mut rotation, (0.0, &[1.0, 0.0]), 10.0, &config);
            assert!(solution.is_complete(), "{:?}", solution.failure);
            let error = rotation.max_error(&solution);
            println!("{name} rtol {rtol:e}: max error on the grid {error:e}");
            // Local error control gives global errors of about 0.1 … 10 tol over ten
            // periods; the grid values come from the dense output.
            assert!(
                error <= 30.0 * rtol && error >= 1e-3 * rtol,
                "{name}: {error:e}"
            );
        }
    }
}

#[test]
fn arenstorf_orbit_closes() {
    // After one period the state returns to the start (a closed form); at tolerance 1e-10
    // both close it to within 1e-5 in position.
    for name in ["tsit5", "vern7"] {
        let y0 = Arenstorf::initial_state();
        let config = adaptive_config(1e-10, 1e-10, OutputGrid::Steps);
        let solution = solve(name, &mut Arenstorf, (0.0, &y0), Arenstorf::PERIOD, &config);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let last = solution.y(solution.n_samples() - 1).expect("sample exists");
        let distance = (last[0] - y0[0]).hypot(last[1] - y0[1]);
        println!(
            "{name}: {} steps, {} evaluations, closes to {distance:e}",
            solution.stats.n_accepted_steps, solution.stats.n_rhs_evals
        );
        assert!(distance <= 1e-5, "{name}: {distance:e}");
    }
}

#[test]
fn t_end_is_landed_bitwise_and_the_work_per_step_is_the_methods() {
    let t0 = 0.1;
    let t_end = 7.0 / 3.0;
    for (name, per_accepted, per_rejected, dense_stages) in
        [("tsit5", 6, 6, 0), ("vern7", 10, 9, 5)]
    {
        let mut decay = ExponentialDecay { rate: 0.3 };
        let config = adaptive_config(1e-9, 1e-12, OutputGrid::Steps);
        let at_steps = solve(name, &mut decay, (t0, &[2.0]), t_end, &config);
        assert!(at_steps.is_complete(), "{:?}", at_steps.failure);
        assert_eq!(
            at_steps.times.last().map(|t| t.to_bits()),
            Some(t_end.to_bits())
        );
        let stats = at_steps.stats;
        // The start and the starting-step heuristic, then the method's evaluations.
        assert_eq!(
            stats.n_rhs_evals,
            2 + per_accepted * stats.n_accepted_steps + per_rejected * stats.n_rejected_steps,
            "{name}: {stats:?}"
        );
        // A grid inside the steps costs the dense output's extra stages in each step that
        // holds a grid time, and changes nothing else.
        let grid = adaptive_config(1e-9, 1e-12, OutputGrid::Interval(0.3));
        let on_grid = solve(name, &mut decay, (t0, &[2.0]), t_end, &grid);
        assert_eq!(on_grid.stats.n_accepted_steps, stats.n_accepted_steps);
        let interpolated_steps = (1..at_steps.n_samples())
            .filter(|&idx| {
                let (start, end) = (at_steps.times[idx - 1], at_steps.times[idx]);
                (0..10).any(|k| {
                    let t = t0 + 0.3 * f64::from(k);
                    t > start && t < end
                })
            })
            .count() as u64;
        assert_eq!(
            on_grid.stats.n_rhs_evals,
            stats.n_rhs_evals + dense_stages * interpolated_steps,
            "{name}"
        );
        for idx in 0..on_grid.n_samples() {
            let value = on_grid.y(idx).expect("sample exists")[0];
            let exact = 2.0 * (-0.3 * (on_grid.times[idx] - t0)).exp();
            assert!(
                (value - exact).abs() <= 1e-8 * exact,
                "{name}: {value} vs {exact}"
            );
        }
    }
}
