//! The Jacobian of a mechanical model's first-order form, assembled from the model's exact
//! derivatives (`M`, `f`, `g`, `∂f/∂y`, `∂g/∂y`, `∂M/∂q`), against central differences of the
//! right-hand side; and Radau IIA on the model against Dop853.

mod common;

use common::adaptive_config;
use emtm_runtime::error::RhsError;
use emtm_runtime::model::{Dims, Inputs, Model};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dop853, OutputGrid, Radau5};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use emtm_runtime::test_models::{CartPendulum, HarmonicOscillator};

/// `∂F/∂y` by central differences with steps `1e-6 · max(1, |y_j|)`: truncation error
/// O(1e-12) relative for these smooth functions, rounding O(ε / 1e-6) ≈ 2e-10.
fn central_differences(system: &mut dyn OdeSystem, t: f64, y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let mut jac = vec![0.0; n * n];
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    for col in 0..n {
        let step = 1e-6 * y[col].abs().max(1.0);
        let mut shifted = y.to_vec();
        shifted[col] = y[col] + step;
        system.rhs(t, &shifted, &mut plus).expect("rhs");
        shifted[col] = y[col] - step;
        system.rhs(t, &shifted, &mut minus).expect("rhs");
        for row in 0..n {
            jac[row * n + col] = (plus[row] - minus[row]) / (2.0 * step);
        }
    }
    jac
}

#[test]
fn the_assembled_jacobian_matches_central_differences() {
    let params = CartPendulum::params(0.05);
    let mut system = MechanicalSystem::new(&CartPendulum, &CartPendulum.inputs(&params))
        .expect("valid parameters");
    assert!(system.has_jacobian());
    let states = [
        [0.1, 1.0, 0.0, 0.0, 0.0],
        [-0.3, 2.5, 1.2, -3.0, 4.0],
        [0.7, -0.4, -2.0, 5.0, -1.5],
    ];
    for (idx, y) in states.iter().enumerate() {
        let t = 0.37 * idx as f64;
        let mut exact = vec![0.0; 25];
        system.jacobian(t, y, &mut exact).expect("finite Jacobian");
        let reference = central_differences(&mut system, t, y);
        // Relative to the largest entry of the row, so exact zeros compare too (measured
        // worst relative difference of an entry 1.9e-9).
        for row in 0..5 {
            let scale = (0..5)
                .map(|col| reference[row * 5 + col].abs())
                .fold(1e-300, f64::max);
            for col in 0..5 {
                let (a, b) = (exact[row * 5 + col], reference[row * 5 + col]);
                assert!(
                    (a - b).abs() <= 1e-6 * scale,
                    "state {idx}, entry ({row}, {col}): {a} vs {b}"
                );
            }
        }
        // The coordinate rows are [0, I, 0] exactly.
        assert_eq!(&exact[..5], &[0.0, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(&exact[5..10], &[0.0, 0.0, 0.0, 1.0, 0.0]);
    }
}

#[test]
fn a_model_without_derivatives_has_no_jacobian() {
    let system = MechanicalSystem::new(&HarmonicOscillator, &HarmonicOscillator.default_inputs())
        .expect("ok");
    assert!(!system.has_jacobian());
}

/// [`CartPendulum`] whose `∂f/∂y` turns NaN in the entry (der(theta), der(x)).
struct NanDerivative;

impl Model for NanDerivative {
    fn dims(&self) -> Dims {
        CartPendulum.dims()
    }
    fn default_inputs(&self) -> Inputs {
        CartPendulum.default_inputs()
    }
    fn y_names(&self) -> Vec<String> {
        CartPendulum.y_names()
    }
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        CartPendulum.initial_state(p, y0);
    }
    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        CartPendulum.eval_dynamics(t, y, p, out);
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn eval_jacobian(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        CartPendulum.eval_jacobian(t, y, p, out);
        // ∂f/∂y starts at 7 (after M, f, g); row 1 (θ's equation), column 2 (der(x)).
        out[7 + 5 + 2] = f64::NAN;
    }
    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

#[test]
fn a_nan_derivative_is_reported_as_the_jacobian_entry_it_spoils() {
    let params = CartPendulum::params(0.05);
    let mut system = MechanicalSystem::new(&NanDerivative, &NanDerivative.inputs(&params))
        .expect("valid parameters");
    let mut jac = vec![0.0; 25];
    let error = system
        .jacobian(0.5, &[0.1, 1.0, 0.0, 0.0, 0.0], &mut jac)
        .expect_err("NaN entry");
    // M⁻¹ mixes the two acceleration rows, so the NaN reaches both; the first is reported.
    let RhsError::NonFiniteJacobian {
        time,
        row,
        column,
        value,
    } = error
    else {
        panic!("expected NonFiniteJacobian, got {error:?}");
    };
    assert_eq!((time, row, column), (0.5, 2, 2));
    assert!(value.is_nan());
    let names = NanDerivative.y_names();
    assert_eq!(
        error.describe(&names),
        "Jacobian entry ∂ der(der(x)) / ∂ der(x) is NaN at t = 0.5"
    );
}

#[test]
fn radau5_on_the_cart_pendulum_matches_dop853() {
    // A fast actuator (τ = 1e-4 s) makes the system stiff; both solvers at tight tolerances
    // agree on the state after 3 s (measured difference ≤ 1.7e-10), Radau in 475 steps and
    // 2 Jacobians, Dop853 in 6070 steps at its stability limit.
    let params = CartPendulum::params(1e-4);
    let config = adaptive_config(1e-10, 1e-12, OutputGrid::Times(vec![3.0]));
    let radau = RunPlan::new(&CartPendulum, 3.0, config.clone())
        .with_params(&params)
        .simulate(&mut Radau5::new());
    let explicit = RunPlan::new(&CartPendulum, 3.0, config)
        .with_params(&params)
        .simulate(&mut Dop853::new());
    assert!(radau.is_complete(), "{:?}", radau.failure);
    assert!(explicit.is_complete(), "{:?}", explicit.failure);
    let (a, b) = (
        radau.last_y().expect("end"),
        explicit.last_y().expect("end"),
    );
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= 1e-7 * y.abs().max(1.0), "{a:?} vs {b:?}");
    }
    // The stiffness costs the explicit solver steps at its stability limit, not Radau.
    assert!(
        radau.stats.n_accepted_steps * 5 < explicit.stats.n_accepted_steps,
        "radau {:?}, dop853 {:?}",
        radau.stats,
        explicit.stats
    );
}
