//! Mass-matrix models through `MechanicalSystem`: analytic oscillator solutions, energy
//! conservation, and the failures a model can cause (singular mass matrix, NaN force).

mod common;

use common::{adaptive_config, nan_force_run, singular_mass_run};
use emtm_runtime::error::{InputError, RhsError, SolveError};
use emtm_runtime::integrate::Integrate;
use emtm_runtime::model::Model;
use emtm_runtime::output::Recorder;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid, Solver};
use emtm_runtime::system::MechanicalSystem;
use emtm_runtime::test_models::{
    CoupledOscillators, DegeneratingMass, HarmonicOscillator, NanForceAfter,
};

/// Largest `|E(t) - E(0)| / E(0)` over the recorded `energy` output (column 0).
fn relative_energy_drift(solution: &emtm_runtime::output::Solution) -> f64 {
    let initial = solution.outputs_at(0).expect("t0 is recorded")[0];
    (0..solution.n_samples())
        .map(|idx| {
            ((solution.outputs_at(idx).expect("sample exists")[0] - initial) / initial).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn harmonic_oscillator_matches_cos_and_sin_after_ten_periods() {
    // ω = 2, period π; the velocity start makes both sin and cos terms matter.
    let params = [2.0, 8.0, 1.0, 0.5];
    let t_end = 10.0 * std::f64::consts::PI;
    let config = adaptive_config(1e-10, 1e-12, OutputGrid::Interval(0.1));
    let solution = RunPlan::new(&HarmonicOscillator, t_end, config)
        .with_params(&params)
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);

    let mut max_error: f64 = 0.0;
    for idx in 0..solution.n_samples() {
        let exact = HarmonicOscillator::exact(&params, solution.times[idx]);
        let y = solution.y(idx).expect("sample exists");
        max_error = max_error
            .max((y[0] - exact[0]).abs())
            .max((y[1] - exact[1]).abs());
    }
    // Amplitude ≈ 1.03, so 1e-8 absolute is about 100 · rtol over 10 periods.
    // Measured: 3.2e-10, energy drift 4.0e-10.
    assert!(max_error <= 1e-8, "max error {max_error:e}");
    let drift = relative_energy_drift(&solution);
    assert!(drift <= 1e-8, "energy drift {drift:e}");
}

#[test]
fn coupled_oscillators_match_the_modal_solution() {
    // a = 2, c = 1 (strongly coupled mass), k1 = 3, k2 = 0.5; released from rest.
    let params = [2.0, 1.0, 3.0, 0.5, 1.0, -0.2];
    let config = adaptive_config(1e-10, 1e-12, OutputGrid::Interval(0.05));
    let solution = RunPlan::new(&CoupledOscillators, 20.0, config)
        .with_params(&params)
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);

    let mut max_error: f64 = 0.0;
    for idx in 0..solution.n_samples() {
        let exact = CoupledOscillators::exact(&params, solution.times[idx]);
        let y = solution.y(idx).expect("sample exists");
        for (value, reference) in y.iter().zip(exact) {
            max_error = max_error.max((value - reference).abs());
        }
    }
    assert!(max_error <= 1e-8, "max error {max_error:e}");
    let drift = relative_energy_drift(&solution);
    assert!(drift <= 1e-8, "energy drift {drift:e}");
}

#[test]
fn system_counts_the_same_evaluations_as_the_solver() {
    let params = [2.0, 1.0, 3.0, 0.5, 1.0, -0.2];
    let mut system =
        MechanicalSystem::new(&CoupledOscillators, &CoupledOscillators.inputs(&params))
            .expect("6 parameters");
    let y0 = system.initial_state();
    assert_eq!(y0, vec![1.0, -0.2, 0.0, 0.0]);
    let mut recorder = Recorder::new(4);
    let config = adaptive_config(1e-6, 1e-9, OutputGrid::Steps);
    let stats = Dopri5::new()
        .integrate(&mut system, 0.0, &y0, 1.0, &config, &mut recorder)
        .expect("smooth problem")
        .stats;
    assert_eq!(system.n_evals(), stats.n_rhs_evals);
}

#[test]
fn degenerating_mass_matrix_fails_at_the_singular_time() {
    let solution = singular_mass_run(&mut Dopri5::new());

    let message = solution
        .failure
        .as_ref()
        .expect("failed")
        .describe(&DegeneratingMass.y_names());
    assert!(
        message.starts_with("mass matrix is not positive definite at t = "),
        "{message}"
    );
    assert!(message.contains("coordinate q2"), "{message}");
    assert!(message.contains("der(q1) = 1"), "{message}");
}

#[test]
fn singular_mass_matrix_at_the_start_fails_immediately() {
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
    // t_s = -1: the mass matrix is already indefinite at t = 0.
    let solution = RunPlan::new(&DegeneratingMass, 3.0, config)
        .with_params(&[-1.0])
        .simulate(&mut Dopri5::new());
    let Some(SolveError::Rhs {
        error: RhsError::SingularMass {
            time, pivot_index, ..
        },
        ..
    }) = solution.failure
    else {
        panic!("expected SingularMass, got {:?}", solution.failure);
    };
    assert_eq!((time, pivot_index), (0.0, 1));
    assert_eq!(solution.stats.n_rhs_evals, 1);
    // Only y0 itself, which is a valid state.
    assert_eq!(solution.times, vec![0.0]);
}

#[test]
fn nan_force_fails_near_its_onset_with_the_trajectory_before_it() {
    let solution = nan_force_run(&mut Dopri5::new());
    let message = solution
        .failure
        .as_ref()
        .expect("failed")
        .describe(&NanForceAfter.y_names());
    assert!(
        message.starts_with("derivative of der(q) is NaN at t = 1.5"),
        "{message}"
    );
}

#[test]
fn wrong_parameter_count_is_an_input_failure() {
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
    let solution = RunPlan::new(&HarmonicOscillator, 1.0, config)
        .with_params(&[1.0])
        .simulate(&mut Dopri5::new());
    assert_eq!(
        solution.failure,
        Some(SolveError::Input(InputError::Length {
            what: "parameters",
            expected: 4,
            found: 1
        }))
    );
    assert_eq!(solution.n_samples(), 0);
}

/// An output interval longer than the run still records its start and its end, on both
/// solvers; so does a run shorter than the snapping tolerance of an ordinary interval.
#[test]
fn an_interval_longer_than_the_run_records_start_and_end() {
    let params = [2.0, 8.0, 1.0, 0.0];
    for (t_end, interval) in [(1.0, 1e10), (1e-11, 1.0), (1.0, 1.0), (1.0, 0.6)] {
        let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(interval));
        let solvers: [Box<dyn Solver>; 2] = [
            Box::new(Dopri5::new()),
            Box::new(emtm_runtime::solvers::Dop853::new()),
        ];
        for mut solver in solvers {
            let solution = RunPlan::new(&HarmonicOscillator, t_end, config.clone())
                .with_params(&params)
                .simulate(solver.as_mut());
            let expected: &[f64] = if interval == 0.6 {
                &[0.0, 0.6, 1.0]
            } else {
                &[0.0, t_end]
            };
            assert_eq!(
                solution.times, expected,
                "t_end {t_end}, interval {interval}"
            );
        }
    }
}
