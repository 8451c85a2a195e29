//! The driveline library (`std.driveline`) against independent references: the slip law's
//! unrolled Newton solver over its whole range (its residual) and its derivative (the implicit
//! function theorem and finite differences), values and derivatives of a wheel at and near
//! standstill, the torque converter and the fluid coupling on their characteristics' points,
//! the energy balance of two small drivelines (the kinetic energy from the derivation itself),
//! a very stiff gearbox against the rigid ratio-reduced inertia, and a gear change that
//! carries the twist over. Every model that is integrated runs under both the explicit
//! (Dormand–Prince 5(4)) and the implicit (Radau IIA) solver.

use crate::common;

use common::{compiled_model, config, output_index, param_index, test_file, y_index};
use emtm_compiler::compiled::CompiledModel;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid, Radau5, Solver};

/// `model_name` of `tests/driveline/file`, on the JIT, with the Jacobian the implicit solver
/// uses.
fn compiled(file: &str, model_name: &str) -> CompiledModel {
    compiled_model(file, &test_file("driveline", file), model_name, true)
}

/// Both solvers, by name.
fn solvers() -> Vec<(&'static str, Box<dyn Solver>)> {
    vec![
        ("dopri5", Box::new(Dopri5::new())),
        ("radau5", Box::new(Radau5::new())),
    ]
}

fn run(
    model: &CompiledModel,
    solver: &mut dyn Solver,
    t_end: f64,
    rtol: f64,
    grid: OutputGrid,
) -> Solution {
    let cfg = config(rtol, rtol * 1e-3, grid);
    let solution = RunPlan::new(model, t_end, cfg).simulate(solver);
    if let Some(failure) = &solution.failure {
        panic!("run failed: {failure}");
    }
    solution
}

/// The slip of paper 002's eq. 6 at the specific traction φ: `A φ + B |φ|ⁿ sign φ`.
fn slip_of(a: f64, b: f64, n: f64, phi: f64) -> f64 {
    a * phi + b * phi.abs().powf(n) * phi.signum()
}

/// φ of the library's solver for slip `s` and the law (a, b, n), through the `Sweep` model.
struct SlipLawProbe {
    model: CompiledModel,
    params: Vec<f64>,
    slots: [usize; 4],
    phi: usize,
    y: Vec<f64>,
    outputs: Vec<f64>,
}

impl SlipLawProbe {
    fn new() -> SlipLawProbe {
        let model = compiled("slip_law.emtm", "Sweep");
        let slots = ["slip", "a", "b", "n"].map(|name| param_index(&model, name));
        let phi = output_index(&model, "phi");
        let n_y = model.dims().n_y();
        let n_outputs = model.output_names().len();
        SlipLawProbe {
            params: model.default_inputs().params().to_vec(),
            model,
            slots,
            phi,
            y: vec![0.0; n_y],
            outputs: vec![0.0; n_outputs],
        }
    }

    fn phi(&mut self, s: f64, a: f64, b: f64, n: f64) -> f64 {
        for (slot, value) in self.slots.iter().zip([s, a, b, n]) {
            self.params[*slot] = value;
        }
        let prepared = self.model.prepare(&self.model.inputs(&self.params));
        self.model
            .eval_outputs(0.0, &self.y, &prepared, &mut self.outputs);
        self.outputs[self.phi]
    }
}

/// Six Newton steps from the upper bound leave a relative residual `|A φ + B φⁿ - s| / s`
/// below 1e-13 for every slip in [1e-12, 1] and every exponent in [1.2, 20], on laws whose
/// `c = (B / A) (s / A)^(n-1)` spans about 1e-226 to 1e35; the law is odd, bit for bit.
#[test]
fn the_slip_law_is_solved_to_a_relative_residual_below_1e_13_over_its_range() {
    let mut probe = SlipLawProbe::new();
    let laws = [
        (0.02, 10.0),
        (0.1, 1.0),
        (0.15, 3.5),
        (0.5, 0.01),
        (1.0, 100.0),
    ];
    let (mut worst, mut at) = (0.0_f64, (0.0, 0.0, 0.0, 0.0));
    let mut cases = 0;
    for &(a, b) in &laws {
        for i_n in 0..=47 {
            let n = 1.2 + (20.0 - 1.2) * f64::from(i_n) / 47.0;
            for i_s in 0..=120 {
                let s = 10f64.powf(-12.0 + 12.0 * f64::from(i_s) / 120.0);
                let phi = probe.phi(s, a, b, n);
                assert!(
                    phi.is_finite() && phi > 0.0 && phi <= s / a,
                    "φ = {phi} for s = {s}, A = {a}, B = {b}, n = {n}"
                );
                let residual = (slip_of(a, b, n, phi) - s).abs() / s;
                if residual > worst {
                    (worst, at) = (residual, (s, a, b, n));
                }
                let mirrored = probe.phi(-s, a, b, n);
                assert_eq!(
                    mirrored.to_bits(),
                    (-phi).to_bits(),
                    "the law is odd at s = {s}, A = {a}, B = {b}, n = {n}"
                );
                cases += 1;
            }
        }
    }
    eprintln!("slip law: worst relative residual {worst:e} over {cases} cases, at {at:?}");
    assert!(
        worst <= 1e-13,
        "residual {worst:e} at (s, A, B, n) = {at:?}"
    );
    assert_eq!(probe.phi(0.0, 0.1, 1.0, 4.0), 0.0, "no slip, no traction");
}

/// dφ/ds of the compiled Jacobian against the implicit function theorem,
/// `1 / ψ'(φ) = 1 / (A + n B |φ|^(n-1))`, and against central differences; at s = 0 it is
/// `1 / A`, finite even for n < 2, where the law's second derivative is not.
#[test]
fn the_slip_law_derivative_is_that_of_the_implicit_function() {
    let model = compiled("slip_law.emtm", "Sensitivity");
    let slots = ["a", "b", "n"].map(|name| param_index(&model, name));
    let (slip, x) = (y_index(&model, "slip"), y_index(&model, "x"));
    let dims = model.dims();
    let n_y = dims.n_y();
    assert_eq!(dims.n_coords, 0, "a model of states only");
    // [g, ∂g/∂y]: x's rate is φ(slip) / 1 s, the second state's row.
    let rate_of_x = x - dims.n_coords * 2;
    let sensitivity = dims.n_states + rate_of_x * n_y + slip;
    let mut params = model.default_inputs().params().to_vec();
    let mut jacobian = vec![0.0; dims.n_jacobian()];
    let mut dynamics = vec![0.0; dims.n_dynamics()];
    let laws = [
        (0.1, 1.0, 4.0),
        (0.12, 2.5, 1.2),
        (0.1, 1.0, 20.0),
        (0.15, 3.5, 4.0),
    ];
    let slips = [0.0, 1e-9, -1e-9, 1e-4, 0.01, 0.1, 0.5, 1.0, -0.3];
    let mut worst_implicit = 0.0_f64;
    let mut worst_difference = 0.0_f64;
    for &(a, b, n) in &laws {
        for (slot, value) in slots.iter().zip([a, b, n]) {
            params[*slot] = value;
        }
        let p = model.prepare(&model.inputs(&params));
        let phi_at = |s: f64, out: &mut Vec<f64>| {
            let mut y = vec![0.0; n_y];
            y[slip] = s;
            model.eval_dynamics(0.0, &y, &p, out);
            out[rate_of_x]
        };
        for &s in &slips {
            let mut y = vec![0.0; n_y];
            y[slip] = s;
            model.eval_jacobian(0.0, &y, &p, &mut jacobian);
            assert!(
                jacobian.iter().all(|v| v.is_finite()),
                "non-finite Jacobian at s = {s}, law {:?}: {jacobian:?}",
                (a, b, n)
            );
            let exact = jacobian[sensitivity];
            let phi = jacobian[rate_of_x];
            let implicit = 1.0 / (a + n * b * phi.abs().powf(n - 1.0));
            let relative = (exact - implicit).abs() / implicit;
            worst_implicit = worst_implicit.max(relative);
            assert!(
                relative <= 1e-10,
                "dφ/ds = {exact} against 1/ψ' = {implicit} at s = {s}, law {:?}",
                (a, b, n)
            );
            if s == 0.0 {
                assert_eq!(exact, 1.0 / a, "dφ/ds at s = 0 is 1/A");
                continue;
            }
            // Central differences, Richardson-extrapolated, with a step well inside the slip.
            let h = 1e-3 * s.abs();
            let central =
                |h: f64, out: &mut Vec<f64>| (phi_at(s + h, out) - phi_at(s - h, out)) / (2.0 * h);
            let difference =
                (4.0 * central(h / 2.0, &mut dynamics) - central(h, &mut dynamics)) / 3.0;
            let relative = (exact - difference).abs() / exact.abs();
            worst_difference = worst_difference.max(relative);
            assert!(
                relative <= 1e-7,
                "dφ/ds = {exact} against differences {difference} at s = {s}, law {:?}",
                (a, b, n)
            );
        }
    }
    eprintln!(
        "slip law derivative: worst relative error {worst_implicit:e} against 1/ψ', \
         {worst_difference:e} against differences"
    );
}

/// A wheel's forces and their derivatives are finite at standstill (no travel, no turning:
/// slip 0 over the rounded reference speed v0) and there equal the linearized law: with
/// φ = s / A, s = (ω r - v) / v0 and the rolling resistance's sign rounded as tanh(v / v0),
/// `∂f_axle/∂ω = -R r² / (A v0)`, `∂f_x/∂ω = R r / (A v0)`, `∂f_x/∂v = -R / (A v0) - f R / v0`.
/// Near standstill, in the rounded region of the reference speed, they match central
/// differences. The law's exponent 1.5 (< 2) makes the traction's second derivative infinite
/// at zero slip, which is why standstill is checked against the closed form.
#[test]
fn a_wheel_at_and_near_standstill_has_finite_forces_and_exact_derivatives() {
    let model = compiled("standstill.emtm", "Standstill");
    let p = model.default_prepared();
    let dims = model.dims();
    let (n, n_y) = (dims.n_coords, dims.n_y());
    let (x, axle) = (y_index(&model, "x"), y_index(&model, "wheel.axle"));
    let (travel_rate, axle_rate) = (
        y_index(&model, "der(x)"),
        y_index(&model, "der(wheel.axle)"),
    );
    let forcing = n * n;
    let forcing_jacobian = n * n + n + dims.n_states;
    let entry = |jacobian: &[f64], row: usize, column: usize| {
        jacobian[forcing_jacobian + row * n_y + column]
    };
    let mut jacobian = vec![0.0; dims.n_jacobian()];
    let mut dynamics = vec![0.0; dims.n_dynamics()];

    let y = vec![0.0; n_y];
    model.eval_jacobian(0.0, &y, &p, &mut jacobian);
    assert!(
        jacobian.iter().all(|value| value.is_finite()),
        "non-finite entries at standstill: {jacobian:?}"
    );
    assert!(
        jacobian[forcing..forcing + n].iter().all(|&f| f == 0.0),
        "no force at rest: {:?}",
        &jacobian[forcing..forcing + n]
    );
    let (r, big_r, a, f, v0) = (0.6, 30e3, 0.12, 0.05, 0.05);
    let linearized = [
        (axle, axle_rate, -big_r * r * r / (a * v0)),
        (x, axle_rate, big_r * r / (a * v0)),
        (x, travel_rate, -big_r / (a * v0) - f * big_r / v0),
        (axle, travel_rate, big_r * r / (a * v0)),
    ];
    for (row, column, expected) in linearized {
        let got = entry(&jacobian, row, column);
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs(),
            "∂f[{row}]/∂y[{column}] = {got} at standstill, expected {expected}"
        );
    }

    // (wheel speed rad/s, travel m/s): creeping, turning back, spinning in place, skidding.
    let states = [(0.01, 0.003), (-0.02, 0.005), (2.0, 0.0), (0.0, 0.04)];
    for &(omega, v) in &states {
        let mut y = vec![0.0; n_y];
        y[axle_rate] = omega;
        y[travel_rate] = v;
        model.eval_jacobian(0.0, &y, &p, &mut jacobian);
        assert!(
            jacobian.iter().all(|value| value.is_finite()),
            "non-finite entries at ω = {omega}, v = {v}: {jacobian:?}"
        );
        for j in [axle_rate, travel_rate] {
            let h = 1e-6;
            let mut f_at = |offset: f64| {
                let mut shifted = y.clone();
                shifted[j] += offset;
                model.eval_dynamics(0.0, &shifted, &p, &mut dynamics);
                dynamics[forcing..forcing + n].to_vec()
            };
            let (plus, minus) = (f_at(h), f_at(-h));
            let (plus_half, minus_half) = (f_at(h / 2.0), f_at(-h / 2.0));
            for i in 0..n {
                let coarse = (plus[i] - minus[i]) / (2.0 * h);
                let fine = (plus_half[i] - minus_half[i]) / h;
                let difference = (4.0 * fine - coarse) / 3.0;
                let exact = entry(&jacobian, i, j);
                let scale = exact.abs().max(difference.abs()).max(1.0);
                assert!(
                    (exact - difference).abs() <= 1e-6 * scale,
                    "∂f[{i}]/∂y[{j}] = {exact} against differences {difference} at ω = \
                     {omega}, v = {v}"
                );
            }
        }
    }
}

/// The converter at its coupling point (i = 0.85: λ = 2.66e-3, K = 1) and the coupling at
/// its nominal slip (i = 0.97, λ = 2e-3) and overrunning (i = 1.25, λ = -12.7e-3): the
/// torques `λ ρ ω_p² D⁵` of the characteristics' points, with D = 0.34 m and ρ = 860 kg/m³.
#[test]
fn converter_and_coupling_give_their_characteristics_torques() {
    let model = compiled("hydrodynamic.emtm", "Points");
    let d5 = 0.34_f64.powi(5);
    let torque = |lambda: f64, omega_p: f64| lambda * 860.0 * omega_p * omega_p * d5;
    let expected = [
        ("coupled.speed_ratio", 0.85, 1e-11),
        ("coupled.pump_torque", torque(2.66e-3, 200.0), 1e-6),
        ("coupled.turbine_torque", torque(2.66e-3, 200.0), 1e-6),
        ("coupled.efficiency", 0.85, 1e-11),
        ("coupled.loss", torque(2.66e-3, 200.0) * 30.0, 1e-4),
        ("slipping.speed_ratio", 0.97, 1e-11),
        ("slipping.pump_torque", torque(2.0e-3, 200.0), 1e-6),
        ("slipping.turbine_torque", torque(2.0e-3, 200.0), 1e-6),
        ("slipping.loss", torque(2.0e-3, 200.0) * 6.0, 1e-4),
        ("overrun.speed_ratio", 1.25, 1e-11),
        ("overrun.pump_torque", torque(-12.7e-3, 160.0), 1e-6),
        ("overrun.turbine_torque", torque(-12.7e-3, 160.0), 1e-6),
        ("overrun.loss", torque(-12.7e-3, 160.0) * -40.0, 1e-4),
    ];
    for (name, mut solver) in solvers() {
        let solution = run(
            &model,
            solver.as_mut(),
            0.01,
            1e-10,
            OutputGrid::Times(vec![0.01]),
        );
        let outputs = solution.outputs_at(0).expect("the sample");
        for &(output, value, tolerance) in &expected {
            let got = outputs[output_index(&model, output)];
            assert!(
                (got - value).abs() <= tolerance,
                "{name}: {output} = {got}, expected {value} ± {tolerance}"
            );
        }
    }
}

/// What a model's energy bookkeeping found over a run.
struct Balance {
    /// Largest `|work in - (ΔT + ΔE + dissipated)|` relative to the work.
    worst: f64,
    /// The engine's work at the end.
    work: f64,
}

/// The balance of `model` over a run: the integrals of the engine's power (and of the charge
/// circuit's, where there is one) against the change of the kinetic energy of the derivation,
/// of the stored energies (the output `elastic`) and the integral of the losses.
fn energy_balance(model: &CompiledModel, solver: &mut dyn Solver) -> (Balance, Solution) {
    let solution = run(model, solver, 8.0, 1e-9, OutputGrid::Interval(0.05));
    let p = model.default_prepared();
    let work = y_index(model, "engine_work");
    let dissipated = y_index(model, "dissipated");
    let charge = model.y_names().iter().position(|n| n == "charge_work");
    let elastic = output_index(model, "elastic");
    let at = |k: usize| {
        let y = solution.y(k).expect("sample");
        let (kinetic, potential) = model.energy(solution.times[k], y, &p);
        let stored = solution.outputs_at(k).expect("sample")[elastic];
        let supplied = y[work] + charge.map_or(0.0, |c| y[c]);
        (supplied, kinetic + potential + stored, y[dissipated])
    };
    let (supplied0, stored0, dissipated0) = at(0);
    let mut balance = Balance {
        worst: 0.0,
        work: 0.0,
    };
    for k in 0..solution.n_samples() {
        let (supplied, stored, lost) = at(k);
        let error = (supplied - supplied0) - (stored - stored0) - (lost - dissipated0);
        let scale = supplied.abs().max(stored.abs()).max(lost.abs()).max(1.0);
        balance.worst = balance.worst.max(error.abs() / scale);
        balance.work = supplied;
    }
    (balance, solution)
}

/// Every loss output is a dissipation: never negative beyond rounding, at any sample.
fn assert_losses_are_dissipations(model: &CompiledModel, solution: &Solution, label: &str) {
    let names = model.output_names();
    for k in 0..solution.n_samples() {
        let outputs = solution.outputs_at(k).expect("sample");
        for (i, name) in names.iter().enumerate() {
            if name.ends_with("loss") {
                assert!(
                    outputs[i] >= -1e-9 * outputs[i].abs().max(1.0),
                    "{label}: {name} = {} at t = {}",
                    outputs[i],
                    solution.times[k]
                );
            }
        }
    }
}

/// Engine → torque converter → gearbox (a gear change at 3 s) → final drive → wheel on a
/// machine pulling a drawbar, and engine → hydrostatic drive (at its relief and power limit,
/// then braking the machine) → final drive → wheel: the engine's work is the kinetic energy
/// gained plus the stored and the lost energy, within 1e-6 relative at every sample, under
/// both solvers, while the power flows forwards and (after the lever is released) backwards.
#[test]
fn the_engines_work_is_the_energy_stored_plus_the_losses() {
    for model_name in ["ConverterDriveline", "HydrostaticDriveline"] {
        let model = compiled("energy.emtm", model_name);
        for (name, mut solver) in solvers() {
            let label = format!("{model_name}, {name}");
            let (balance, solution) = energy_balance(&model, solver.as_mut());
            eprintln!(
                "{label}: engine work {:.1} kJ, worst balance error {:e} of it",
                balance.work / 1e3,
                balance.worst
            );
            assert!(
                balance.worst <= 1e-6,
                "{label}: balance error {:e}",
                balance.worst
            );
            assert!(balance.work > 1e5, "{label}: the engine did work");
            assert_losses_are_dissipations(&model, &solution, &label);
            // The power must also have flowed backwards: the converter overran, the
            // hydrostatic drive's pressure difference turned round.
            let (reverse, threshold) = match model_name {
                "ConverterDriveline" => ("converter.speed_ratio", 1.0),
                _ => ("transmission.pressure_difference", 0.0),
            };
            let index = output_index(&model, reverse);
            let reversed = (0..solution.n_samples()).any(|k| {
                let value = solution.outputs_at(k).expect("sample")[index];
                if threshold > 0.0 {
                    value > threshold
                } else {
                    value < threshold
                }
            });
            assert!(reversed, "{label}: the power never flowed backwards");
        }
    }
}

/// A gearbox of 1e8 N·m/rad between J_in = 2 kg·m² and J_out = 30 kg·m² (ratio 5) under
/// 100 N·m accelerates like one rigid body of J_in + J_out / 5² = 3.2 kg·m²: at 1 s
/// ω_in = 31.25 rad/s, ω_out = 6.25 rad/s, φ_in = 15.625 rad, and the twist carries the
/// output's torque, 30 · 6.25 / 5 N·m over the stiffness.
#[test]
fn a_very_stiff_gearbox_moves_like_the_ratio_reduced_inertia() {
    let model = compiled("compliance.emtm", "Stiff");
    let (input, output) = (
        y_index(&model, "input.shaft"),
        y_index(&model, "load.shaft"),
    );
    let (input_rate, output_rate) = (
        y_index(&model, "der(input.shaft)"),
        y_index(&model, "der(load.shaft)"),
    );
    let twist = y_index(&model, "gearbox.twist");
    for (name, mut solver) in solvers() {
        let solution = run(
            &model,
            solver.as_mut(),
            1.0,
            1e-9,
            OutputGrid::Times(vec![1.0]),
        );
        let y = solution.last_y().expect("the end");
        let checks = [
            ("ω_in", y[input_rate], 31.25),
            ("ω_out", y[output_rate], 6.25),
            ("φ_in", y[input], 15.625),
            ("φ_out", y[output], 3.125),
        ];
        for (what, got, rigid) in checks {
            assert!(
                (got - rigid).abs() <= 1e-6 * rigid,
                "{name}: {what} = {got}, rigid {rigid}"
            );
        }
        let expected_twist = 30.0 * 6.25 / 5.0 / 1e8;
        assert!(
            (y[twist] - expected_twist).abs() <= 1e-3 * expected_twist,
            "{name}: twist {} against {expected_twist}",
            y[twist]
        );
    }
}

/// A gear change at an event (ratio 4 → 2 at 1 s): the twist and the speeds are the same
/// before and after the instant, bit for bit; the input torque jumps by the damping's
/// `d (ratio_1 - ratio_2) ω_out`; and each gear's steady state is the closed form
/// `T = ω_s k / (ratio² η + k / k_s)` (governor k_s = 1000 N·m·s at ω_s = 100 rad/s, brake
/// k = 2 N·m·s, η = 0.9).
#[test]
fn a_gear_change_carries_the_twist_over() {
    let model = compiled("compliance.emtm", "Shifting");
    let twist = y_index(&model, "gearbox.twist");
    let output_rate = y_index(&model, "der(output_rotor.shaft)");
    let torque = output_index(&model, "gearbox.torque");
    let steady = |ratio: f64| {
        let t = 100.0 * 2.0 / (ratio * ratio * 0.9 + 2.0 / 1000.0);
        let omega_out = (100.0 - t / 1000.0) / ratio;
        (t, omega_out)
    };
    for (name, mut solver) in solvers() {
        let solution = run(
            &model,
            solver.as_mut(),
            3.0,
            1e-10,
            OutputGrid::Times(vec![0.9, 3.0]),
        );
        let at_event: Vec<usize> = (0..solution.n_samples())
            .filter(|&k| solution.times[k] == 1.0)
            .collect();
        assert_eq!(at_event.len(), 2, "{name}: two rows at the gear change");
        let (before, after) = (at_event[0], at_event[1]);
        let (y_before, y_after) = (
            solution.y(before).expect("row"),
            solution.y(after).expect("row"),
        );
        assert_eq!(y_before, y_after, "{name}: the state does not jump");
        let jump = solution.outputs_at(after).expect("row")[torque]
            - solution.outputs_at(before).expect("row")[torque];
        let expected_jump = 20.0 * (4.0 - 2.0) * y_before[output_rate];
        assert!(
            (jump - expected_jump).abs() <= 1e-9 * expected_jump,
            "{name}: torque jump {jump} against {expected_jump}"
        );
        for (k, ratio) in [(0, 4.0), (solution.n_samples() - 1, 2.0)] {
            let (t, omega_out) = steady(ratio);
            let y = solution.y(k).expect("row");
            let got = solution.outputs_at(k).expect("row")[torque];
            assert!(
                (got - t).abs() <= 1e-7 * t,
                "{name}: torque {got} in ratio {ratio}, expected {t}"
            );
            assert!(
                (y[output_rate] - omega_out).abs() <= 1e-7 * omega_out,
                "{name}: ω_out {} in ratio {ratio}, expected {omega_out}",
                y[output_rate]
            );
            assert!(
                (y[twist] - t / 1e4).abs() <= 1e-7 * t / 1e4,
                "{name}: twist {} in ratio {ratio}",
                y[twist]
            );
        }
    }
}

/// The engine's corners are rounded as documented: at the rated point, where the
/// characteristic (600 N·m) meets the regulator line, the torque is 600 - δ/4 with the default
/// δ = 600 / 50 = 12 N·m; where the regulator line reaches the friction torque, -60 N·m (at
/// ω_hi + 60 N·m / droop), it is -60 + δ/4; outside the bands the branches hold exactly; and
/// at the bands' edges the slope is continuous (C¹).
#[test]
fn the_engines_corners_are_rounded_by_a_quarter_of_the_rounding() {
    let model = compiled("engine.emtm", "Corners");
    let p = model.default_prepared();
    let rate = y_index(&model, "der(engine.shaft)");
    let torque_index = output_index(&model, "engine.torque");
    let mut y = vec![0.0; model.dims().n_y()];
    let mut outputs = vec![0.0; model.output_names().len()];
    let mut torque = |omega: f64| {
        y[rate] = omega;
        model.eval_outputs(0.0, &y, &p, &mut outputs);
        outputs[torque_index]
    };
    let rpm = std::f64::consts::PI / 30.0;
    let (rated, high_idle) = (2100.0 * rpm, 2300.0 * rpm);
    let droop = 600.0 / (high_idle - rated);
    // The characteristic's slopes on either side of the rated point, N·m per rad/s.
    let (below, above) = (-100.0 / (700.0 * rpm), -80.0 / (200.0 * rpm));
    let full = |omega: f64| {
        if omega < rated {
            600.0 + below * (omega - rated)
        } else {
            600.0 + above * (omega - rated)
        }
    };
    let governed = |omega: f64| droop * (high_idle - omega);
    let cases = [
        ("the rated corner", rated, 600.0 - 3.0),
        ("the friction corner", high_idle + 60.0 / droop, -60.0 + 3.0),
        ("the characteristic", rated - 5.0, full(rated - 5.0)),
        ("the regulator", rated + 3.0, governed(rated + 3.0)),
        ("motored", high_idle + 10.0, -60.0),
    ];
    for (what, omega, expected) in cases {
        let got = torque(omega);
        assert!(
            (got - expected).abs() <= 1e-9,
            "{what}: {got} N·m at {omega} rad/s, expected {expected}"
        );
    }
    // The bands end where the branches are δ apart: gap(ω) = full - governed = ±12 N·m.
    let edges = [
        rated - 12.0 / (droop + below),
        rated + 12.0 / (droop + above),
        high_idle + (60.0 - 12.0) / droop,
        high_idle + (60.0 + 12.0) / droop,
    ];
    for edge in edges {
        // One-sided differences; the slopes there are of the order of the droop, 28.6 N·m·s.
        let h = 1e-6;
        let left = (torque(edge) - torque(edge - h)) / h;
        let right = (torque(edge + h) - torque(edge)) / h;
        assert!(
            (left - right).abs() <= 1e-3 * droop,
            "slopes {left} and {right} at the band's edge {edge} rad/s"
        );
    }
}

/// The default converter's characteristic has the shape its documentation states: K = 2.7 at
/// stall and 1 from the coupling point i = 0.85 on, and an efficiency K i that peaks near 0.87
/// between i = 0.7 and 0.8 in the converter range.
#[test]
fn the_default_converter_has_its_documented_shape() {
    let model = compiled("hydrodynamic.emtm", "Points");
    let p = model.default_prepared();
    let (pump, turbine) = (
        y_index(&model, "der(coupled_pump.shaft)"),
        y_index(&model, "der(coupled_turbine.shaft)"),
    );
    let [efficiency, pump_torque, turbine_torque] = [
        "coupled.efficiency",
        "coupled.pump_torque",
        "coupled.turbine_torque",
    ]
    .map(|name| output_index(&model, name));
    let mut y = vec![0.0; model.dims().n_y()];
    let mut outputs = vec![0.0; model.output_names().len()];
    let mut at = |ratio: f64| {
        y[pump] = 200.0;
        y[turbine] = 200.0 * ratio;
        model.eval_outputs(0.0, &y, &p, &mut outputs);
        let k = outputs[turbine_torque] / outputs[pump_torque];
        (k, outputs[efficiency])
    };
    assert!((at(0.0).0 - 2.7).abs() <= 1e-12, "K(0) = {}", at(0.0).0);
    for ratio in [0.85, 0.9, 0.95, 0.99] {
        assert!(
            (at(ratio).0 - 1.0).abs() <= 1e-12,
            "K({ratio}) = {}",
            at(ratio).0
        );
    }
    let (mut best, mut best_ratio) = (0.0, 0.0);
    for step in 0..=850 {
        let ratio = f64::from(step) / 1000.0;
        let (_, eta) = at(ratio);
        if eta > best {
            (best, best_ratio) = (eta, ratio);
        }
    }
    assert!(
        (0.86..=0.88).contains(&best) && (0.7..=0.8).contains(&best_ratio),
        "peak efficiency {best} at i = {best_ratio}"
    );
}
