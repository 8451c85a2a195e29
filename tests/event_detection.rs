//! State events are never missed: a ball bouncing on a floor with no other event to keep the
//! steps short, against the closed-form impact times, under every solver and tolerance; a
//! root function that crosses zero twice inside one long step.

use crate::common;

use common::{compiled_model, config, param_index};
use emtm_compiler::compiled::CompiledModel;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dop853, Dopri5, OutputGrid, Radau5, Solver, Tsit5, Vern7};
use proptest::prelude::*;

/// Only the impact event: free fall is a polynomial every solver integrates exactly, so its
/// steps grow until one spans a whole flight.
const BALL: &str = "
model StateBall {
    param g: m/s^2 = 9.81 m/s^2;
    param e = 0.8;
    param h0: m = 1 m;
    state h: m = h0;
    state v: m/s = 0 m/s;
    der(h) = v;
    der(v) = -g;
    timeline { event impact when h < 0 m { reinit(v, -e * v); } }
}

model JointBall {
    param g: m/s^2 = 9.81 m/s^2;
    param e = 0.8;
    param h0: m = 1 m;
    gravity = [0 m/s^2, 0 m/s^2, -g];
    body ball { mass = 2 kg; }
    joint h: prismatic(world -> ball) { axis = [0, 0, 1]; init = h0; }
    timeline { event impact when h < 0 m { reinit(der(h), -e * der(h)); } }
}
";

const G: f64 = 9.81;

/// Impact times of a ball dropped from `h0` with restitution `e`, up to `t_end`:
/// `t_1 = T = sqrt(2 h0 / g)`, `t_{k+1} = t_k + 2 e^k T`.
fn closed_form_impacts(h0: f64, e: f64, t_end: f64) -> Vec<f64> {
    let first = (2.0 * h0 / G).sqrt();
    let mut times = Vec::new();
    let mut t = first;
    let mut rebound = 1.0;
    while t <= t_end && times.len() < 10_000 {
        times.push(t);
        rebound *= e;
        t += 2.0 * rebound * first;
    }
    times
}

/// The time after which a ball dropped from `h0` with restitution `e` bounces infinitely
/// often.
fn zeno_time(h0: f64, e: f64) -> f64 {
    (2.0 * h0 / G).sqrt() * (1.0 + e) / (1.0 - e)
}

fn solvers() -> [(&'static str, Box<dyn Solver>); 5] {
    [
        ("dopri5", Box::new(Dopri5::new())),
        ("tsit5", Box::new(Tsit5::new())),
        ("vern7", Box::new(Vern7::new())),
        ("dop853", Box::new(Dop853::new())),
        ("radau5", Box::new(Radau5::new())),
    ]
}

fn run_ball(
    model: &CompiledModel,
    solver: &mut dyn Solver,
    (h0, e): (f64, f64),
    t_end: f64,
    rtol: f64,
) -> Solution {
    let mut params = model.default_inputs().params().to_vec();
    params[param_index(model, "h0")] = h0;
    params[param_index(model, "e")] = e;
    let config = config(rtol, rtol * 1e-3, OutputGrid::Interval(t_end / 4.0));
    RunPlan::new(model, t_end, config)
        .with_params(&params)
        .simulate(solver)
}

/// Every impact up to `t_end` fired, none more, the first 20 within `tolerance` s of the
/// closed form. A description of the first disagreement otherwise.
fn check_impacts(solution: &Solution, (h0, e): (f64, f64), t_end: f64) -> Result<(), String> {
    if let Some(failure) = &solution.failure {
        return Err(format!("run failed: {failure}"));
    }
    let fired: Vec<f64> = solution
        .events
        .iter()
        .filter(|record| record.name == "impact")
        .map(|record| record.time)
        .collect();
    let expected = closed_form_impacts(h0, e, t_end);
    // An impact within a few location widths of t_end may fall on either side of it.
    let near_end = |t: f64| (t - t_end).abs() < 1e-9;
    let count_ok = fired.len() == expected.len()
        || (fired.len() + 1 == expected.len() && expected.last().is_some_and(|&t| near_end(t)));
    if !count_ok {
        return Err(format!(
            "{} impacts fired, {} expected up to t_end = {t_end} (first missing near {:?})",
            fired.len(),
            expected.len(),
            expected.get(fired.len())
        ));
    }
    for (k, (&t, &reference)) in fired.iter().zip(&expected).take(20).enumerate() {
        if (t - reference).abs() > 1e-9 {
            return Err(format!(
                "impact {} at {t} s, closed form {reference} s (error {:.2e} s)",
                k + 1,
                t - reference
            ));
        }
    }
    Ok(())
}

#[test]
fn a_lone_bouncing_ball_meets_every_closed_form_impact_under_every_solver_and_tolerance() {
    let (h0, e) = (1.0, 0.8);
    let zeno = zeno_time(h0, e);
    // From one bounce to 32 of them, 3.6 ms before the Zeno time.
    let t_ends = [1.0, 2.0, 3.0, 4.0, 4.06];
    for model_name in ["StateBall", "JointBall"] {
        let model = compiled_model("ball.emtm", BALL, model_name, true);
        for (solver_name, mut solver) in solvers() {
            for rtol in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
                for &t_end in &t_ends {
                    assert!(t_end < zeno);
                    let solution = run_ball(&model, solver.as_mut(), (h0, e), t_end, rtol);
                    if let Err(problem) = check_impacts(&solution, (h0, e), t_end) {
                        panic!(
                            "{model_name}, {solver_name}, rtol {rtol}, t_end {t_end}: {problem}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_ball_run_on_past_the_zeno_time_fails_loudly_instead_of_falling_through_the_floor() {
    let model = compiled_model("ball.emtm", BALL, "StateBall", true);
    for (solver_name, mut solver) in solvers() {
        let solution = run_ball(&model, solver.as_mut(), (1.0, 0.8), 10.0, 1e-8);
        let failure = solution
            .failure
            .as_ref()
            .unwrap_or_else(|| panic!("{solver_name}: the run completed"));
        let message = failure.to_string();
        assert!(message.contains("impact"), "{solver_name}: {message}");
        // Never below the floor by more than what location allows, at any recorded row.
        let h = common::y_index(&model, "h");
        for row in 0..solution.times.len() {
            let value = solution.y(row).expect("row")[h];
            assert!(
                value > -1e-9,
                "{solver_name}: h = {value} at {}",
                solution.times[row]
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_ball_meets_its_closed_form_impacts(
        h0 in 0.01_f64..50.0,
        e in 0.05_f64..0.95,
        end_fraction in 0.05_f64..0.995,
        rtol_exponent in 4_i32..=12,
        solver_idx in 0_usize..3,
        is_joint in any::<bool>(),
    ) {
        let model_name = if is_joint { "JointBall" } else { "StateBall" };
        let model = compiled_model("ball.emtm", BALL, model_name, true);
        let t_end = end_fraction * zeno_time(h0, e);
        let rtol = 10_f64.powi(-rtol_exponent);
        let (solver_name, mut solver) = solvers().into_iter().nth(solver_idx).expect("solver");
        let solution = run_ball(&model, solver.as_mut(), (h0, e), t_end, rtol);
        let result = check_impacts(&solution, (h0, e), t_end);
        prop_assert!(result.is_ok(), "{model_name}, {solver_name}, h0 {h0}, e {e}, rtol {rtol}, t_end {t_end}: {:?}", result);
    }
}

/// `x` grows linearly, which every solver integrates exactly: the steps grow to seconds
/// while `(x - 5 m)^2` dips below 1 mm² for only 2 ms.
const TWO_CROSSINGS: &str = "
model Dip {
    state x: m = 0 m;
    der(x) = 1 m/s;
    timeline {
        event enter when (x - 5 m) * (x - 5 m) < 1e-6 m^2 { }
        event leave when (x - 5 m) * (x - 5 m) > 1e-6 m^2 { }
    }
}
";

#[test]
fn both_crossings_of_a_dip_inside_one_long_step_are_located() {
    let model = compiled_model("dip.emtm", TWO_CROSSINGS, "Dip", true);
    for (solver_name, mut solver) in solvers() {
        let config = config(1e-6, 1e-9, OutputGrid::Steps);
        let solution = RunPlan::new(&model, 10.0, config).simulate(solver.as_mut());
        assert!(
            solution.is_complete(),
            "{solver_name}: {:?}",
            solution.failure
        );
        let times = |name: &str| -> Vec<f64> {
            solution
                .events
                .iter()
                .filter(|record| record.name == name)
                .map(|record| record.time)
                .collect()
        };
        let (enter, leave) = (times("enter"), times("leave"));
        assert_eq!(enter.len(), 1, "{solver_name}: enter at {enter:?}");
        assert_eq!(leave.len(), 1, "{solver_name}: leave at {leave:?}");
        assert!(
            (enter[0] - 4.999).abs() < 1e-9,
            "{solver_name}: {}",
            enter[0]
        );
        assert!(
            (leave[0] - 5.001).abs() < 1e-9,
            "{solver_name}: {}",
            leave[0]
        );
        // The steps were a hundred times longer than the dip (the rows of the `Steps` grid
        // are the step ends, and each instant adds two).
        let rows_before: Vec<f64> = solution
            .times
            .iter()
            .copied()
            .filter(|&t| t < 4.999)
            .collect();
        let [.., second_last, last] = rows_before[..] else {
            panic!("{solver_name}: rows {:?}", solution.times);
        };
        assert!(
            last - second_last > 0.2,
            "{solver_name}: step {second_last} .. {last}"
        );
    }
}
