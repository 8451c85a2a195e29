//! The Arenstorf orbit: a periodic three-body orbit with two close swing-bys, the standard
//! stress test for step-size control. Reference: the orbit is periodic, so after one period
//! the solution must be back at its start.

mod common;

use common::adaptive_config;
use emtm_runtime::integrate::{Integrate, Stats};
use emtm_runtime::output::Recorder;
use emtm_runtime::solvers::{Dopri5, OutputGrid};
use emtm_runtime::test_models::Arenstorf;

fn return_error(rtol: f64, atol: f64) -> (f64, Stats) {
    let y0 = Arenstorf::initial_state();
    let mut recorder = Recorder::new(4);
    let config = adaptive_config(rtol, atol, OutputGrid::Interval(Arenstorf::PERIOD / 8.0));
    let result = Dopri5::new().integrate(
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
    (error, solution.stats)
}

#[test]
fn orbit_closes_after_one_period_at_rtol_1e_10() {
    // atol 1e-12: the velocity passes through zero near the swing-bys, where an atol equal to
    // rtol would loosen control; with atol = rtol = 1e-10 the return error is 2.4e-6.
    let (error, stats) = return_error(1e-10, 1e-12);
    println!("arenstorf rtol 1e-10 atol 1e-12: return error {error:e}, {stats:?}");
    // Measured 4.8e-7 (in the velocity x'; positions close to 3e-9).
    assert!(error <= 1e-6, "return error {error:e}");
    // Measured 1159 accepted steps; far more means the controller wastes work.
    assert!(stats.n_accepted_steps <= 1300, "{stats:?}");
}

#[test]
fn return_error_shrinks_with_rtol() {
    let errors: Vec<f64> = [1e-6, 1e-8, 1e-10, 1e-12]
        .iter()
        .map(|&rtol| return_error(rtol, rtol).0)
        .collect();
    // Measured 4.0e-2, 7.4e-5, 2.4e-6, 3.0e-8: at least 20× per factor 100 in rtol.
    for pair in errors.windows(2) {
        assert!(pair[1] * 20.0 <= pair[0], "{errors:?}");
    }
}
