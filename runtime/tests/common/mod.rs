//! Helpers shared by the runtime's integration tests.

#![allow(dead_code, reason = "each test file uses a different subset")]

pub mod order_conditions;

use emtm_runtime::error::{RhsError, SolveError};
use emtm_runtime::integrate::Integrate;
use emtm_runtime::output::{Recorder, Solution};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, OutputGrid, Solver, StepSize};
use emtm_runtime::system::OdeSystem;
use emtm_runtime::test_models::{DegeneratingMass, NanForceAfter};

/// `y1' = ω y2`, `y2' = -ω y1` from `(1, 0)`: `y = (cos ωt, -sin ωt)`.
pub struct Rotation {
    pub omega: f64,
}

impl Rotation {
    pub fn error_at(&self, solution: &Solution, sample_idx: usize) -> f64 {
        let t = solution.times[sample_idx];
        let y = solution.y(sample_idx).expect("sample exists");
        let (sin, cos) = (self.omega * t).sin_cos();
        (y[0] - cos).abs().max((y[1] + sin).abs())
    }

    pub fn max_error(&self, solution: &Solution) -> f64 {
        (0..solution.n_samples())
            .map(|idx| self.error_at(solution, idx))
            .fold(0.0, f64::max)
    }
}

impl OdeSystem for Rotation {
    fn n(&self) -> usize {
        2
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = self.omega * y[1];
        dy[1] = -self.omega * y[0];
        Ok(())
    }
}

/// Adaptive steps as `emtm run` takes them ([`Config::adaptive`]).
pub fn adaptive_config(rtol: f64, atol: f64, output: OutputGrid) -> Config {
    Config::adaptive(rtol, atol, output)
}

/// Constant steps of size `step` (no error control).
pub fn fixed_step_config(step: f64, output: OutputGrid) -> Config {
    Config {
        step_size: StepSize::Fixed(step),
        ..Config::adaptive(1e-6, 1e-6, output)
    }
}

/// Integrate `system` with `solver` from `(t0, y0)` to `t_end`, recording every sample.
pub fn solve_with(
    solver: &mut dyn Solver,
    system: &mut dyn OdeSystem,
    (t0, y0): (f64, &[f64]),
    t_end: f64,
    config: &Config,
) -> Solution {
    let mut recorder = Recorder::new(y0.len());
    let result = solver.integrate(system, t0, y0, t_end, config, &mut recorder);
    recorder.finish(result)
}

/// Runs [`NanForceAfter`] (q'' = -q until its force turns NaN at t = 1.5) with `solver` and
/// checks what every solver must do: fail with `NonFinite` for der(q) within 1e-9 of 1.5, and
/// keep every output time before it, each on the exact solution q = cos t to 1e-7. Returns the
/// solution for solver-specific checks.
pub fn nan_force_run(solver: &mut dyn Solver) -> Solution {
    let t_nan = 1.5;
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
    let solution = RunPlan::new(&NanForceAfter, 3.0, config)
        .with_params(&[t_nan])
        .simulate(solver);
    let Some(SolveError::Rhs {
        error: RhsError::NonFinite { time, index, value },
        ..
    }) = solution.failure
    else {
        panic!("expected NonFinite, got {:?}", solution.failure);
    };
    assert!(
        (time - t_nan).abs() <= 1e-9 && time >= t_nan,
        "failure at t = {time}"
    );
    assert_eq!(index, 1, "the derivative of der(q) is the NaN force");
    assert!(value.is_nan());
    let expected_times: Vec<f64> = (0..15).map(|k| 0.1 * f64::from(k)).collect();
    assert_eq!(solution.times, expected_times);
    for idx in 0..solution.n_samples() {
        let q = solution.y(idx).expect("sample exists")[0];
        let error = (q - solution.times[idx].cos()).abs();
        assert!(error <= 1e-7, "q({}) = {q}", solution.times[idx]);
    }
    solution
}

/// Runs [`DegeneratingMass`] (free motion until its mass matrix turns singular at t = 1.5)
/// with `solver` and checks what every solver must do: fail with `SingularMass` for
/// coordinate 1 within 1e-9 of 1.5, report the state there (q1 ≈ 1.5 at unit speed), and keep
/// the 15 output times before it. Returns the solution for solver-specific checks.
pub fn singular_mass_run(solver: &mut dyn Solver) -> Solution {
    let t_singular = 1.5;
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
    let solution = RunPlan::new(&DegeneratingMass, 3.0, config)
        .with_params(&[t_singular])
        .simulate(solver);
    let Some(SolveError::Rhs { error, state }) = &solution.failure else {
        panic!(
            "expected a right-hand-side failure, got {:?}",
            solution.failure
        );
    };
    let RhsError::SingularMass {
        time,
        pivot_index,
        pivot,
        threshold,
        weakest,
        condition_number,
    } = *error
    else {
        panic!("expected SingularMass, got {error:?}");
    };
    // The solver retries shorter steps until the failing stage is within rounding of t_s.
    assert!((time - t_singular).abs() <= 1e-9, "failure at t = {time}");
    assert_eq!(pivot_index, 1);
    assert!(pivot <= threshold);
    // M = [[2, 1], [1, 0.5]] at t_s: its null vector is (−1, 2)/√5, the larger component
    // first and made positive.
    let expected = [(1, 2.0 / 5.0_f64.sqrt()), (0, -1.0 / 5.0_f64.sqrt())];
    assert_eq!(weakest.len(), 2, "weakest direction {weakest:?}");
    for ((index, value), (expected_index, expected_value)) in weakest.iter().zip(expected) {
        assert_eq!(index, expected_index);
        // The components are kept in single precision.
        assert!(
            (value - expected_value).abs() < 1e-6,
            "weakest direction {weakest:?}"
        );
    }
    assert!(
        condition_number > 1e6,
        "condition number {condition_number}"
    );
    assert!((state[0] - t_singular).abs() <= 1e-6, "state {state:?}");
    // All grid points before t_s were recorded: 0.0, 0.1, …, 1.4.
    assert_eq!(solution.n_samples(), 15);
    assert!(solution.times.iter().all(|t| *t < t_singular));
    solution
}
