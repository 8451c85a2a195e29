//! The wheeled bulldozer of paper 002 (`examples/bulldozer.emtm`): steady travel against a
//! hand calculation through the gear ratios and the characteristics, the four segments of the
//! time diagram in order with the contact at the geometric instant, the drawing prism growing
//! as eq. 2 says, the energy books closing, the power-balance warning, and every transmission
//! variant digging to the end.

use crate::common;

use common::{compiled_model, config, example, output_index, param_index, solve, y_index};
use emtm_compiler::compiled::CompiledModel;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::solvers::{Dopri5, OutputGrid, Radau5, Solver};

const G: f64 = 9.81;
const M_CHASSIS: f64 = 8800.0;
const M_BLADE: f64 = 1200.0;
const RADIUS: f64 = 0.75;
const ROLLING: f64 = 0.08;
const SLIP_A: f64 = 0.15;
const SLIP_B: f64 = 3.5;
const SLIP_N: f64 = 4.0;
/// Overall ratio in 1st gear: final drive × gearbox.
const RATIO_FIRST: f64 = 11.6 * 8.6;
const GEAR_EFFICIENCY: f64 = 0.9;
const STEERING_TORQUE: f64 = 12.0;
const CUTTING_DEPTH: f64 = 0.1;
/// The loose density at which soil joins the prism (ρ / k_p) and the blade's width.
const ACCRETION_DENSITY: f64 = 1800.0 / 1.25;
const BLADE_WIDTH: f64 = 3.0;

fn rpm(value: f64) -> f64 {
    value * std::f64::consts::PI / 30.0
}

/// The example's text, with `extra` (further models using its component) appended.
fn source(extra: &str) -> String {
    format!("{}\n{extra}", example("bulldozer.emtm"))
}

fn compile(text: &str, variant: &str, jacobian: bool) -> CompiledModel {
    compiled_model("bulldozer.emtm", text, variant, jacobian)
}

/// The parameter vector with `changes` (qualified names, SI values) applied.
fn params(model: &CompiledModel, changes: &[(&str, f64)]) -> Vec<f64> {
    let mut p = model.default_inputs().params().to_vec();
    for (name, value) in changes {
        p[param_index(model, name)] = *value;
    }
    p
}

fn run(
    model: &CompiledModel,
    p: &[f64],
    solver: &mut dyn Solver,
    rtol: f64,
    t_end: f64,
    dt_out: f64,
) -> Solution {
    let cfg = config(rtol, rtol * 1e-3, OutputGrid::Interval(dt_out));
    solve(solver, model, p, t_end, &cfg)
}

/// A column of the run: an entry of `y` or an output (SI), by name.
fn column(model: &CompiledModel, solution: &Solution, name: &str) -> Vec<f64> {
    let rows = 0..solution.n_samples();
    if model.y_names().iter().any(|n| n == name) {
        let index = y_index(model, name);
        return rows
            .map(|k| solution.y(k).expect("sample")[index])
            .collect();
    }
    let index = output_index(model, name);
    rows.map(|k| solution.outputs_at(k).expect("sample")[index])
        .collect()
}

fn last(model: &CompiledModel, solution: &Solution, name: &str) -> f64 {
    *column(model, solution, name).last().expect("a row")
}

/// Times at which `event` fired.
fn firings(solution: &Solution, event: &str) -> Vec<f64> {
    solution
        .events
        .iter()
        .filter(|record| record.name == event)
        .map(|record| record.time)
        .collect()
}

fn close(what: &str, got: f64, want: f64, relative: f64) {
    let error = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        error <= relative,
        "{what}: {got} against {want} (relative error {error:.2e}, allowed {relative:.0e})"
    );
}

// Steady travel on flat ground with the blade raised, in 1st gear at full lever, with linear
// converter tables so that the hand calculation below can invert them exactly. The blade's
// pump is given no displacement (its load would need the open-centre pressure drop).
const STEADY: &str = r#"
model SteadyTravel {
    gravity = [0, 0, -9.81] m/s^2;
    table capacity_linear(linear) {
        x = [0, 0.5, 0.85, 0.95, 1, 1.05];
        y = [3.5e-3, 3.27e-3, 2.66e-3, 1.33e-3, 0, -1.47e-3];
    }
    table ratio_linear(linear) { x = [0, 0.5, 0.85, 1]; y = [2.7, 1.6, 1, 1]; }
    instance dozer: WheeledBulldozer(primary_torque = primary.input_torque);
    instance primary: TorqueConverter(
        pump = dozer.engine.shaft,
        turbine = dozer.input.shaft,
        diameter = 0.34 m,
        capacity = capacity_linear,
        torque_ratio = ratio_linear,
    );
}
"#;

/// The steady state by hand, from the wheel back to the engine:
///
/// - on flat ground with no soil the traction equals the rolling resistance, Q = f R with
///   R the machine's weight, so φ = Q/R = f and the slip is eq. 6 at φ = f;
/// - the gearbox delivers Q r to the wheel, so it takes T = Q r / (i η) from the turbine;
/// - above the coupling point (K = 1) the converter passes the turbine torque unchanged to
///   the engine, whose governor (full lever, on its regulator branch) gives
///   `droop (ω_nl − ω)` = T + the steering pump's torque: that is the engine speed;
/// - the pump torque λ(i) ρ ω² D⁵ = T gives λ and so the speed ratio from the linear
///   capacity table, and the turbine speed; the wheel turns at ω_t / i_gear and the machine
///   moves at ω_w r (1 − s).
struct SteadyState {
    traction: f64,
    slip: f64,
    engine_speed: f64,
    speed_ratio: f64,
    turbine_speed: f64,
    wheel_speed: f64,
    speed: f64,
    turbine_torque: f64,
}

fn steady_by_hand() -> SteadyState {
    let weight = (M_CHASSIS + M_BLADE) * G;
    let traction = ROLLING * weight;
    let phi = traction / weight;
    let slip = SLIP_A * phi + SLIP_B * phi.powf(SLIP_N);
    let turbine_torque = traction * RADIUS / (RATIO_FIRST * GEAR_EFFICIENCY);
    // The governor: the regulator branch falls from the full-load torque at the rated speed
    // (591 N·m at 2100 rpm) to zero at high idle (2300 rpm).
    let droop = 591.0 / (rpm(2300.0) - rpm(2100.0));
    let engine_speed = rpm(2300.0) - (turbine_torque + STEERING_TORQUE) / droop;
    let (density, diameter) = (860.0, 0.34_f64);
    let lambda = turbine_torque / (density * engine_speed * engine_speed * diameter.powi(5));
    // λ falls linearly from 1.33e-3 at i = 0.95 to 0 at i = 1.
    assert!(
        (0.0..1.33e-3).contains(&lambda),
        "λ = {lambda} is not in the last segment"
    );
    let speed_ratio = 1.0 - 0.05 * lambda / 1.33e-3;
    // The component's ratio is ω_t ω_p / (ω_p² + ω0²), ω0 = 0.1 rad/s.
    let turbine_speed = speed_ratio * (engine_speed * engine_speed + 0.01) / engine_speed;
    let wheel_speed = turbine_speed / RATIO_FIRST;
    SteadyState {
        traction,
        slip,
        engine_speed,
        speed_ratio,
        turbine_speed,
        wheel_speed,
        speed: wheel_speed * RADIUS * (1.0 - slip),
        turbine_torque,
    }
}

#[test]
fn steady_travel_matches_the_hand_calculation_through_the_ratios_and_characteristics() {
    let text = source(STEADY);
    let expected = steady_by_hand();
    for (name, solver) in [
        ("dopri5", &mut Dopri5::new() as &mut dyn Solver),
        ("radau5", &mut Radau5::new()),
    ] {
        let model = compile(&text, "SteadyTravel", name == "radau5");
        let p = params(
            &model,
            &[("dozer.lowering_at", 1e3), ("dozer.pump_displacement", 0.0)],
        );
        let solution = run(&model, &p, solver, 1e-10, 40.0, 0.5);
        let at_end = |column_name: &str| last(&model, &solution, column_name);
        let tolerance = 1e-7;
        close(
            "traction",
            at_end("dozer.wheels.traction"),
            expected.traction,
            tolerance,
        );
        close(
            "rolling resistance",
            at_end("dozer.wheels.rolling_force"),
            expected.traction,
            tolerance,
        );
        close("slip", at_end("dozer.slip"), expected.slip, tolerance);
        close(
            "engine speed",
            at_end("der(dozer.engine.shaft)"),
            expected.engine_speed,
            tolerance,
        );
        close(
            "speed ratio",
            at_end("primary.speed_ratio"),
            expected.speed_ratio,
            tolerance,
        );
        close(
            "turbine speed",
            at_end("der(dozer.input.shaft)"),
            expected.turbine_speed,
            tolerance,
        );
        close(
            "wheel speed",
            at_end("der(dozer.wheels.axle)"),
            expected.wheel_speed,
            tolerance,
        );
        close(
            "travel speed",
            at_end("der(dozer.travel)"),
            expected.speed,
            tolerance,
        );
        close(
            "turbine torque",
            at_end("primary.turbine_torque"),
            expected.turbine_torque,
            tolerance,
        );
        close(
            "engine torque",
            at_end("dozer.engine_torque"),
            expected.turbine_torque + STEERING_TORQUE,
            tolerance,
        );
        // The raised blade hangs on the cylinder: p_ann A_ann - p_cap A_cap = m g. (The
        // valve's leakage lets the pressures drift a little while the rods creep at 1e-7 m/s,
        // so this checks the balance of forces, not each pressure.)
        let (bore, rod) = (0.1414_f64, 0.0707_f64);
        let cap_area = std::f64::consts::PI * bore * bore / 4.0;
        let annulus_area = std::f64::consts::PI * (bore * bore - rod * rod) / 4.0;
        let held = at_end("dozer.annulus_pressure") * annulus_area
            - at_end("dozer.cap_pressure") * cap_area;
        close("cylinder force", held, M_BLADE * G, 1e-5);
    }
}

/// The reference machine's run (torque converter), stiff solver, rows every 5 ms.
fn reference_run() -> (CompiledModel, Solution) {
    let model = compile(&example("bulldozer.emtm"), "TorqueConverterDrive", true);
    let p = model.default_inputs().params().to_vec();
    let solution = run(&model, &p, &mut Radau5::new(), 1e-8, 40.0, 0.005);
    (model, solution)
}

#[test]
fn the_four_segments_occur_in_order_with_the_contact_at_the_geometric_instant() {
    let (model, solution) = reference_run();
    let single = |event: &str| {
        let times = firings(&solution, event);
        assert_eq!(times.len(), 1, "`{event}` fired at {times:?}");
        times[0]
    };
    let c1 = single("dozer.lower");
    let c2 = single("dozer.contact");
    let c3 = single("dozer.depth_reached");
    let c4 = single("dozer.full");
    assert_eq!(c1, 2.0, "C1 is the time event at 2 s");
    assert!(
        c1 < c2 && c2 < c3 && c3 < c4,
        "C1..C4 = {c1}, {c2}, {c3}, {c4}"
    );
    let stop = solution.event_summary.stop.as_ref().expect("stopped");
    assert_eq!(stop.name, "dozer.full");

    // The edge's height is the blade's coordinate: it is zero at C2 (the event is located on
    // the dense output to 1e-12 s; the blade moves at about 0.12 m/s) and positive before,
    // and the chip is the cutting depth at C3.
    let times = &solution.times;
    let lift = column(&model, &solution, "dozer.lift");
    let at = |t: f64| {
        let k = times
            .iter()
            .position(|&s| s == t)
            .expect("a row at the event");
        lift[k]
    };
    assert!(at(c2).abs() < 1e-9, "edge height at C2: {} m", at(c2));
    assert!(
        (at(c3) + CUTTING_DEPTH).abs() < 1e-9,
        "edge at C3: {} m",
        at(c3)
    );
    for (k, &t) in times.iter().enumerate() {
        if t < c2 {
            assert!(lift[k] > 0.0, "the edge is in the soil at {t} s before C2");
        }
    }
    // Before C1 the rods are locked: the blade holds its height (the oil's stiffness
    // against nothing but the blade's weight, which the start pressure balances).
    for (k, &t) in times.iter().enumerate() {
        if t <= c1 {
            assert!(
                (lift[k] - 0.35).abs() < 1e-6,
                "the blade moved before C1: {} at {t}",
                lift[k]
            );
        }
    }
    // The valve (the second discrete value; lock = 0, extend = 1): locked before C1 and from
    // C3 on, extending between; rows at an event instant show the values before and after.
    let n_discrete = solution.n_discrete;
    for (k, &t) in times.iter().enumerate() {
        let valve = solution.discrete[k * n_discrete + 1];
        let expected = if t > c1 && t < c3 { 1.0 } else { 0.0 };
        if t != c1 && t != c3 {
            assert_eq!(valve, expected, "valve at {t} s");
        }
    }
    // Once the spool has closed (its lag is 80 ms), the rods are locked and the chip stays
    // within 1 % (the oil column gives a little under the soil's changing force).
    let chip = column(&model, &solution, "dozer.chip");
    let settled = times
        .iter()
        .position(|&s| s >= c3 + 0.2)
        .expect("rows after C3");
    for k in settled..times.len() {
        assert!(
            (chip[k] / chip[settled] - 1.0).abs() < 0.01,
            "the chip changed from {} m to {} m at {} s",
            chip[settled],
            chip[k],
            times[k]
        );
    }
}

#[test]
fn the_prism_grows_by_eq_2_while_the_chip_is_cut() {
    let (model, solution) = reference_run();
    let times = &solution.times;
    let x = column(&model, &solution, "dozer.travel");
    let prism = column(&model, &solution, "dozer.prism");
    let chip = column(&model, &solution, "dozer.chip");
    let c2 = firings(&solution, "dozer.contact")[0];
    let c3 = firings(&solution, "dozer.depth_reached")[0];
    // Eq. 2: dm = ρ/k_p · b · h · dx, so between rows m grows by ρ/k_p · b · ∫ h dx
    // (trapezoidal: h varies smoothly, rows are 5 ms apart).
    let mut predicted = prism[0];
    for k in 1..times.len() {
        let dx = x[k] - x[k - 1];
        predicted += ACCRETION_DENSITY * BLADE_WIDTH * 0.5 * (chip[k] + chip[k - 1]) * dx;
    }
    let final_prism = *prism.last().expect("row");
    close("prism at C4", final_prism, predicted, 1e-4);
    assert_eq!(prism[0], 0.0, "the prism starts empty");
    // Nothing joins before the contact (at the contact's row, the dense output of the step
    // that crossed it shows a trace of the growth after it: less than a milligram).
    for (k, &t) in times.iter().enumerate() {
        if t <= c2 {
            assert!(
                prism[k].abs() < 1e-6,
                "{} kg of soil at {t} s, before the contact",
                prism[k]
            );
        }
    }
    // Once the rods are locked after C3 (constant chip) the growth is linear in the travel at
    // the rate ρ/k_p b h: that line fits every later row within 1 % of the mass.
    let start = times
        .iter()
        .position(|&s| s >= c3 + 0.2)
        .expect("rows after C3");
    let rate = ACCRETION_DENSITY * BLADE_WIDTH * chip[start];
    for k in start..times.len() {
        let line = prism[start] + rate * (x[k] - x[start]);
        assert!(
            (prism[k] - line).abs() < 0.01 * prism[k],
            "at {} s the prism is {} kg, the line {line}",
            times[k],
            prism[k]
        );
    }
}

// The energy books: every power term of the machine integrated as a state.
const AUDIT: &str = r#"
model EnergyAudit {
    gravity = [0, 0, -9.81] m/s^2;
    instance dozer: WheeledBulldozer(primary_torque = primary.input_torque);
    instance primary: TorqueConverter(pump = dozer.engine.shaft, turbine = dozer.input.shaft, diameter = 0.34 m);

    let v: m/s = der(dozer.travel);
    let lift_rate: m/s = der(dozer.lift);
    let cyl = dozer.cylinder.speed;

    // What the engine gives its shaft.
    state engine_work: J = 0 J;
    der(engine_work) = dozer.engine.power;
    // Losses of the drive: converter, gearbox (damping and teeth), tyres (slip, rolling).
    state drive_losses: J = 0 J;
    der(drive_losses) = primary.loss + dozer.gearbox.loss + dozer.wheels.slip_loss + dozer.wheels.rolling_loss;
    // The soil: cutting and friction along the travel, the edge's upward force, and the
    // kinetic energy lost as picked-up soil is brought to the machine's speed (½ ṁ v²).
    state soil_losses: J = 0 J;
    der(soil_losses) = dozer.soil.power - dozer.soil.vertical_force * lift_rate + dozer.soil.accretion_loss;
    // The steering pump's load, all of it heat.
    state steering: J = 0 J;
    der(steering) = dozer.steering.power;
    // The hydraulics: the pump's own loss, the valves' and the relief's throttling, the
    // cylinder's friction, and the oil's compression (p V ṗ / K in each volume).
    state hydraulic_losses: J = 0 J;
    der(hydraulic_losses) = dozer.pump.power - dozer.pump.delivered * (dozer.supply.port - dozer.tank.port)
        + dozer.relief.relieved * (dozer.supply.port - dozer.tank.port)
        + dozer.distributor.p_a.through * (dozer.supply.port - dozer.cylinder.cap)
        + dozer.distributor.p_b.through * (dozer.supply.port - dozer.cylinder.annulus)
        + dozer.distributor.p_t.through * (dozer.supply.port - dozer.tank.port)
        + dozer.distributor.a_t.through * (dozer.cylinder.cap - dozer.tank.port)
        + dozer.distributor.b_t.through * (dozer.cylinder.annulus - dozer.tank.port)
        + dozer.cylinder.friction * cyl;
    state compression: J = 0 J;
    der(compression) = dozer.supply.port * (dozer.pump.delivered - dozer.relief.relieved - dozer.distributor.p_a.through - dozer.distributor.p_b.through - dozer.distributor.p_t.through)
        + dozer.cylinder.cap * (dozer.distributor.p_a.through - dozer.distributor.a_t.through - dozer.cylinder.area_cap * cyl)
        + dozer.cylinder.annulus * (dozer.distributor.p_b.through - dozer.distributor.b_t.through + dozer.cylinder.area_annulus * cyl);

    // What is stored: kinetic energy (the chassis with the three rotors' 1 kg each, the
    // blade, the prism, the rotations), the blade's height, the gearbox's twist.
    output kinetic: J = (dozer.m_chassis + dozer.m_blade + 3 kg + dozer.soil.mass) * v^2 / 2
        + dozer.m_blade * lift_rate^2 / 2
        + dozer.engine.kinetic_energy + dozer.input.kinetic_energy + dozer.wheels.kinetic_energy;
    output potential: J = dozer.m_blade * 9.81 m/s^2 * dozer.lift;
    output elastic: J = dozer.gearbox.elastic_energy;
}
"#;

#[test]
fn engine_work_equals_stored_energy_plus_every_loss() {
    let text = source(AUDIT);
    let model = compile(&text, "EnergyAudit", true);
    let p = model.default_inputs().params().to_vec();
    for (name, solver) in [
        ("radau5", &mut Radau5::new() as &mut dyn Solver),
        ("dopri5", &mut Dopri5::new()),
    ] {
        let solution = run(&model, &p, solver, 1e-10, 40.0, 0.05);
        let value = |column_name: &str| {
            let c = column(&model, &solution, column_name);
            (c[0], *c.last().expect("row"))
        };
        let (_, engine_work) = value("engine_work");
        let stored: f64 = ["kinetic", "potential", "elastic"]
            .iter()
            .map(|c| {
                let (start, end) = value(c);
                end - start
            })
            .sum();
        let accounts: f64 = [
            "drive_losses",
            "soil_losses",
            "steering",
            "hydraulic_losses",
            "compression",
        ]
        .iter()
        .map(|c| value(c).1)
        .sum();
        let residual = engine_work - stored - accounts;
        println!(
            "{name}: engine work {engine_work:.6e} J, stored {stored:.6e} J, losses \
             {accounts:.6e} J, residual {residual:.3e} J"
        );
        assert!(engine_work > 1e5, "the engine did {engine_work} J");
        for account in [
            "drive_losses",
            "soil_losses",
            "steering",
            "hydraulic_losses",
        ] {
            assert!(value(account).1 > 0.0, "{account} is not a loss");
        }
        assert!(
            residual.abs() <= 1e-6 * engine_work,
            "{name}: the books do not close: residual {residual} J of {engine_work} J"
        );
    }
}

#[test]
fn the_power_balance_warns_when_the_consumers_ask_for_more_than_the_nominal_power() {
    let model = compile(&example("bulldozer.emtm"), "TorqueConverterDrive", true);
    let nominal = model.default_inputs().params().to_vec();
    let quiet = run(&model, &nominal, &mut Radau5::new(), 1e-6, 40.0, 0.02);
    assert!(firings(&quiet, "dozer.overloaded").is_empty());
    // The margin is the nominal power less the three consumers' powers, each of which is the
    // torque it takes times the engine speed.
    let margin = column(&model, &quiet, "dozer.balance_margin");
    let speed = column(&model, &quiet, "der(dozer.engine.shaft)");
    let transmission = column(&model, &quiet, "primary.pump_torque");
    let pump = column(&model, &quiet, "dozer.hydraulics.power");
    for k in 0..margin.len() {
        let demand = transmission[k] * speed[k] + pump[k] + STEERING_TORQUE * speed[k];
        let error = (margin[k] - (130e3 - demand)).abs();
        assert!(
            error < 1e-6,
            "margin {} W against {} W",
            margin[k],
            130e3 - demand
        );
    }
    // Independently of those definitions: the engine gives its power to the consumers and to
    // its flywheel, J ω dω/dt (the rate from the rows by a central difference), so in steady
    // travel before C1 the two sides agree.
    let power = column(&model, &quiet, "dozer.engine.power");
    let k = quiet
        .times
        .iter()
        .rposition(|&t| t < 2.0)
        .expect("rows before C1")
        - 1;
    let rate = (speed[k + 1] - speed[k - 1]) / (quiet.times[k + 1] - quiet.times[k - 1]);
    let flywheel = 2.2 * speed[k] * rate;
    close("engine power", 130e3 - margin[k] + flywheel, power[k], 1e-5);
    // With a smaller engine's rating the same digging overloads it.
    let small = params(&model, &[("dozer.nominal_power", 60e3)]);
    let loaded = run(&model, &small, &mut Radau5::new(), 1e-6, 40.0, 0.02);
    let warned = firings(&loaded, "dozer.overloaded");
    assert!(!warned.is_empty(), "no warning at 60 kW");
    let margin = column(&model, &loaded, "dozer.balance_margin");
    let first = loaded
        .times
        .iter()
        .position(|&t| t == warned[0])
        .expect("row");
    assert!(
        margin[first].abs() < 1.0,
        "the warning fires where the margin crosses zero"
    );
}

#[test]
fn every_transmission_variant_digs_through_the_four_segments() {
    let text = example("bulldozer.emtm");
    for variant in [
        "TorqueConverterDrive",
        "FluidCouplingDrive",
        "MechanicalDrive",
        "HydrostaticDrive",
    ] {
        let model = compile(&text, variant, true);
        let p = model.default_inputs().params().to_vec();
        let solution = run(&model, &p, &mut Radau5::new(), 1e-6, 40.0, 0.02);
        let stop = solution.event_summary.stop.as_ref().expect("stopped");
        assert_eq!(stop.name, "dozer.full", "{variant}");
        for event in ["dozer.lower", "dozer.contact", "dozer.depth_reached"] {
            assert_eq!(firings(&solution, event).len(), 1, "{variant}: {event}");
        }
        // The blade is full: 95 % of ρ/k_p b H² / (2 tan 40°).
        let capacity =
            ACCRETION_DENSITY * BLADE_WIDTH * 1.1_f64.powi(2) / (2.0 * 40_f64.to_radians().tan());
        close(
            &format!("{variant}: prism at the stop"),
            last(&model, &solution, "dozer.prism"),
            0.95 * capacity,
            1e-6,
        );
        // The wheels grip throughout: the slip stays below full slip, and the traction below
        // the adhesion limit (φ at s = 1 of the slip law) times the normal load.
        let slip = column(&model, &solution, "dozer.slip");
        let traction = column(&model, &solution, "dozer.wheels.traction");
        let limit = last(&model, &solution, "dozer.wheels.adhesion_limit");
        let weight = (M_CHASSIS + M_BLADE) * G;
        let vertical = column(&model, &solution, "dozer.soil.vertical_force");
        for k in 0..slip.len() {
            assert!(slip[k] < 1.0, "{variant}: full slip at row {k}");
            assert!(
                traction[k] < limit * (weight - vertical[k]),
                "{variant}: traction {} N beyond adhesion at row {k}",
                traction[k]
            );
        }
    }
}
