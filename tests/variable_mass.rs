//! Masses that depend on first-order states (a growing soil prism, a filling bucket), against
//! closed forms of the Meshchersky equation with the joining mass at rest: `d(m v)/dt = F`.
//!
//! The models are `tests/variable_mass/*.emtm`. Every integration runs at `rtol = 1e-10`
//! (`atol = 1e-12`) and is checked to 1e-8 relative unless a comment says otherwise: the
//! closed forms are exact, so the tolerance only has to cover the integrator's global error,
//! about a hundred times its local tolerance over these runs.

use crate::common;

use common::{config, model, system_with_form, y_index};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::System;
use emtm_compiler::symbolic::lagrange::Form;
use emtm_runtime::error::InputError;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid, Radau5, Solver};
use emtm_runtime::system::MechanicalSystem;

const RTOL: f64 = 1e-10;
const ATOL: f64 = 1e-12;
const CHECK: f64 = 1e-8;

fn source(name: &str) -> String {
    let path = format!("{}/tests/variable_mass/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// The model compiled in both forms of the velocity terms: the accretion term is added to
/// each, and both must give the same motion.
fn both_forms(name: &str) -> Vec<(Form, System)> {
    [Form::Christoffel, Form::Momentum]
        .into_iter()
        .map(|form| (form, system_with_form(&source(name), Some(form))))
        .collect()
}

fn run(model: &CompiledModel, solver: &mut dyn Solver, times: &[f64]) -> Solution {
    let cfg = config(RTOL, ATOL, OutputGrid::Times(times.to_vec()));
    let t_end = *times.last().expect("at least one output time");
    let solution = RunPlan::new(model, t_end, cfg).simulate(solver);
    if let Some(failure) = &solution.failure {
        panic!("run failed: {failure}");
    }
    assert_eq!(solution.n_samples(), times.len());
    solution
}

/// Panics unless `value` is within `tolerance` of `expected`, relatively; returns the error.
fn assert_relative(what: &str, value: f64, expected: f64, tolerance: f64) -> f64 {
    let error = (value - expected).abs() / expected.abs().max(1e-300);
    assert!(
        error <= tolerance,
        "{what}: {value} vs {expected} (relative error {error:e} > {tolerance:e})"
    );
    error
}

/// `m0 = 2 kg`, `k = 0.5 kg/s`, `F = 3 N`, `v0 = 1.5 m/s` (the model's values).
const M0: f64 = 2.0;
const K: f64 = 0.5;
const F: f64 = 3.0;
const V0: f64 = 1.5;

/// `v(t) = (m0 v0 + F t) / (m0 + k t)`, and its integral
/// `x(t) = (F/k) t + ((m0 v0 − F m0/k) / k) ln((m0 + k t) / m0)`.
fn accretion_closed_form(t: f64) -> (f64, f64, f64) {
    let m = M0 + K * t;
    let v = (M0 * V0 + F * t) / m;
    let x = F / K * t + (M0 * V0 - F * M0 / K) / K * (m / M0).ln();
    (x, v, m)
}

const ACCRETION_TIMES: [f64; 4] = [0.5, 1.0, 2.5, 4.0];

#[test]
fn a_pushed_cart_gathering_mass_follows_the_momentum_balance() {
    let mut worst = 0.0_f64;
    for (form, system) in both_forms("linear_accretion.emtm") {
        let m = model(&system, Backend::Jit);
        assert!(m.dims().mass_depends_on_states);
        let solution = run(&m, &mut Dopri5::new(), &ACCRETION_TIMES);
        let (ix, iv, im) = (y_index(&m, "x"), y_index(&m, "der(x)"), y_index(&m, "m"));
        for (k, &t) in ACCRETION_TIMES.iter().enumerate() {
            let y = solution.y(k).expect("sample");
            let (x, v, mass) = accretion_closed_form(t);
            let label = |what: &str| format!("{form:?}, {what}({t})");
            worst = worst.max(assert_relative(&label("x"), y[ix], x, CHECK));
            worst = worst.max(assert_relative(&label("v"), y[iv], v, CHECK));
            worst = worst.max(assert_relative(&label("m"), y[im], mass, CHECK));
            // The momentum output is m v = m0 v0 + F t.
            let momentum = solution.outputs_at(k).expect("outputs")[0];
            worst = worst.max(assert_relative(
                &label("m v"),
                momentum,
                M0 * V0 + F * t,
                CHECK,
            ));
        }
    }
    eprintln!("cart gathering mass: worst relative error {worst:e}");
}

/// `dT/dt = F v − ½ ṁ v²`: the kinetic energy grows by the work of F less what the joining
/// mass dissipates (it is brought from rest to the cart's speed, an inelastic collision). The
/// model integrates both as states; the energy report (`T` with the current mass) must balance
/// them.
#[test]
fn accretion_from_rest_dissipates_half_the_mass_rate_times_the_speed_squared() {
    let mut worst = 0.0_f64;
    let system = system_with_form(&source("linear_accretion.emtm"), None);
    let m = model(&system, Backend::Jit);
    let solution = run(&m, &mut Dopri5::new(), &ACCRETION_TIMES);
    let p = m.default_prepared();
    let (iw, il) = (y_index(&m, "work"), y_index(&m, "lost"));
    let kinetic_at_start = 0.5 * M0 * V0 * V0;
    let mut y0 = vec![0.0; m.dims().n_y()];
    m.initial_state(&p, &mut y0);
    assert_relative("T(0)", m.energy(0.0, &y0, &p).0, kinetic_at_start, 1e-15);
    for (k, &t) in ACCRETION_TIMES.iter().enumerate() {
        let y = solution.y(k).expect("sample");
        let (kinetic, potential) = m.energy(t, y, &p);
        let (_, v, mass) = accretion_closed_form(t);
        worst = worst.max(assert_relative(
            &format!("T({t}) = ½ m v²"),
            kinetic,
            0.5 * mass * v * v,
            CHECK,
        ));
        assert_eq!(potential, 0.0, "no gravity, no springs");
        let (work, lost) = (y[iw], y[il]);
        assert!(lost > 0.0, "accretion from rest dissipates");
        // Relative to the work, the largest of the terms that balance.
        let imbalance = (kinetic - kinetic_at_start) - (work - lost);
        assert!(
            imbalance.abs() <= CHECK * work,
            "t = {t}: T − T(0) = {}, work − lost = {} (imbalance {imbalance:e})",
            kinetic - kinetic_at_start,
            work - lost
        );
    }
    eprintln!("energy balance: worst relative error {worst:e}");
}

#[test]
fn a_growing_mass_on_a_free_arm_conserves_angular_momentum() {
    let mut worst = 0.0_f64;
    // J = 0.8 kg m², r = 0.6 m, m0 = 0.5 kg, k = 0.25 kg/s, ω0 = 4 rad/s.
    let (j, r, m0, k, omega0) = (0.8, 0.6, 0.5, 0.25, 4.0);
    let momentum = (j + m0 * r * r) * omega0;
    let times = [1.0, 2.0, 5.0];
    for (form, system) in both_forms("rotating_arm.emtm") {
        let m = model(&system, Backend::Jit);
        let solution = run(&m, &mut Dopri5::new(), &times);
        let (iphi, iw) = (y_index(&m, "phi"), y_index(&m, "der(phi)"));
        for (sample, &t) in times.iter().enumerate() {
            let y = solution.y(sample).expect("sample");
            let inertia = j + (m0 + k * t) * r * r;
            // ω = L / (J + m r²), φ = ∫ ω dt = L / (k r²) ln(I(t) / I(0)).
            let omega = momentum / inertia;
            let phi = momentum / (k * r * r) * (inertia / (j + m0 * r * r)).ln();
            let label = |what: &str| format!("{form:?}, {what}({t})");
            worst = worst.max(assert_relative(&label("ω"), y[iw], omega, CHECK));
            worst = worst.max(assert_relative(&label("φ"), y[iphi], phi, CHECK));
            let output = solution.outputs_at(sample).expect("outputs")[0];
            worst = worst.max(assert_relative(
                &label("(J + m r²) ω"),
                output,
                momentum,
                CHECK,
            ));
        }
    }
    eprintln!("growing mass on an arm: worst relative error {worst:e}");
}

#[test]
fn a_filling_bucket_weighs_its_current_mass() {
    let mut worst = 0.0_f64;
    // m0 = 4 kg, k = 1.5 kg/s, v0 = 2 m/s, g = 9.81 m/s², z0 = 20 m.
    let (m0, k, v0, g, z0) = (4.0_f64, 1.5_f64, 2.0_f64, 9.81_f64, 20.0_f64);
    let times = [0.5, 1.0, 2.0];
    for (form, system) in both_forms("falling_bucket.emtm") {
        let m = model(&system, Backend::Jit);
        let solution = run(&m, &mut Dopri5::new(), &times);
        let (iz, iv) = (y_index(&m, "z"), y_index(&m, "der(z)"));
        let (ih, ihv) = (y_index(&m, "h"), y_index(&m, "der(h)"));
        for (sample, &t) in times.iter().enumerate() {
            let y = solution.y(sample).expect("sample");
            // d(m v)/dt = −m g with m = m0 + k t: m v = m0 v0 − g (m0 t + ½ k t²), so with
            // u = m0 + k t and A = m0 v0 + g m0² / (2k), v = A / u − g u / (2k) and
            // z − z0 = (A / k) ln(u / m0) − g (u² − m0²) / (4 k²).
            let u = m0 + k * t;
            let a = m0 * v0 + g * m0 * m0 / (2.0 * k);
            let v = a / u - g * u / (2.0 * k);
            let z = z0 + a / k * (u / m0).ln() - g * (u * u - m0 * m0) / (4.0 * k * k);
            let label = |what: &str| format!("{form:?}, {what}({t})");
            worst = worst.max(assert_relative(&label("v"), y[iv], v, CHECK));
            worst = worst.max(assert_relative(&label("z"), y[iz], z, CHECK));
            // The hoist pulls exactly the current weight: the held bucket does not move (to
            // rounding: its acceleration is (m g − m g) / m).
            assert!(
                (y[ih] - 1.0).abs() <= 1e-12 && y[ihv].abs() <= 1e-12,
                "{}: the held bucket moved to h = {}, der(h) = {}",
                label("h"),
                y[ih],
                y[ihv]
            );
        }
        // The potential uses the current mass too: Π = −Σ m(x) g·r.
        let p = m.default_prepared();
        let y = solution.y(2).expect("sample");
        let (im, imh) = (y_index(&m, "m"), y_index(&m, "m_held"));
        let potential = g * (y[im] * y[iz] + y[imh] * y[ih]);
        assert_relative("Π(2)", m.energy(2.0, y, &p).1, potential, 1e-14);
    }
    eprintln!("filling bucket: worst relative error {worst:e}");
}

/// The momentum of the dozer and its prism changes by the impulse of the tracks alone,
/// whatever the prism's law: `(m_dozer + prism) v = M0 v0 + F t − c (x − x0)`.
#[test]
fn a_dozer_pushing_a_growing_prism_balances_momentum_with_the_impulse_of_its_tracks() {
    let mut worst = 0.0_f64;
    let (m_dozer, prism0, v0, traction, c_roll) = (18000.0, 200.0, 1.5, 30000.0, 4000.0);
    let times = [1.0, 4.0, 10.0];
    let system = system_with_form(&source("blade_prism.emtm"), None);
    let m = model(&system, Backend::Jit);
    let solution = run(&m, &mut Dopri5::new(), &times);
    let (ix, iv, ip) = (
        y_index(&m, "x"),
        y_index(&m, "der(x)"),
        y_index(&m, "prism"),
    );
    for (sample, &t) in times.iter().enumerate() {
        let y = solution.y(sample).expect("sample");
        let momentum = (m_dozer + y[ip]) * y[iv];
        let impulse = (m_dozer + prism0) * v0 + traction * t - c_roll * y[ix];
        worst = worst.max(assert_relative(
            &format!("momentum({t})"),
            momentum,
            impulse,
            CHECK,
        ));
    }
    // The prism grows and slows the machine below the speed traction and rolling resistance
    // alone would hold (F / c = 7.5 m/s, approached from 1.5 m/s).
    let last = solution.last_y().expect("last sample");
    assert!(last[ip] > 10.0 * prism0, "prism {} kg", last[ip]);
    assert!(last[iv] < traction / c_roll, "speed {} m/s", last[iv]);
    eprintln!("dozer momentum: worst relative error {worst:e}");
}

/// Radau IIA with the compiled Jacobian, whose `∂M/∂(q, x)` block carries the states'
/// columns, against Dormand–Prince and against the closed form.
#[test]
fn radau5_with_the_compiled_jacobian_agrees_with_dopri5() {
    let mut worst = 0.0_f64;
    let mut worst_difference = 0.0_f64;
    for name in [
        "linear_accretion.emtm",
        "rotating_arm.emtm",
        "falling_bucket.emtm",
        "blade_prism.emtm",
        "empty_start.emtm",
    ] {
        let system = system_with_form(&source(name), None);
        let implicit =
            CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
                .expect("code generation with the Jacobian");
        assert!(implicit.has_jacobian() && implicit.dims().mass_depends_on_states);
        let explicit = model(&system, Backend::Jit);
        let times = [1.0, 2.0];
        let radau = run(&implicit, &mut Radau5::new(), &times);
        let dopri = run(&explicit, &mut Dopri5::new(), &times);
        for (sample, t) in times.iter().enumerate() {
            let (a, b) = (
                radau.y(sample).expect("radau"),
                dopri.y(sample).expect("dopri"),
            );
            for (index, (ra, db)) in a.iter().zip(b).enumerate() {
                // Two solvers at rtol 1e-10: their difference is their two global errors.
                let scale = db.abs().max(1.0);
                worst_difference = worst_difference.max((ra - db).abs() / scale);
                assert!(
                    (ra - db).abs() <= CHECK * scale,
                    "{name}: y[{index}] at t = {t}: Radau5 {ra}, Dopri5 {db}"
                );
            }
        }
        if name == "linear_accretion.emtm" {
            let y = radau.y(1).expect("radau at 2 s");
            let (x, v, _) = accretion_closed_form(2.0);
            worst = worst.max(assert_relative(
                "Radau5 x(2)",
                y[y_index(&implicit, "x")],
                x,
                CHECK,
            ));
            worst = worst.max(assert_relative(
                "Radau5 v(2)",
                y[y_index(&implicit, "der(x)")],
                v,
                CHECK,
            ));
        }
    }
    eprintln!(
        "Radau5: worst relative error {worst:e} against the closed form, \
         {worst_difference:e} against Dopri5"
    );
}

#[test]
fn jit_and_interpreter_agree_on_variable_masses() {
    let system = system_with_form(&source("blade_prism.emtm"), None);
    let (jit, interp) = (
        model(&system, Backend::Jit),
        model(&system, Backend::Interpreter),
    );
    let times = [2.0, 10.0];
    let (a, b) = (
        run(&jit, &mut Dopri5::new(), &times),
        run(&interp, &mut Dopri5::new(), &times),
    );
    for (sample, t) in times.iter().enumerate() {
        let (ya, yb) = (a.y(sample).expect("jit"), b.y(sample).expect("interpreter"));
        assert!(
            ya.iter().zip(yb).all(|(p, q)| p.to_bits() == q.to_bits()),
            "the back ends differ at t = {t}: {ya:?} vs {yb:?}"
        );
    }
}

/// A run checks the masses at the initial state, where a state-dependent mass has its
/// initial value: a parameter set that makes it negative is refused before the run.
#[test]
fn a_mass_that_starts_negative_is_refused_before_the_run() {
    let system = system_with_form(&source("linear_accretion.emtm"), None);
    let m = model(&system, Backend::Jit);
    assert!(MechanicalSystem::new(&m, &m.default_inputs()).is_ok());
    let index = m
        .param_names
        .iter()
        .position(|n| n == "m0")
        .expect("parameter m0");
    let mut p = m.default_inputs().params().to_vec();
    p[index] = -1.0;
    match MechanicalSystem::new(&m, &m.inputs(&p)) {
        Err(InputError::NotPositive { what, value }) => {
            assert_eq!(what, "the mass of `cart`");
            assert_eq!(value, -1.0);
        }
        Err(other) => panic!("expected NotPositive, got {other:?}"),
        Ok(_) => panic!("a negative initial mass was accepted"),
    }
}

/// A growing mass may start at zero when something else carries the coordinate; then the
/// runtime's check before a run lets zero pass and refuses a negative start.
#[test]
fn a_mass_that_grows_may_start_empty() {
    let system = system_with_form(&source("empty_start.emtm"), None);
    let m = model(&system, Backend::Jit);
    let solution = run(&m, &mut Dopri5::new(), &ACCRETION_TIMES);
    let (ix, iv) = (y_index(&m, "x"), y_index(&m, "der(x)"));
    let mut worst = 0.0_f64;
    for (k, &t) in ACCRETION_TIMES.iter().enumerate() {
        let y = solution.y(k).expect("sample");
        let (x, v, _) = accretion_closed_form(t);
        worst = worst.max(assert_relative(&format!("x({t})"), y[ix], x, CHECK));
        worst = worst.max(assert_relative(&format!("v({t})"), y[iv], v, CHECK));
    }
    eprintln!("mass starting empty: worst relative error {worst:e}");

    // Starting the sand at `2 kg − m_cart`, a run with m_cart = 2.5 kg starts it below zero.
    let negative = source("empty_start.emtm")
        .replace("state sand: kg = 0 kg;", "state sand: kg = 2 kg - m_cart;");
    let system = system_with_form(&negative, None);
    let m = model(&system, Backend::Jit);
    let mut p = m.default_inputs().params().to_vec();
    let index = m
        .param_names
        .iter()
        .position(|n| n == "m_cart")
        .expect("m_cart");
    p[index] = 2.5;
    match MechanicalSystem::new(&m, &m.inputs(&p)) {
        Err(InputError::NotPositive { what, value }) => {
            assert_eq!(what, "the mass of `load`");
            assert_eq!(value, -0.5);
        }
        Err(other) => panic!("expected NotPositive, got {other:?}"),
        Ok(_) => panic!("a negative initial mass was accepted"),
    }
}

/// A growing mass that starts at zero and alone carries its coordinate leaves `M` singular at
/// the initial state, which the compiler reports.
#[test]
fn an_empty_mass_alone_on_its_coordinate_is_a_singular_mass_matrix() {
    let compilation = common::compile_source(
        "empty.emtm",
        "model Empty {
            state fill: kg = 0 kg;
            der(fill) = 0.2 kg/s;
            body bucket { mass = fill; }
            joint z: prismatic(world -> bucket) { axis = [0, 0, 1]; init = 0 m; }
        }",
        None,
        None,
    );
    let codes: Vec<&str> = compilation
        .diags
        .items
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(
        codes,
        ["singular-mass-matrix"],
        "{}",
        compilation.rendered()
    );
}

/// Models whose masses are constant keep the short Jacobian layout.
#[test]
fn constant_masses_keep_the_jacobian_layout() {
    let system = system_with_form(
        "model Constant {
            state m: kg = 2 kg;
            der(m) = 1 kg/s;
            body cart { mass = 3 kg; }
            joint x: prismatic(world -> cart) { axis = [1, 0, 0]; init = 0 m; }
            drive push on x = m * 1 m/s^2;
        }",
        None,
    );
    let m = CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
        .expect("code generation");
    let dims = m.dims();
    assert!(!dims.mass_depends_on_states);
    assert_eq!(dims.n_mass_columns(), dims.n_coords);
}
