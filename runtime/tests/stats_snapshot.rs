//! Step and evaluation counts of deterministic runs. Any change means the controller, the
//! starting step or the stage count changed: update the numbers only on purpose.

mod common;

use common::adaptive_config;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::output::Recorder;
use emtm_runtime::solvers::{Dopri5, OutputGrid};
use emtm_runtime::test_models::{Arenstorf, ExponentialDecay};

#[test]
fn exponential_decay_at_rtol_1e_6() {
    let mut recorder = Recorder::new(1);
    let config = adaptive_config(1e-6, 1e-14, OutputGrid::Interval(0.5));
    let stats = Dopri5::new()
        .integrate(
            &mut ExponentialDecay { rate: 1.0 },
            0.0,
            &[1.0],
            10.0,
            &config,
            &mut recorder,
        )
        .expect("smooth problem")
        .stats;
    assert_eq!(
        stats,
        Stats {
            n_accepted_steps: 48,
            n_rejected_steps: 0,
            // 2 for the starting step (f0 is reused as k1), 6 per attempt (FSAL).
            n_rhs_evals: 2 + 6 * 48,
            n_output_points: 21,
            ..Stats::default()
        }
    );
}

#[test]
fn arenstorf_at_tolerance_1e_7_matches_hairers_dopri5() {
    // rtol = atol = 1e-7 is the setting of Hairer's DR_DOPRI5 example driver, whose sample
    // output reads `fcn= 1442 step= 240 accpt= 216 rejct= 22` and ends at
    // `Y = 0.9940021016E+00 0.8911185692E-05`. That code does not count rejections before the
    // first accepted step (two here), so our 24 rejections are its 22.
    let mut recorder = Recorder::new(4);
    let config = adaptive_config(1e-7, 1e-7, OutputGrid::Steps);
    let result = Dopri5::new().integrate(
        &mut Arenstorf,
        0.0,
        &Arenstorf::initial_state(),
        Arenstorf::PERIOD,
        &config,
        &mut recorder,
    );
    let solution = recorder.finish(result);
    assert_eq!(
        solution.stats,
        Stats {
            n_accepted_steps: 216,
            n_rejected_steps: 24,
            n_rhs_evals: 1442,
            n_output_points: 217,
            ..Stats::default()
        }
    );
    let y_end = solution.last_y().expect("t_end is recorded");
    // Same step sequence, different rounding (summation order, `powf`): measured deviations
    // are 1.9e-11 and 7.8e-13, against a global error of 1e-3 at this tolerance.
    assert!((y_end[0] - 0.9940021016).abs() <= 1e-10, "x = {}", y_end[0]);
    assert!(
        (y_end[1] - 0.8911185692e-5).abs() <= 1e-11,
        "y = {}",
        y_end[1]
    );
}
