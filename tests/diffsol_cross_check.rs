//! Robertson's stiff chemical kinetics solved twice, by independent codes: diffsol's BDF
//! (variable order 1–5, hand-written exact Jacobian, its own Newton and LU) and the emtm
//! pipeline (`tests/stiff/robertson.emtm` compiled to JIT code with its symbolic Jacobian,
//! integrated by Radau IIA).
//! The two must agree with each other at every decade from t = 1 to t = 1e11, both must match
//! the published reference solution at t = 1e11 (IVP test set, Mazzia and Magherini,
//! University of Bari, problem ROBER), and both must keep y1 + y2 + y3 = 1, a linear
//! invariant, which Runge–Kutta and multistep methods preserve up to rounding.
//!
//! Tolerances: rtol = 1e-8 for both, and atol = 1e-20 for both. At t = 1e11, y1 is 2e-8 and
//! y2 is 8e-14 (y2 is slaved to y1 there: k1 y1 ≈ k3 y2² + k2 y2 y3), so an atol near those
//! sizes hands their error to the absolute tolerance: with atol = 1e-14, the model file's
//! value, diffsol's BDF ends 1.1e-6 off the reference in y1 and y2. At 1e-20 every component
//! stays under relative control to the end, which six significant digits need.

use crate::common;

use diffsol::{DenseMatrix, NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{OutputGrid, Radau5};

const ROBERTSON_SOURCE: &str = include_str!("stiff/robertson.emtm");

/// The rate constants k1, k2, k3 (per second), as in the model file.
const RATES: [f64; 3] = [0.04, 1e4, 3e7];
const RTOL: f64 = 1e-8;
/// See the module doc: far below rtol · y1 ≈ 2e-16 at t = 1e11, so y1 (and y2 with it) stays
/// under relative control.
const ATOL: f64 = 1e-20;
const T_END: f64 = 1e11;

/// The IVP test set's reference solution at t = 1e11 (problem ROBER).
const REFERENCE_AT_T_END: [f64; 3] = [
    0.2083340149701255e-07,
    0.8333360770334713e-13,
    0.999_999_979_166_505,
];

/// "Six significant digits": the largest relative difference allowed between the two solvers
/// and between either and the reference.
const AGREEMENT: f64 = 1e-6;
/// The largest |y1 + y2 + y3 − 1|. Both methods keep linear invariants exactly in exact
/// arithmetic, even with unconverged Newton iterations (each column of the exact J sums to
/// zero, so every Newton correction does too); what is left is rounding, measured at most
/// 6.2e-15 (diffsol) and 1.1e-15 (Radau5).
const CONSERVATION: f64 = 1e-13;

/// 1, 10, …, 1e11.
fn decades() -> Vec<f64> {
    (0..=11).map(|k| 10f64.powi(k)).collect()
}

/// Robertson's right-hand side for the rates `k`.
fn robertson_rhs(y: &[f64], k: &[f64], dy: &mut [f64]) {
    let slow = k[0] * y[0];
    let middle = k[1] * y[1] * y[2];
    let fast = k[2] * y[1] * y[1];
    dy[0] = -slow + middle;
    dy[1] = slow - middle - fast;
    dy[2] = fast;
}

/// The product of Robertson's exact Jacobian with `v`:
/// `J = [[-k1, k2 y3, k2 y2], [k1, -k2 y3 - 2 k3 y2, -k2 y2], [0, 2 k3 y2, 0]]`.
fn robertson_jacobian_times(y: &[f64], k: &[f64], v: &[f64], jv: &mut [f64]) {
    let slow = k[0] * v[0];
    let middle = k[1] * (y[2] * v[1] + y[1] * v[2]);
    let fast = 2.0 * k[2] * y[1] * v[1];
    jv[0] = -slow + middle;
    jv[1] = slow - middle - fast;
    jv[2] = fast;
}

/// diffsol's BDF at `times` (the last one is the end); one state per time.
fn diffsol_robertson(times: &[f64]) -> Vec<[f64; 3]> {
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(RTOL)
        .atol([ATOL; 3])
        .p(RATES)
        .rhs_implicit(
            |y: &[f64], k: &[f64], _t, dy: &mut [f64]| robertson_rhs(y, k, dy),
            |y: &[f64], k: &[f64], _t, v: &[f64], jv: &mut [f64]| {
                robertson_jacobian_times(y, k, v, jv)
            },
        )
        .init(
            |_k: &[f64], _t, y0: &mut [f64]| y0.copy_from_slice(&[1.0, 0.0, 0.0]),
            3,
        )
        .build()
        .expect("a valid diffsol problem");
    let mut solver = problem
        .bdf::<NalgebraLU<f64>>()
        .expect("diffsol's BDF starts");
    let (values, _) = solver
        .solve_dense(times)
        .expect("diffsol's BDF reaches 1e11");
    (0..times.len())
        .map(|col| std::array::from_fn(|row| values.get_index(row, col)))
        .collect()
}

/// The compiled model with its symbolic Jacobian, the way implicit runs build it.
fn compiled_robertson() -> CompiledModel {
    let system = common::system(ROBERTSON_SOURCE);
    CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
        .expect("code generation")
}

/// The emtm pipeline (JIT model, Radau5) at `times`.
fn emtm_robertson(times: &[f64]) -> (Vec<[f64; 3]>, Solution) {
    let model = compiled_robertson();
    let config = common::config(RTOL, ATOL, OutputGrid::Times(times.to_vec()));
    let solution = RunPlan::new(&model, T_END, config).simulate(&mut Radau5::new());
    if let Some(failure) = &solution.failure {
        panic!("Radau5 failed on Robertson: {failure}");
    }
    assert_eq!(solution.n_y, 3, "Robertson has three states");
    let states = (0..solution.n_samples())
        .map(|i| {
            let y = solution.y(i).expect("a sample per output time");
            [y[0], y[1], y[2]]
        })
        .collect();
    (states, solution)
}

/// Relative difference of `a` from `b`.
fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_model_file_has_the_rates_state_order_and_jacobian_used_here() {
    let model = compiled_robertson();
    assert_eq!(model.default_inputs().params(), RATES);
    assert_eq!(model.y_names(), ["y1", "y2", "y3"]);
    assert!(model.has_jacobian(), "Radau5 gets the compiled Jacobian");
}

#[test]
fn diffsol_bdf_and_radau5_agree_at_every_decade() {
    let times = decades();
    let theirs = diffsol_robertson(&times);
    let (ours, solution) = emtm_robertson(&times);
    assert_eq!(solution.times, times, "one sample per requested time");
    for ((t, a), b) in times.iter().zip(&ours).zip(&theirs) {
        for component in 0..3 {
            let (ours, theirs) = (a[component], b[component]);
            if theirs.abs() <= ATOL {
                continue;
            }
            let difference = relative_difference(ours, theirs);
            assert!(
                difference <= AGREEMENT,
                "t = {t:e}, y{}: Radau5 {ours:e} vs diffsol {theirs:e} (relative difference \
                 {difference:e})",
                component + 1
            );
        }
    }
}

#[test]
fn both_solvers_match_the_test_set_reference_at_1e11() {
    let times = decades();
    let theirs = diffsol_robertson(&times);
    let (ours, _) = emtm_robertson(&times);
    for (name, last) in [("Radau5", ours.last()), ("diffsol BDF", theirs.last())] {
        let last = last.expect("a state at 1e11");
        for (component, (value, reference)) in last.iter().zip(REFERENCE_AT_T_END).enumerate() {
            let error = relative_difference(*value, reference);
            assert!(
                error <= AGREEMENT,
                "{name}, y{} at 1e11: {value:e} vs reference {reference:e} (relative error \
                 {error:e})",
                component + 1
            );
        }
    }
}

#[test]
fn both_solvers_conserve_the_total() {
    let times = decades();
    let theirs = diffsol_robertson(&times);
    let (ours, _) = emtm_robertson(&times);
    for (name, states) in [("Radau5", &ours), ("diffsol BDF", &theirs)] {
        for (t, y) in times.iter().zip(states) {
            let drift = (y.iter().sum::<f64>() - 1.0).abs();
            assert!(
                drift <= CONSERVATION,
                "{name}: y1 + y2 + y3 - 1 = {drift:e} at t = {t:e}"
            );
        }
    }
}
