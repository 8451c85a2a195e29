//! Tables passed to components as `table(X -> Y)` parameters: a call through the parameter is
//! the call of the passed table itself, so a model that passes its engine curve to a component
//! integrates bit for bit like the model that declares and calls the curve directly, on both
//! back ends, through nested components and with a component's own default table.

use crate::common;

use common::{config, model, simulate, system};
use emtm_compiler::compiled::Backend;
use emtm_compiler::pipeline::System;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::solvers::OutputGrid;

/// The engine of spec §6 with its curve called where it is declared.
const DIRECT: &str = r#"
model EngineTable {
    table torque_curve(cubic) {
        x = [800, 1200, 1600, 2000, 2400] rpm;
        y = [400, 520, 560, 540, 450] N*m;
    }
    body crankshaft { mass = 30 kg; inertia = diag(1.5, 1.5, 2.5) kg*m^2; }
    joint shaft: revolute(world -> crankshaft) { axis = [0, 0, 1]; init = 0 deg; rate = 900 rpm; }
    drive engine on shaft = torque_curve(der(shaft)) - 2 N*m*s * der(shaft);
    output torque: N*m = torque_curve(der(shaft));
}
"#;

/// The same engine as a component that receives the curve.
const PASSED: &str = r#"
component Engine(base: body, characteristic: table(1/s -> N*m), inertia: kg*m^2) {
    body crankshaft { mass = 30 kg; inertia = diag(1.5 kg*m^2, 1.5 kg*m^2, inertia); }
    joint shaft: revolute(base -> crankshaft) { axis = [0, 0, 1]; init = 0 deg; rate = 900 rpm; }
    drive engine on shaft = characteristic(der(shaft)) - 2 N*m*s * der(shaft);
    output torque: N*m = characteristic(der(shaft));
}
model EngineTable {
    table torque_curve(cubic) {
        x = [800, 1200, 1600, 2000, 2400] rpm;
        y = [400, 520, 560, 540, 450] N*m;
    }
    instance engine: Engine(base = world, characteristic = torque_curve, inertia = 2.5 kg*m^2);
}
"#;

/// The curve handed down two levels: the outer component passes its own table parameter on.
const NESTED: &str = r#"
component Engine(base: body, characteristic: table(1/s -> N*m), inertia: kg*m^2) {
    body crankshaft { mass = 30 kg; inertia = diag(1.5 kg*m^2, 1.5 kg*m^2, inertia); }
    joint shaft: revolute(base -> crankshaft) { axis = [0, 0, 1]; init = 0 deg; rate = 900 rpm; }
    drive engine on shaft = characteristic(der(shaft)) - 2 N*m*s * der(shaft);
    output torque: N*m = characteristic(der(shaft));
}
component PowerUnit(curve: table(rpm -> N*m)) {
    instance engine: Engine(base = world, characteristic = curve, inertia = 2.5 kg*m^2);
}
model EngineTable {
    table torque_curve(cubic) {
        x = [800, 1200, 1600, 2000, 2400] rpm;
        y = [400, 520, 560, 540, 450] N*m;
    }
    instance unit: PowerUnit(curve = torque_curve);
}
"#;

/// The curve as the component's default: a table declared inside the component.
const DEFAULT: &str = r#"
component Engine(base: body, characteristic: table(1/s -> N*m) = typical, inertia: kg*m^2) {
    table typical(cubic) {
        x = [800, 1200, 1600, 2000, 2400] rpm;
        y = [400, 520, 560, 540, 450] N*m;
    }
    body crankshaft { mass = 30 kg; inertia = diag(1.5 kg*m^2, 1.5 kg*m^2, inertia); }
    joint shaft: revolute(base -> crankshaft) { axis = [0, 0, 1]; init = 0 deg; rate = 900 rpm; }
    drive engine on shaft = characteristic(der(shaft)) - 2 N*m*s * der(shaft);
    output torque: N*m = characteristic(der(shaft));
}
model EngineTable {
    instance engine: Engine(base = world, inertia = 2.5 kg*m^2);
}
"#;

fn run(sys: &System, backend: Backend) -> Solution {
    let compiled = model(sys, backend);
    let times: Vec<f64> = (1..=40).map(|k| f64::from(k) * 0.05).collect();
    simulate(
        &compiled,
        2.0,
        &config(1e-10, 1e-13, OutputGrid::Times(times)),
    )
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Compare `source` with the directly declared table: same equations (one table, the same
/// operation counts) and the same trajectory and outputs to the last bit on both back ends.
fn assert_same_as_direct(label: &str, source: &str) {
    let direct = system(DIRECT);
    let passed = system(source);
    assert_eq!(
        passed.arena.tables.len(),
        1,
        "{label}: one table in the code"
    );
    assert_eq!(
        passed.arena.tables.len(),
        direct.arena.tables.len(),
        "{label}: table count"
    );
    for backend in [Backend::Jit, Backend::Interpreter] {
        let a = model(&direct, backend);
        let b = model(&passed, backend);
        assert_eq!(a.dynamics_ops, b.dynamics_ops, "{label}: dynamics size");
        assert_eq!(a.solved_ops, b.solved_ops, "{label}: solved size");
        let (ra, rb) = (run(&direct, backend), run(&passed, backend));
        assert_eq!(ra.times, rb.times, "{label} ({backend:?}): output times");
        assert_eq!(
            bits(&ra.values),
            bits(&rb.values),
            "{label} ({backend:?}): trajectories differ"
        );
        assert_eq!(
            bits(&ra.outputs),
            bits(&rb.outputs),
            "{label} ({backend:?}): outputs differ"
        );
        assert_eq!(b.y_names().len(), 2, "{label}: one coordinate and its rate");
    }
}

#[test]
fn a_passed_table_integrates_like_the_declared_one() {
    assert_same_as_direct("passed", PASSED);
}

#[test]
fn a_table_parameter_passes_through_a_nested_component() {
    assert_same_as_direct("nested", NESTED);
}

#[test]
fn a_default_table_of_the_component_is_used_without_an_argument() {
    assert_same_as_direct("default", DEFAULT);
}

/// Against the data themselves: the output through the parameter equals the table's value at
/// a knot (a monotone cubic passes through its points), to rounding. At t = 0 the shaft turns
/// at 900 rpm, between the knots 800 and 1200 rpm; at a knot speed the torque is the knot's.
#[test]
fn a_call_through_the_parameter_returns_the_table_data() {
    let source = r#"
component Probe(curve: table(rpm -> N*m)) {
    state s: 1/s = 1200 rpm;
    der(s) = 0 Hz/s;
    output torque: N*m = curve(s);
}
model Knot {
    table torque_curve(cubic) {
        x = [800, 1200, 1600, 2000, 2400] rpm;
        y = [400, 520, 560, 540, 450] N*m;
    }
    instance probe: Probe(curve = torque_curve);
}
"#;
    let sys = system(source);
    for backend in [Backend::Jit, Backend::Interpreter] {
        let solution = run(&sys, backend);
        let torque = solution.outputs[0];
        assert!(
            (torque - 520.0).abs() <= 1e-9,
            "{backend:?}: torque at the 1200 rpm knot is {torque}"
        );
    }
}
