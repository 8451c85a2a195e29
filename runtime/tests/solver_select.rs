//! Choosing a solver by name and by the stiffness test at the initial state.

mod common;

use common::adaptive_config;
use emtm_runtime::model::Model;
use emtm_runtime::solvers::select::{TSIT5_MIN_RTOL, auto, explicit_for, spectral_radius};
use emtm_runtime::solvers::{OutputGrid, SolverKind};
use emtm_runtime::system::MechanicalSystem;
use emtm_runtime::test_models::{CartPendulum, HarmonicOscillator, Robertson, StiffLinear};

#[test]
fn solvers_are_found_by_name_and_explicit_means_dopri5() {
    for kind in SolverKind::ALL {
        assert_eq!(SolverKind::by_name(kind.name()), Some(kind));
        assert_eq!(kind.make().name(), kind.name());
    }
    assert_eq!(SolverKind::by_name("explicit"), None);
    assert_eq!(SolverKind::by_name("rk45"), None);
    assert!(SolverKind::Radau5.is_implicit() && !SolverKind::Dop853.is_implicit());
}

#[test]
fn the_explicit_pair_follows_the_tolerance() {
    // The threshold of `explicit_for`, read off the peers benchmark: Tsit5 down to 1e-7.
    assert_eq!(explicit_for(1e-3), SolverKind::Tsit5);
    assert_eq!(explicit_for(1e-6), SolverKind::Tsit5);
    assert_eq!(explicit_for(TSIT5_MIN_RTOL), SolverKind::Tsit5);
    assert_eq!(explicit_for(0.99 * TSIT5_MIN_RTOL), SolverKind::Dop853);
    assert_eq!(explicit_for(1e-10), SolverKind::Dop853);
}

#[test]
fn spectral_radius_of_known_matrices() {
    // A rotation generator has eigenvalues ±iω; a triangular matrix its diagonal.
    let omega = 7.5;
    let radius = spectral_radius(&[0.0, -omega, omega, 0.0], 2);
    assert!((radius - omega).abs() <= 1e-12 * omega, "{radius}");
    let radius = spectral_radius(&[-3.0, 100.0, 5.0, 0.0, -2e4, 1.0, 0.0, 0.0, 0.5], 3);
    assert!((radius - 2e4).abs() <= 1e-10 * 2e4, "{radius}");
    assert_eq!(spectral_radius(&[], 0), 0.0);
}

#[test]
fn a_stiff_linear_system_over_a_long_run_gets_radau5() {
    let config = adaptive_config(1e-6, 1e-9, OutputGrid::Interval(0.1));
    let mut system = StiffLinear {
        slow: 1.0,
        fast: 1e5,
    };
    let choice = auto(&mut system, 0.0, &[1.0, 0.0], 10.0, &config).expect("evaluates");
    assert_eq!(choice.kind, SolverKind::Radau5);
    assert!((choice.spectral_radius - 1e5).abs() <= 1e-9 * 1e5);
    assert!((choice.explicit_step_limit - 3.3e-5).abs() <= 1e-15);
    assert_eq!(
        choice.describe(),
        "radau5 (stiff: spectral radius 1.0e5 1/s, explicit step limit 3.3e-5 s over a 10 s run)"
    );
    // Over a millisecond the stability limit costs only 30 explicit steps: not worth it.
    let choice = auto(&mut system, 0.0, &[1.0, 0.0], 1e-3, &config).expect("evaluates");
    assert_eq!(choice.kind, SolverKind::Dopri5);
    assert!(choice.describe().starts_with("dopri5 (not stiff: "));
}

#[test]
fn mechanical_models_are_tested_with_their_jacobian() {
    let config = adaptive_config(1e-6, 1e-9, OutputGrid::Interval(0.1));
    // ω = 2 rad/s: the oscillator is not stiff (and has no exact Jacobian: differenced).
    let params = [2.0, 8.0, 1.0, 0.0];
    let mut oscillator =
        MechanicalSystem::new(&HarmonicOscillator, &HarmonicOscillator.inputs(&params))
            .expect("ok");
    let y0 = oscillator.initial_state();
    let choice = auto(&mut oscillator, 0.0, &y0, 10.0, &config).expect("evaluates");
    assert_eq!(choice.kind, SolverKind::Dopri5);
    assert!((choice.spectral_radius - 2.0).abs() <= 1e-6, "{choice:?}");
    // The cart pendulum with a 0.1 ms actuator lag: ρ = 1/τ = 1e4 (the mechanical modes are
    // near 5 rad/s), from the exact Jacobian.
    let params = CartPendulum::params(1e-4);
    let mut cart = MechanicalSystem::new(&CartPendulum, &CartPendulum.inputs(&params)).expect("ok");
    let y0 = cart.initial_state();
    let choice = auto(&mut cart, 0.0, &y0, 10.0, &config).expect("evaluates");
    assert_eq!(choice.kind, SolverKind::Radau5);
    assert!(
        (choice.spectral_radius - 1e4).abs() <= 1e-9 * 1e4,
        "{choice:?}"
    );
}

/// Robertson's Jacobian at `y0 = (1, 0, 0)` has the eigenvalues 0, 0 and -0.04: the initial
/// state alone hides the stiffness. Within milliseconds `y2` settles at its quasi-steady
/// level `sqrt(k1 y1 / k3)` (production `k1 y1` = consumption `k3 y2^2`), where with
/// `y3 ≈ 0` the Jacobian's nonzero eigenvalue is about `-2 k3 y2 = -2 sqrt(k1 k3)` = -2191
/// 1/s. The trial must find that (within 2 %: `y3` adds `k2 y3 ≈ 4 1/s` by then), say where,
/// and still give the spectral radius at the start.
#[test]
fn the_trial_finds_the_stiffness_that_the_initial_state_hides() {
    let config = adaptive_config(1e-8, 1e-14, OutputGrid::Interval(1e10));
    let mut system = Robertson;
    let choice =
        auto(&mut system, 0.0, &Robertson::Y0, Robertson::T_END, &config).expect("evaluates");
    assert_eq!(choice.kind, SolverKind::Radau5);
    assert!(
        (choice.initial_spectral_radius - 0.04).abs() <= 1e-12,
        "{choice:?}"
    );
    let quasi_steady = 2.0 * (0.04_f64 * 3e7).sqrt();
    assert!(
        (choice.spectral_radius - quasi_steady).abs() <= 0.02 * quasi_steady,
        "{choice:?}"
    );
    // The radius belongs to a state after the quasi-steady level is reached (its time scale
    // is 1 / 2191 s) and inside the trial.
    assert!(
        choice.spectral_radius_time > 5.0 / quasi_steady
            && choice.spectral_radius_time <= choice.trial.1,
        "{choice:?}"
    );
    let text = choice.describe();
    assert!(
        text.starts_with("radau5 (stiff: spectral radius 2.2e3 1/s at t = ")
            && text.contains(
                " s (4.0e-2 1/s at the start); explicit step limit 1.5e-3 s over a 1e11 s run)"
            ),
        "{text}"
    );
}
