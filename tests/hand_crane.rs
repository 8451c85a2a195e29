//! The compiled loader crane (`examples/crane.emtm`, symbolic Lagrange derivation, JIT) against
//! [`HandCrane`] (geometric Jacobians and recursive Newton–Euler, written by hand): two
//! independent derivations of the same equations must agree to rounding.
//!
//! The hand model is itself checked against the laws it must obey without reference to the
//! compiler: `q̇ᵀ c = ½ q̇ᵀ Ṁ q̇` (the Coriolis terms do no work) and `g = ∂Π/∂q`.

use crate::common;
#[path = "hand_crane/mod.rs"]
mod model;

use common::{Rng, example, model, system};
use emtm_compiler::compiled::Backend;
use emtm_runtime::model::Model;
use model::{HandCrane, N_COORDS, N_DYNAMICS, N_Y, NOMINAL_PARAMS, PARAM_NAMES};

/// Both derivations evaluate a few hundred roundings deep; agreement to this fraction of the
/// size of each entry's terms leaves room for that and nothing else.
const RELATIVE_TOLERANCE: f64 = 1e-12;

const N_RANDOM_STATES: usize = 1000;

/// A state anywhere in joint space (the cylinders never reach zero length), rates up to
/// 1.5 rad/s, pressures up to 20 MPa, and times on both sides of the slew motor's cut-off.
fn random_state(rng: &mut Rng) -> (f64, [f64; N_Y]) {
    let pi = std::f64::consts::PI;
    let mut y = [0.0; N_Y];
    for coord in y.iter_mut().take(N_COORDS) {
        *coord = rng.uniform(-pi, pi);
    }
    for rate in y.iter_mut().skip(N_COORDS).take(N_COORDS) {
        *rate = rng.uniform(-1.5, 1.5);
    }
    y[6] = rng.uniform(0.0, 20e6);
    y[7] = rng.uniform(0.0, 20e6);
    (rng.uniform(0.0, 4.0), y)
}

/// Sum of the magnitudes of the terms of `der(p_lift)` (`which` 0) or `der(p_fold)` (1):
/// `(hold + gain (target − length) − pressure) / τ` cancels, so its own size is no scale.
fn state_rate_scale(which: usize, y: &[f64; N_Y], p: &[f64]) -> f64 {
    let param = |name: &str| {
        p[PARAM_NAMES
            .iter()
            .position(|n| *n == name)
            .expect("a crane parameter")]
    };
    let (hold, gain, stroke, start) = match which {
        0 => (
            param("p_lift_hold"),
            param("gain_lift"),
            param("lift_stroke"),
            1.1277,
        ),
        _ => (
            param("p_fold_hold"),
            param("gain_fold"),
            param("fold_stroke"),
            0.7518,
        ),
    };
    let length = HandCrane.cylinder_lengths(y)[which];
    (hold + gain * (start + stroke + length) + y[6 + which].abs()) / param("tau_valve")
}

#[test]
fn hand_crane_takes_the_compiled_parameters_in_order() {
    let compiled = model(&system(&example("crane.emtm")), Backend::Jit);
    assert_eq!(compiled.param_names, PARAM_NAMES);
    assert_eq!(compiled.dims(), HandCrane.dims());
    assert_eq!(compiled.y_names(), HandCrane.y_names());
    assert_eq!(compiled.output_names(), HandCrane.output_names());
    // The hand-typed SI values of the example's parameters, against the compiler's unit
    // conversions (rounding of the unit scales only).
    let defaults = compiled.default_inputs();
    for ((name, compiled), hand) in PARAM_NAMES
        .iter()
        .zip(defaults.params())
        .zip(NOMINAL_PARAMS)
    {
        assert!(
            (compiled - hand).abs() <= 1e-12 * hand.abs(),
            "{name}: compiled {compiled}, hand {hand}"
        );
    }
}

#[test]
fn jit_crane_matches_the_hand_derivation_at_random_states() {
    let compiled = model(&system(&example("crane.emtm")), Backend::Jit);
    let p = compiled.default_prepared();
    let hand = HandCrane;
    let mut rng = Rng(0x0005_eedc_4a1e);
    let (mut jit_out, mut hand_out) = ([0.0; N_DYNAMICS], [0.0; N_DYNAMICS]);
    let mut worst = [0.0_f64; 3]; // M, f, g
    for _ in 0..N_RANDOM_STATES {
        let (t, y) = random_state(&mut rng);
        compiled.eval_dynamics(t, &y, &p, &mut jit_out);
        hand.eval_dynamics(t, &y, &p, &mut hand_out);
        let parts = hand.forcing_parts(t, &y, &p);
        for idx in 0..N_DYNAMICS {
            let (group, scale) = if idx < N_COORDS * N_COORDS {
                let (row, col) = (idx / N_COORDS, idx % N_COORDS);
                let diag = |k: usize| hand_out[k * N_COORDS + k];
                (0, (diag(row) * diag(col)).sqrt())
            } else if idx < N_COORDS * N_COORDS + N_COORDS {
                let k = idx - N_COORDS * N_COORDS;
                (1, parts.applied[k].abs() + parts.inverse_dynamics[k].abs())
            } else {
                (
                    2,
                    state_rate_scale(idx - N_COORDS * N_COORDS - N_COORDS, &y, &p),
                )
            };
            let error = (jit_out[idx] - hand_out[idx]).abs() / scale.max(f64::MIN_POSITIVE);
            worst[group] = worst[group].max(error);
            assert!(
                error <= RELATIVE_TOLERANCE,
                "entry {idx} at t = {t}, y = {y:?}: jit {} vs hand {} (relative {error:e})",
                jit_out[idx],
                hand_out[idx]
            );
        }
    }
    println!(
        "worst relative difference over {N_RANDOM_STATES} states: M {:e}, f {:e}, g {:e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn jit_crane_matches_the_hand_energies_outputs_and_initial_state() {
    let compiled = model(&system(&example("crane.emtm")), Backend::Jit);
    let p = compiled.default_prepared();
    let hand = HandCrane;
    let (mut jit_y0, mut hand_y0) = ([0.0; N_Y], [0.0; N_Y]);
    compiled.initial_state(&p, &mut jit_y0);
    hand.initial_state(&p, &mut hand_y0);
    for (a, b) in jit_y0.iter().zip(&hand_y0) {
        assert!(
            (a - b).abs() <= 1e-15 * b.abs().max(1.0),
            "y0 {jit_y0:?} vs {hand_y0:?}"
        );
    }
    let mut rng = Rng(0x00e4_e19c);
    let (mut jit_outputs, mut hand_outputs) = ([0.0; 5], [0.0; 5]);
    for _ in 0..200 {
        let (t, y) = random_state(&mut rng);
        let (jit_kinetic, jit_potential) = compiled.energy(t, &y, &p);
        let (hand_kinetic, hand_potential) = hand.energy(&y, &p);
        assert!((jit_kinetic - hand_kinetic).abs() <= RELATIVE_TOLERANCE * hand_kinetic);
        assert!(
            (jit_potential - hand_potential).abs() <= RELATIVE_TOLERANCE * hand_potential.abs(),
            "potential {jit_potential} vs {hand_potential}"
        );
        compiled.eval_outputs(t, &y, &p, &mut jit_outputs);
        hand.eval_outputs(t, &y, &p, &mut hand_outputs);
        for (a, b) in jit_outputs.iter().zip(&hand_outputs) {
            assert!(
                (a - b).abs() <= RELATIVE_TOLERANCE * b.abs().max(1.0),
                "outputs {jit_outputs:?} vs {hand_outputs:?}"
            );
        }
    }
}

/// Central difference of `value` along `direction` in the coordinates, step `h`.
fn directional_derivative(
    value: impl Fn(&[f64; N_Y]) -> f64,
    y: &[f64; N_Y],
    direction: &[f64],
    h: f64,
) -> f64 {
    let shifted = |sign: f64| {
        let mut moved = *y;
        for (k, d) in direction.iter().enumerate() {
            moved[k] += sign * h * d;
        }
        value(&moved)
    };
    (shifted(1.0) - shifted(-1.0)) / (2.0 * h)
}

#[test]
fn hand_inverse_dynamics_is_coriolis_plus_gravity_of_its_own_mass_matrix_and_potential() {
    let p = common::model(&system(&example("crane.emtm")), Backend::Jit).default_prepared();
    let hand = HandCrane;
    let mut rng = Rng(0x000d_dba1);
    // Central differences with h = 1e-5 are accurate to about h² · |third derivative| plus
    // rounding ε |value| / h, both near 1e-10 relative here.
    let (h, tolerance) = (1e-5, 1e-8);
    for _ in 0..200 {
        let (t, y) = random_state(&mut rng);
        let rates = [y[3], y[4], y[5]];
        let mut at_rest = y;
        at_rest[3..6].fill(0.0);
        let gravity = hand.forcing_parts(t, &at_rest, &p).inverse_dynamics;
        let moving = hand.forcing_parts(t, &y, &p).inverse_dynamics;

        // g = ∂Π/∂q, one coordinate at a time.
        for k in 0..N_COORDS {
            let mut unit = [0.0; N_COORDS];
            unit[k] = 1.0;
            let dpi = directional_derivative(|y| hand.energy(y, &p).1, &y, &unit, h);
            let scale = hand.energy(&y, &p).1.abs();
            assert!(
                (gravity[k] - dpi).abs() <= tolerance * scale,
                "∂Π/∂q{k}: {} vs finite difference {dpi}",
                gravity[k]
            );
        }

        // q̇ᵀ c = ½ q̇ᵀ Ṁ q̇, with Ṁ = dM/dq · q̇ by a difference along q̇.
        let coriolis_power: f64 = (0..N_COORDS)
            .map(|k| rates[k] * (moving[k] - gravity[k]))
            .sum();
        let quadratic = |y: &[f64; N_Y]| {
            let m = hand.mass_matrix(y, &p);
            (0..N_COORDS)
                .flat_map(|i| (0..N_COORDS).map(move |j| (i, j)))
                .map(|(i, j)| rates[i] * m[i][j] * rates[j])
                .sum::<f64>()
        };
        let half_m_dot = 0.5 * directional_derivative(quadratic, &y, &rates, h);
        let scale = quadratic(&y) * rates.iter().map(|r| r.abs()).sum::<f64>();
        assert!(
            (coriolis_power - half_m_dot).abs() <= tolerance * scale,
            "q̇ᵀc = {coriolis_power} vs ½ q̇ᵀṀq̇ = {half_m_dot}"
        );
    }
}
