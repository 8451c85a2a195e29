//! Hydraulic nodes and flows against closed-form solutions: the models in
//! `tests/hydraulic_nodes/` are compiled through the library, run with Dormand–Prince 5(4) at
//! tight tolerances, and compared with the analytic pressure histories, the exact time
//! constant of two volumes joined by a restriction, and the natural frequency of a piston on
//! an oil column (which checks the chamber's `dV/dt`). A circuit built from components with
//! node ports must give the flat model's trajectory to the bit.

use crate::common;

use common::{config, model, simulate, system};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::solvers::OutputGrid;

fn source(name: &str) -> String {
    let path = format!(
        "{}/tests/hydraulic_nodes/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// Compile `name` and run it to its `simulation` block's end on its own output grid.
fn run(name: &str, backend: Backend) -> (CompiledModel, Solution) {
    let sys = system(&source(name));
    let t_end = sys.simulation.t_end.expect("t_end");
    let dt_out = sys.simulation.dt_out.expect("dt_out");
    let rtol = sys.simulation.rtol.expect("rtol");
    let atol = sys.simulation.atol.expect("atol");
    let compiled = model(&sys, backend);
    let solution = simulate(
        &compiled,
        t_end,
        &config(rtol, atol, OutputGrid::Interval(dt_out)),
    );
    (compiled, solution)
}

/// The history of the solver-state entry `name` (SI).
fn column(compiled: &CompiledModel, solution: &Solution, name: &str) -> Vec<f64> {
    let names = compiled.y_names();
    let index = names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no `{name}` in {names:?}"));
    (0..solution.n_samples())
        .map(|k| solution.y(k).expect("sample")[index])
        .collect()
}

const BAR: f64 = 1e5;
const LITRE: f64 = 1e-3;
const LITRE_PER_MINUTE: f64 = 1e-3 / 60.0;

#[test]
fn a_volume_fed_by_a_constant_flow_rises_linearly() {
    // p(t) = p0 + K Q t / V: the right-hand side is constant, so the integrator is exact up
    // to rounding; 1e-12 of the final pressure (1.5e7 Pa) leaves room only for that.
    let (volume, modulus, flow, p0) = (3.0 * LITRE, 1.5e9, 6.0 * LITRE_PER_MINUTE, 2.0 * BAR);
    for backend in [Backend::Jit, Backend::Interpreter] {
        let (compiled, solution) = run("filling.emtm", backend);
        let pressure = column(&compiled, &solution, "supply");
        assert_eq!(pressure.len(), 101);
        for (&t, &p) in solution.times.iter().zip(&pressure) {
            let exact = p0 + modulus * flow * t / volume;
            assert!(
                (p - exact).abs() <= 1e-12 * 1.6e7,
                "{backend:?}: p({t}) = {p}, exact {exact}"
            );
        }
    }
}

#[test]
fn two_volumes_relax_with_the_exact_time_constant() {
    let (v1, v2, modulus, resistance) = (1.0 * LITRE, 3.0 * LITRE, 1.4e9, 2e11);
    let (p1_0, p2_0) = (150.0 * BAR, 10.0 * BAR);
    let tau = resistance * v1 * v2 / (modulus * (v1 + v2));
    let mean = (v1 * p1_0 + v2 * p2_0) / (v1 + v2);
    let (compiled, solution) = run("two_volumes.emtm", Backend::Jit);
    let first = column(&compiled, &solution, "first");
    let second = column(&compiled, &solution, "second");
    let difference_0 = p1_0 - p2_0;
    let mut worst: f64 = 0.0;
    for ((&t, &p1), &p2) in solution.times.iter().zip(&first).zip(&second) {
        let decay = difference_0 * (-t / tau).exp();
        let exact_1 = mean + v2 / (v1 + v2) * decay;
        let exact_2 = mean - v1 / (v1 + v2) * decay;
        worst = worst.max((p1 - exact_1).abs()).max((p2 - exact_2).abs());
    }
    // Within 1e-6 of the initial pressure difference at every output time.
    assert!(
        worst <= 1e-6 * difference_0,
        "largest deviation {worst} Pa of {difference_0} Pa"
    );
    // The time constant read back from the simulated decay, over the first 3 τ.
    let k = solution
        .times
        .iter()
        .position(|&t| t >= 3.0 * tau)
        .expect("the run covers three time constants");
    let measured = solution.times[k] / (difference_0 / (first[k] - second[k])).ln();
    assert!(
        (measured - tau).abs() <= 1e-6 * tau,
        "time constant {measured} s, exact {tau} s"
    );
}

#[test]
fn a_piston_on_an_oil_column_oscillates_at_the_hydraulic_natural_frequency() {
    let (mass, area, volume, modulus) = (100.0, 20e-4, 1.0 * LITRE, 1.4e9);
    let omega = (modulus * area * area / (volume * mass)).sqrt();
    let (compiled, solution) = run("piston.emtm", Backend::Jit);
    let speed = column(&compiled, &solution, "der(stroke)");
    // Zero crossings of the velocity, each located by linear interpolation between samples.
    let mut crossings = Vec::new();
    for k in 1..speed.len() {
        let (a, b) = (speed[k - 1], speed[k]);
        if a != 0.0 && (a < 0.0) != (b < 0.0) {
            let (ta, tb) = (solution.times[k - 1], solution.times[k]);
            crossings.push(ta + (tb - ta) * a / (a - b));
        }
    }
    assert!(crossings.len() >= 10, "{} crossings", crossings.len());
    // Consecutive crossings are half a period apart.
    let half_periods = (crossings.len() - 1) as f64;
    let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / half_periods;
    let measured = 2.0 * std::f64::consts::PI / period;
    let error = (measured - omega).abs() / omega;
    // The amplitude is a few micrometres, so the oil column's nonlinearity (the pressure is
    // `p0 - K ln(V / V0)`) shifts the frequency by far less than this; 0.5 % would already
    // show a missing or wrong `dV/dt`.
    assert!(
        error <= 1e-6,
        "ω = {measured} rad/s, sqrt(K A² / (V m)) = {omega} rad/s (error {error:e})"
    );
}

#[test]
fn a_volume_moved_by_time_and_a_state_follows_the_isothermal_law() {
    // No flow: der(p) = -K / V dV/dt integrates to p = p0 - K ln(V / V0), with
    // V = v0 (1 + 0.01 sin 3t) + A · 0.05 m/s · t.
    let (v0, modulus, area, p0) = (2.0 * LITRE, 1.2e9, 1e-4, 200.0 * BAR);
    let volume = |t: f64| v0 * (1.0 + 0.01 * (3.0 * t).sin()) + area * 0.05 * t;
    let (compiled, solution) = run("breathing.emtm", Backend::Jit);
    let pressure = column(&compiled, &solution, "chamber");
    let mut worst: f64 = 0.0;
    for (&t, &p) in solution.times.iter().zip(&pressure) {
        let exact = p0 - modulus * (volume(t) / v0).ln();
        worst = worst.max((p - exact).abs());
    }
    // The pressure swings by about 200 bar; 1e-8 of the initial pressure is 0.2 Pa.
    assert!(worst <= 1e-8 * p0, "largest deviation {worst} Pa");
}

#[test]
fn ports_give_the_flat_circuit_to_the_bit() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let (ported_model, ported) = run("ported.emtm", backend);
        let (flat_model, flat) = run("flat.emtm", backend);
        assert_eq!(
            ported_model.y_names(),
            ["ram.stroke", "der(ram.stroke)", "line", "ram.cap"]
        );
        assert_eq!(
            flat_model.y_names(),
            ["stroke", "der(stroke)", "line", "cap"]
        );
        assert_eq!(ported.times, flat.times);
        let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&ported.values),
            bits(&flat.values),
            "{backend:?}: states"
        );
        assert_eq!(
            bits(&ported.outputs),
            bits(&flat.outputs),
            "{backend:?}: outputs"
        );
        // The ram moved and the line carries pressure: the comparison is not of two rests.
        let last = ported.y(ported.n_samples() - 1).expect("last sample");
        assert!(last[0] > 0.01 && last[2] > 50.0 * BAR, "{last:?}");
    }
}

#[test]
fn a_node_pressure_is_watched_and_reset_by_the_time_diagram() {
    // 1000 bar/s from 0 bar: dumped at 100 bar back to 20 bar, at t = 0.1 s and every 80 ms
    // after, so 5 times by 0.45 s, ending at 20 bar + 0.03 s · 1000 bar/s = 50 bar.
    let (compiled, solution) = run("relief.emtm", Backend::Jit);
    let pressure = column(&compiled, &solution, "supply");
    let last = solution.n_samples() - 1;
    assert_eq!(solution.times[last], 0.45);
    // Each located crossing is within 1e-11 s, which is 1e-3 Pa at 1e8 Pa/s.
    assert!(
        (pressure[last] - 50.0 * BAR).abs() <= 1e-2,
        "p(0.45 s) = {}",
        pressure[last]
    );
    let fired: Vec<u64> = solution
        .event_summary
        .events
        .iter()
        .map(|e| e.n_fired)
        .collect();
    assert_eq!(fired, [5]);
}
