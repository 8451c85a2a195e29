//! The AST-4-A loader crane (`examples/ast4a_crane.emtm`): both scenarios run to their end
//! under the stiff solver, the stroke times follow from the divider's shares of the pump
//! flow, joint movement shortens the cycle as papers 000/001 report, and the explicit solver
//! needs many times the steps on the same scenario.

use crate::common;

use common::{compile_source, config, example, model};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid, Radau5, Solver};

fn crane(scenario: &str) -> CompiledModel {
    let compilation = compile_source(
        "ast4a_crane.emtm",
        &example("ast4a_crane.emtm"),
        Some(scenario.to_string()),
        None,
    );
    let rendered = compilation.rendered();
    let system = compilation
        .system
        .unwrap_or_else(|| panic!("{scenario} does not compile:\n{rendered}"));
    model(&system, Backend::Jit)
}

fn run(model: &CompiledModel, solver: &mut dyn Solver) -> Solution {
    let cfg = config(1e-6, 1e-9, OutputGrid::Interval(0.01));
    let solution = RunPlan::new(model, 80.0, cfg).simulate(solver);
    if let Some(failure) = &solution.failure {
        panic!("run failed: {failure}");
    }
    let stop = solution
        .event_summary
        .stop
        .as_ref()
        .expect("stopped by an event");
    assert_eq!(stop.name, "settled");
    solution
}

/// Time of the (single) firing of `event`.
fn fired_at(solution: &Solution, event: &str) -> f64 {
    let count = solution
        .event_summary
        .events
        .iter()
        .find(|count| count.name == event)
        .unwrap_or_else(|| panic!("no event `{event}`"));
    assert_eq!(count.n_fired, 1, "`{event}` fired {} times", count.n_fired);
    count.first.expect("a firing time")
}

/// Largest value of an output over the run, in SI.
fn peak(model: &CompiledModel, solution: &Solution, output: &str) -> f64 {
    let index = model
        .output_names()
        .iter()
        .position(|name| name == output)
        .unwrap_or_else(|| panic!("no output `{output}`"));
    (0..solution.n_samples())
        .map(|k| solution.outputs_at(k).expect("sample")[index])
        .fold(f64::NEG_INFINITY, f64::max)
}

// The circuit as the example states it: a 10 cm^3 pump at 1100 rpm (volumetric efficiency
// 0.92 at 16 MPa), a divider of 8 + 4.5 cm^3, cylinders of 100 and 80 mm bore whose travels
// run from 30 mm to the end events at 290 and 210 mm, valves opened at 0.5 s.
const PUMP_FLOW: f64 = 10e-6 * 1100.0 / 60.0;
const LIFT_SHARE: f64 = 8.0 / 12.5;
const OPENED_AT: f64 = 0.5;

fn stroke_volume(bore: f64, travel: f64) -> f64 {
    std::f64::consts::PI * bore * bore / 4.0 * travel
}

/// The interval in which a stroke fed with `share` of the pump flow must end: the pump's
/// leakage at 0..16 MPa takes 0..8 % of its flow, and the spool's 0.3 s lag and the oil's
/// compression delay the start by up to a second.
fn stroke_window(volume: f64, share: f64, start: f64) -> (f64, f64) {
    let fastest = volume / (share * PUMP_FLOW);
    let slowest = volume / (share * PUMP_FLOW * 0.92);
    (start + fastest, start + slowest + 1.0)
}

#[test]
fn both_scenarios_end_when_the_flow_shares_say_and_joint_movement_is_faster() {
    let lift_volume = stroke_volume(0.100, 0.26);
    let handle_volume = stroke_volume(0.080, 0.18);

    let separate = crane("Separate");
    let sep = run(&separate, &mut Radau5::new());
    let sep_lift = fired_at(&sep, "lift_end");
    let sep_handle = fired_at(&sep, "handle_end");
    let (lo, hi) = stroke_window(lift_volume, LIFT_SHARE, OPENED_AT);
    assert!(
        (lo..=hi).contains(&sep_lift),
        "separate lift ends at {sep_lift} s, not in {lo}..{hi}"
    );
    let handle_start = sep_lift + 0.5;
    let (lo, hi) = stroke_window(handle_volume, 1.0 - LIFT_SHARE, handle_start);
    assert!(
        (lo..=hi).contains(&sep_handle),
        "separate handle ends at {sep_handle} s, not in {lo}..{hi}"
    );

    let joint = crane("Joint");
    let jnt = run(&joint, &mut Radau5::new());
    let jnt_lift = fired_at(&jnt, "lift_end");
    let jnt_handle = fired_at(&jnt, "handle_end");
    let (lo, hi) = stroke_window(handle_volume, 1.0 - LIFT_SHARE, OPENED_AT);
    assert!(
        (lo..=hi).contains(&jnt_handle),
        "joint handle ends at {jnt_handle} s, not in {lo}..{hi}"
    );
    let (lo, hi) = stroke_window(lift_volume, LIFT_SHARE, OPENED_AT);
    assert!(
        (lo..=hi).contains(&jnt_lift),
        "joint lift ends at {jnt_lift} s, not in {lo}..{hi}"
    );

    // The cycle: from the first valve opening to the last stroke end.
    let cycle_separate = sep_handle - OPENED_AT;
    let cycle_joint = jnt_lift.max(jnt_handle) - OPENED_AT;
    let reduction = 1.0 - cycle_joint / cycle_separate;
    let forces = [
        ("crane.lift_force", "lift"),
        ("crane.handle_force", "handle"),
    ]
    .map(|(output, label)| {
        let (s, j) = (peak(&separate, &sep, output), peak(&joint, &jnt, output));
        format!(
            "{label} {:.2} kN vs {:.2} kN ({:+.1} %)",
            s / 1e3,
            j / 1e3,
            (j / s - 1.0) * 100.0
        )
    });
    eprintln!(
        "AST-4-A: separate ends {sep_lift:.3} s / {sep_handle:.3} s, joint {jnt_handle:.3} s / \
         {jnt_lift:.3} s; cycle {cycle_separate:.2} s vs {cycle_joint:.2} s: {:.1} % shorter; \
         peak forces separate vs joint: {}; steps {} vs {}",
        reduction * 100.0,
        forces.join(", "),
        sep.stats.n_accepted_steps,
        jnt.stats.n_accepted_steps,
    );
    // Papers 000/001: joint movement cuts the cycle time by 40-50 %.
    assert!(
        (0.40..=0.50).contains(&reduction),
        "cycle {reduction:.3} shorter, the papers report 0.40-0.50"
    );
}

#[test]
fn the_start_pose_is_held_by_the_initial_pressures() {
    // The chamber pressures of the example are the static ones (f = 0 at rest), so nothing
    // moves before the valves open at 0.5 s.
    let m = crane("Separate");
    let cfg = config(1e-8, 1e-11, OutputGrid::Times(vec![0.0, 0.45]));
    let solution = RunPlan::new(&m, 0.45, cfg).simulate(&mut Radau5::new());
    assert!(solution.failure.is_none(), "{:?}", solution.failure);
    let (start, end) = (solution.y(0).expect("start"), solution.y(1).expect("end"));
    let names = m.y_names();
    for coordinate in ["crane.lift", "crane.fold"] {
        let k = names
            .iter()
            .position(|n| n == coordinate)
            .expect("coordinate");
        let drift = (end[k] - start[k]).abs();
        eprintln!("{coordinate}: drift {drift:.2e} rad in 0.45 s");
        assert!(
            drift <= 2e-5,
            "{coordinate} drifts {drift:e} rad before the valves open"
        );
    }
}

#[test]
fn the_explicit_solver_needs_many_times_the_steps_of_the_implicit_one() {
    let joint = crane("Joint");
    let implicit = run(&joint, &mut Radau5::new());
    let explicit = run(&joint, &mut Dopri5::new());
    let ratio = explicit.stats.n_accepted_steps as f64 / implicit.stats.n_accepted_steps as f64;
    eprintln!(
        "AST-4-A joint: dopri5 {} steps / {} evaluations, radau5 {} steps / {} evaluations, \
         {} Jacobians, {} LU: step ratio {ratio:.1}",
        explicit.stats.n_accepted_steps,
        explicit.stats.n_rhs_evals,
        implicit.stats.n_accepted_steps,
        implicit.stats.n_rhs_evals,
        implicit.stats.n_jacobian_evals,
        implicit.stats.n_lu_decompositions,
    );
    // The oil columns make the system stiff: the explicit method's steps are bounded by
    // stability, not accuracy. Both solvers see the same events at the same times.
    assert!(ratio > 5.0, "step ratio only {ratio}");
    for event in ["handle_end", "lift_end"] {
        let (a, b) = (fired_at(&implicit, event), fired_at(&explicit, event));
        assert!(
            (a - b).abs() <= 1e-3,
            "{event}: radau5 {a} s vs dopri5 {b} s"
        );
    }
}
