//! Rational exponents of dimensions, end to end: a tank draining through an orifice, whose
//! flow law takes the square root of a pressure, against Torricelli's closed form; and a
//! pressure sent through fourth roots, cube roots, thirds and decimal fractions, which must
//! come back as the pressure. Both back ends run the model.
//!
//! The references are written out here from the physics, not from the compiler: the level
//! solves dh/dt = -k sqrt(h), k = Cd A sqrt(2 g) / A_tank, so sqrt(h) = sqrt(h0) - k t / 2.

use crate::common;

use common::{compile_source, config, output_index, simulate, test_file, y_index};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::solvers::OutputGrid;

const AREA_TANK: f64 = 0.5;
const AREA_ORIFICE: f64 = 2e-4;
const CD: f64 = 0.62;
const RHO: f64 = 1000.0;
const G: f64 = 9.81;
const H0: f64 = 2.0;

fn level(t: f64) -> f64 {
    let k = CD * AREA_ORIFICE * (2.0 * G).sqrt() / AREA_TANK;
    (H0.sqrt() - k * t / 2.0).powi(2)
}

fn drain(backend: Backend) -> CompiledModel {
    let source = test_file("rational_powers", "drain.emtm");
    let compilation = compile_source("drain.emtm", &source, None, None);
    let rendered = compilation.rendered();
    let system = compilation
        .system
        .unwrap_or_else(|| panic!("drain.emtm does not compile:\n{rendered}"));
    CompiledModel::build(&system, backend).expect("code generation")
}

#[test]
fn an_orifice_drains_a_tank_as_torricelli_says() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let model = drain(backend);
        let times: Vec<f64> = (1..=10).map(|i| f64::from(i) * 100.0).collect();
        let solution = simulate(
            &model,
            1000.0,
            &config(1e-10, 1e-12, OutputGrid::Times(times)),
        );
        let (h, flow, speed) = (
            y_index(&model, "h"),
            output_index(&model, "flow"),
            output_index(&model, "speed"),
        );
        let mut worst = 0.0_f64;
        for (sample, &t) in solution.times.iter().enumerate() {
            let y = solution.y(sample).expect("a sample");
            let outputs = solution.outputs_at(sample).expect("outputs");
            let expected = level(t);
            // The integration's global error, with rtol = 1e-10 over 1000 s (about 1e-11 is
            // measured): 1e-9 relative.
            let error = ((y[h] - expected) / expected).abs();
            worst = worst.max(error);
            assert!(
                error <= 1e-9,
                "{backend:?} t = {t}: h = {} vs {expected}",
                y[h]
            );
            // The outputs (in SI; the declared units label the result columns) are functions of
            // the state: a few units in the last place of it.
            let q = CD * AREA_ORIFICE * (2.0 * G * y[h]).sqrt();
            assert!(
                ((outputs[flow] - q) / q).abs() <= 1e-14,
                "{backend:?} t = {t}: flow {} m³/s vs {q}",
                outputs[flow]
            );
            let v = (2.0 * G * y[h]).sqrt();
            assert!(
                ((outputs[speed] - v) / v).abs() <= 1e-14,
                "{backend:?} t = {t}: speed {} m/s vs {v}",
                outputs[speed]
            );
        }
        eprintln!("{backend:?}: worst relative level error {worst:e}");
        // The tank is not empty yet, or the check would compare zeros.
        assert!(level(1000.0) > 0.5, "{}", level(1000.0));
    }
}

#[test]
fn roots_and_fractional_powers_of_a_pressure_give_the_pressure_back() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let model = drain(backend);
        let solution = simulate(
            &model,
            500.0,
            &config(1e-10, 1e-12, OutputGrid::Times(vec![0.0, 500.0])),
        );
        let mut worst = 0.0_f64;
        for (sample, _) in solution.times.iter().enumerate() {
            let y = solution.y(sample).expect("a sample");
            let outputs = solution.outputs_at(sample).expect("outputs");
            let h = y[y_index(&model, "h")];
            let dp = RHO * G * h;
            // pow, cbrt and the powers each round once or twice; 1e-14 is some 50 units in the
            // last place.
            for name in [
                "fourth_root",
                "fraction_root",
                "cube_root",
                "thirds",
                "three_halves",
                "decimal_sum",
            ] {
                let value = outputs[output_index(&model, name)];
                worst = worst.max(((value - dp) / dp).abs());
                assert!(
                    ((value - dp) / dp).abs() <= 1e-14,
                    "{backend:?}: {name} = {value} Pa vs dp = {dp} Pa"
                );
            }
            let side = outputs[output_index(&model, "signed_side")];
            assert!(
                ((side + h) / h).abs() <= 1e-14,
                "{backend:?}: cbrt(-h^3) = {side} vs {}",
                -h
            );
        }
        eprintln!("{backend:?}: worst relative error of a root of dp {worst:e}");
    }
}
