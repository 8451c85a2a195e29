//! The hydraulics library (`std.hydraulics`) against independent references: the static
//! balance of a cylinder and a spring, the hydraulic-spring frequency, the volume balance of
//! a whole circuit, and the flow divider's share.

use crate::common;

use common::{compiled_model, config, output_index, test_file, y_index};
use emtm_compiler::compiled::CompiledModel;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, OutputGrid, Radau5};

fn compiled(file: &str, model_name: &str) -> CompiledModel {
    compiled_model(file, &test_file("hydraulics", file), model_name, false)
}

fn run(model: &CompiledModel, t_end: f64, config: &Config) -> Solution {
    let solution = RunPlan::new(model, t_end, config.clone()).simulate(&mut Radau5::new());
    if let Some(failure) = &solution.failure {
        panic!("run failed: {failure}");
    }
    solution
}

const BORE: f64 = 0.080;
const ROD: f64 = 0.040;
const DEAD: f64 = 1e-4;
const STROKE: f64 = 0.4;
const CLOSED: f64 = 0.5;
const BULK: f64 = 1.4e9;
const MASS: f64 = 500.0;
const K_SPRING: f64 = 2e6;

fn areas() -> (f64, f64) {
    let cap = std::f64::consts::PI * BORE * BORE / 4.0;
    (cap, std::f64::consts::PI * (BORE * BORE - ROD * ROD) / 4.0)
}

#[test]
fn a_cylinder_against_a_spring_settles_where_pressure_times_area_equals_the_load() {
    let m = compiled("spring_cylinder.emtm", "Static");
    let cfg = config(1e-9, 1e-12, OutputGrid::Times(vec![20.0]));
    let solution = run(&m, 20.0, &cfg);
    let y = solution.last_y().expect("the end state");
    let outputs = solution
        .outputs_at(solution.n_samples() - 1)
        .expect("outputs");
    let x = y[y_index(&m, "rig.x")];
    let cap = outputs[output_index(&m, "rig.cap")];
    let annulus = outputs[output_index(&m, "rig.annulus")];
    let (area_cap, area_annulus) = areas();
    // At rest no oil flows, so the cap chamber is at the source's 5 MPa and the annulus at
    // the tank's 0; the spring then carries p A.
    let load = K_SPRING * (x - 0.5);
    eprintln!("static: x = {x} m, cap {cap} Pa, annulus {annulus} Pa, load {load} N");
    assert!((cap - 5e6).abs() <= 1.0, "cap pressure {cap} Pa");
    assert!(annulus.abs() <= 1.0, "annulus pressure {annulus} Pa");
    let balance = cap * area_cap - annulus * area_annulus;
    assert!(
        ((balance - load) / load).abs() <= 1e-7,
        "p A = {balance} N vs spring {load} N"
    );
    let expected_x = 0.5 + 5e6 * area_cap / K_SPRING;
    assert!((x - expected_x).abs() <= 1e-7, "x = {x} vs {expected_x}");
}

#[test]
fn closed_chambers_oscillate_at_the_hydraulic_spring_frequency() {
    // Linearised about the equilibrium x_e: the chambers' oil springs K A²/V add to the
    // mechanical spring, ω² = (k + K (A_cap² / V_cap + A_ann² / V_ann)) / m, with the
    // volumes at x_e. Both chambers are closed, so the oil mass in each is fixed and x_e
    // follows from the initial state: the cap pressure p0 at x0 drops to p0 - K A dx / V
    // (linear in the small dx) when the piston moves out by dx.
    let m = compiled("spring_cylinder.emtm", "Closed");
    let (area_cap, area_annulus) = areas();
    let (x0, p0) = (0.6, 39.8887e6);
    let volume_cap = |x: f64| DEAD + area_cap * (x - CLOSED);
    let volume_annulus = |x: f64| DEAD + area_annulus * (STROKE - (x - CLOSED));
    let k_oil = |x: f64| {
        BULK * (area_cap * area_cap / volume_cap(x)
            + area_annulus * area_annulus / volume_annulus(x))
    };
    // Force balance at x_e (first order in dx): p0 A - k_oil dx = k (x0 + dx - 0.5).
    let dx = (p0 * area_cap - K_SPRING * (x0 - 0.5)) / (K_SPRING + k_oil(x0));
    let x_e = x0 + dx;
    let omega = ((K_SPRING + k_oil(x_e)) / MASS).sqrt();
    let period_exact = 2.0 * std::f64::consts::PI / omega;

    let t_end = 0.2;
    let cfg = config(1e-10, 1e-12, OutputGrid::Interval(2e-5));
    let solution = run(&m, t_end, &cfg);
    let v_index = y_index(&m, "der(rig.x)");
    // Upward zero crossings of the velocity, linearly interpolated.
    let mut crossings = Vec::new();
    for k in 1..solution.n_samples() {
        let (a, b) = (
            solution.y(k - 1).expect("sample")[v_index],
            solution.y(k).expect("sample")[v_index],
        );
        if a < 0.0 && b >= 0.0 {
            let (ta, tb) = (solution.times[k - 1], solution.times[k]);
            crossings.push(ta + (tb - ta) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() >= 5, "only {} periods", crossings.len());
    let n = crossings.len() - 1;
    let period = (crossings[n] - crossings[0]) / n as f64;
    let relative = (period - period_exact).abs() / period_exact;
    eprintln!(
        "hydraulic spring: period {period:.6e} s vs {period_exact:.6e} s ({relative:.2e} relative), \
         {n} periods, oil stiffness {:.4e} N/m",
        k_oil(x_e)
    );
    assert!(relative <= 0.01, "period off by {relative:e}");
}

#[test]
fn the_volume_pumped_in_equals_the_volume_returned_swept_and_compressed() {
    let m = compiled("bookkeeping.emtm", "Bookkeeping");
    let t_end = 4.0;
    let cfg = config(1e-10, 1e-14, OutputGrid::Times(vec![0.0, t_end]));
    let solution = run(&m, t_end, &cfg);
    let first = solution.y(0).expect("start");
    let last = solution.last_y().expect("end");
    let get = |y: &[f64], name: &str| y[y_index(&m, name)];
    let bulk = 1.4e9;
    let (area_cap, area_annulus) = {
        let (b, r) = (0.090_f64, 0.050_f64);
        let pi = std::f64::consts::PI;
        (pi * b * b / 4.0, pi * (b * b - r * r) / 4.0)
    };
    let (dead, stroke, closed) = (1e-4, 0.5, 0.6);
    let travel = |y: &[f64]| get(y, "z") - closed;
    let v_cap = |y: &[f64]| dead + area_cap * travel(y);
    let v_annulus = |y: &[f64]| dead + area_annulus * (stroke - travel(y));
    // ∫ (V/K) dp for each node: constant volumes give V Δp / K; the chambers' by parts.
    let line = 0.5e-3 * (get(last, "pump_line.port") - get(first, "pump_line.port")) / bulk;
    let cap = (v_cap(last) * get(last, "cylinder.cap")
        - v_cap(first) * get(first, "cylinder.cap")
        - get(last, "work_cap"))
        / bulk;
    let annulus = (v_annulus(last) * get(last, "cylinder.annulus")
        - v_annulus(first) * get(first, "cylinder.annulus")
        - get(last, "work_annulus"))
        / bulk;
    let swept = (v_cap(last) - v_cap(first)) + (v_annulus(last) - v_annulus(first));
    let pumped = get(last, "pumped");
    let returned = get(last, "returned");
    let imbalance = pumped - returned - swept - line - cap - annulus;
    eprintln!(
        "volume balance: pumped {pumped:.9e} m^3, returned {returned:.9e}, swept {swept:.9e}, \
         compressed {:.3e} + {:.3e} + {:.3e}, imbalance {imbalance:.3e} ({:.2e} of pumped); \
         travel {:.4} m",
        line,
        cap,
        annulus,
        imbalance / pumped,
        travel(last)
    );
    assert!(travel(last) > 0.15, "the load hardly moved");
    assert!(returned > 0.1 * pumped, "too little went back to the tank");
    assert!(
        imbalance.abs() <= 1e-7 * pumped,
        "imbalance {imbalance:e} m^3 of {pumped:e}"
    );
}

#[test]
fn the_flow_divider_shares_the_flow_in_its_displacement_ratio_whatever_the_loads() {
    let m = compiled("divider.emtm", "Divider");
    let t_end = 2.0;
    let cfg = config(1e-9, 1e-12, OutputGrid::Times(vec![t_end]));
    let solution = run(&m, t_end, &cfg);
    let outputs = solution
        .outputs_at(solution.n_samples() - 1)
        .expect("outputs");
    let share = outputs[output_index(&m, "share_a")];
    let (p_a, p_b) = (
        outputs[output_index(&m, "p_a")],
        outputs[output_index(&m, "p_b")],
    );
    let (q_a, q_b) = (
        outputs[output_index(&m, "q_a")],
        outputs[output_index(&m, "q_b")],
    );
    // Outputs are read in SI.
    eprintln!(
        "divider: share {share}, q {:.6} + {:.6} L/min, p {:.4} / {:.4} MPa",
        q_a * 6e4,
        q_b * 6e4,
        p_a * 1e-6,
        p_b * 1e-6
    );
    assert!(
        (p_b - p_a).abs() > 5e6,
        "the loads should differ: {p_a} vs {p_b} Pa"
    );
    assert!((share - 0.6).abs() <= 1e-6, "share {share}");
    let total = 40.0 / 6e4;
    assert!(
        ((q_a + q_b) - total).abs() <= 1e-6 * total,
        "total {} m^3/s",
        q_a + q_b
    );
}
