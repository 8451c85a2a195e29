//! Helpers shared by the runtime's integration tests.

use emtm_runtime::solvers::{AbsoluteTolerance, Config, OutputGrid, StepSize};

/// Adaptive steps from Hairer's starting step, no step limit, generous step budget.
pub fn adaptive_config(rtol: f64, atol: f64, output: OutputGrid) -> Config {
    Config {
        rtol,
        atol: AbsoluteTolerance::Scalar(atol),
        step_size: StepSize::Adaptive {
            initial: None,
            max: f64::INFINITY,
        },
        max_steps: 1_000_000,
        output,
    }
}
