//! Physical checks of derived and integrated mechanisms, each against an independent reference:
//! the exact pendulum period, energy conservation, a hand derivation of the double pendulum.

use crate::common;

use common::{Rng, config, example, model, simulate, system, system_with_form};
use emtm_compiler::compiled::Backend;
use emtm_compiler::symbolic::lagrange::Form;
use emtm_runtime::model::Model;
use emtm_runtime::solvers::OutputGrid;

/// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        let (an, bn) = ((a + b) / 2.0, (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn pendulum_period_at_170_degrees_matches_the_elliptic_integral() {
    let sys = system(&example("pendulum.emtm"));
    let m = model(&sys, Backend::Jit);
    let (g, l, theta0) = (9.81_f64, 1.0_f64, 170.0_f64.to_radians());
    let period = 4.0 * (l / g).sqrt() * elliptic_k((theta0 / 2.0).sin());
    let cfg = config(1e-12, 1e-14, OutputGrid::Times(vec![period]));
    let sol = simulate(&m, period, &cfg);
    let y = sol.last_y().expect("a sample at t = period");
    // Near the turning point θ ≈ θ0 + ½ θ'' δt², θ' ≈ θ'' δt with θ'' = −(g/l) sin θ0, so the
    // time by which the simulated period differs from the exact one is δt = θ'(T) / θ''.
    let accel = -(g / l) * theta0.sin();
    let dt = y[1] / accel;
    let relative = (dt / period).abs();
    eprintln!("pendulum at 170 deg: period {period} s, relative error {relative:e}");
    assert!(
        relative <= 1e-8,
        "period off by {relative:e} relative (T = {period} s)"
    );
    assert!(
        (y[0] - theta0).abs() <= 1e-7,
        "θ(T) = {} vs θ0 = {theta0}",
        y[0]
    );
}

/// Largest |E(t) − E(0)| over the run, relative to |T| + |V| at the start.
fn energy_drift(source: &str, t_end: f64) -> f64 {
    let sys = system(source);
    let m = model(&sys, Backend::Jit);
    let cfg = config(1e-10, 1e-12, OutputGrid::Interval(0.01));
    let sol = simulate(&m, t_end, &cfg);
    let p = m.default_prepared();
    let (t0, v0) = m.energy(0.0, sol.y(0).expect("first sample"), &p);
    let scale = t0.abs() + v0.abs();
    assert!(scale > 0.0);
    let mut worst = 0.0_f64;
    for k in 0..sol.n_samples() {
        let (t, v) = m.energy(sol.times[k], sol.y(k).expect("sample"), &p);
        worst = worst.max(((t + v) - (t0 + v0)).abs() / scale);
    }
    worst
}

#[test]
fn double_pendulum_conserves_energy_over_ten_seconds() {
    let drift = energy_drift(&example("double_pendulum.emtm"), 10.0);
    eprintln!("double pendulum: relative energy drift {drift:e}");
    assert!(drift <= 1e-8, "relative energy drift {drift:e}");
}

/// The loader crane with its cylinders replaced by linear springs and no drive or damping: a
/// conservative system with gravity, three coupled links and full inertia tensors.
fn conservative_crane() -> String {
    let crane = example("crane.emtm");
    let start = crane.find("    // Stroke targets").expect("crane layout");
    let end = crane.find("    output reach").expect("crane layout");
    let springs = "    spring lift_cyl(column.lift_base -> boom.lift_end) { stiffness = 4e5 N/m; free_length = 1.0 m; }\n    spring fold_cyl(boom.fold_base -> jib.fold_end) { stiffness = 1.5e5 N/m; free_length = 1.2 m; }\n    drive spin on slew = 0 N*m;\n";
    let mut s = String::new();
    s.push_str(&crane[..start]);
    s.push_str(springs);
    s.push_str(&crane[end..]);
    s.replace("output lift_force: kN = p_lift * area_lift;", "")
        .replace("output lift_length: m = length(lift_cyl);", "")
        .replace("init = 0 deg;", "init = 0 deg; rate = 0.8 rad/s;")
}

#[test]
fn crane_with_conservative_forces_conserves_energy_over_ten_seconds() {
    let drift = energy_drift(&conservative_crane(), 10.0);
    eprintln!("conservative crane: relative energy drift {drift:e}");
    assert!(drift <= 1e-8, "relative energy drift {drift:e}");
}

/// M and f of two uniform rods (relative second angle), derived by hand:
/// M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2), M12 = I2 + m2 (c2² + l1 c2 cos q2),
/// M22 = I2 + m2 c2²; f1 = m2 l1 c2 sin q2 (2 q1' q2' + q2'²) − (m1 c1 + m2 l1) g sin q1
/// − m2 c2 g sin(q1 + q2); f2 = −m2 l1 c2 sin q2 q1'² − m2 c2 g sin(q1 + q2).
#[test]
fn double_pendulum_equations_match_the_hand_derivation() {
    for form in [Form::Christoffel, Form::Momentum] {
        let sys = system_with_form(&example("double_pendulum.emtm"), Some(form));
        let m = model(&sys, Backend::Jit);
        let (m1, m2, l1, l2, g) = (2.0, 1.0, 1.0, 0.7, 9.81);
        let (c1, c2) = (l1 / 2.0, l2 / 2.0);
        let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
        let p = m.default_prepared();
        let mut rng = Rng(0x5eed_0001);
        let mut out = vec![0.0; m.dims().n_dynamics()];
        for _ in 0..200 {
            let y: Vec<f64> = (0..4)
                .map(|k| {
                    if k < 2 {
                        rng.uniform(-3.2, 3.2)
                    } else {
                        rng.uniform(-5.0, 5.0)
                    }
                })
                .collect();
            let (q1, q2, u1, u2) = (y[0], y[1], y[2], y[3]);
            m.eval_dynamics(0.0, &y, &p, &mut out);
            let expected_m = [
                i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos()),
                i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos()),
                i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos()),
                i2 + m2 * c2 * c2,
            ];
            let expected_f = [
                m2 * l1 * c2 * q2.sin() * (2.0 * u1 * u2 + u2 * u2)
                    - (m1 * c1 + m2 * l1) * g * q1.sin()
                    - m2 * c2 * g * (q1 + q2).sin(),
                -m2 * l1 * c2 * q2.sin() * u1 * u1 - m2 * c2 * g * (q1 + q2).sin(),
            ];
            for k in 0..4 {
                assert!(
                    (out[k] - expected_m[k]).abs() <= 1e-12 * (1.0 + expected_m[k].abs()),
                    "M[{k}] = {} vs {}",
                    out[k],
                    expected_m[k]
                );
            }
            for k in 0..2 {
                assert!(
                    (out[4 + k] - expected_f[k]).abs() <= 1e-11 * (1.0 + expected_f[k].abs()),
                    "f[{k}] = {} vs {}",
                    out[4 + k],
                    expected_f[k]
                );
            }
        }
    }
}

/// The crane's M is positive definite at random states (Cholesky succeeds; it is symmetric by
/// construction), and ½ q̇ᵀ M q̇ — the Hessian assembly `Σ m J_vᵀ J_v + J_ωᵀ I J_ω` — equals
/// the kinetic energy summed from the bodies' velocities, `Σ ½ m v·v + ½ ωᵀ I ω`. The
/// kinematics themselves are checked against independent derivations in `reference.rs` and
/// `hand_crane.rs`.
#[test]
fn crane_mass_matrix_is_positive_definite_and_matches_the_kinetic_energy() {
    let sys = system(&example("crane.emtm"));
    let m = model(&sys, Backend::Jit);
    let p = m.default_prepared();
    let dims = m.dims();
    let n = dims.n_coords;
    let mut rng = Rng(0x5eed_0002);
    let mut out = vec![0.0; dims.n_dynamics()];
    for _ in 0..500 {
        let mut y: Vec<f64> = (0..dims.n_y()).map(|_| rng.uniform(-3.0, 3.0)).collect();
        y[2 * n] = 1e7;
        y[2 * n + 1] = 5e6;
        m.eval_dynamics(0.0, &y, &p, &mut out);
        let mass = nalgebra::DMatrix::from_row_slice(n, n, &out[..n * n]);
        assert!(
            mass.clone().cholesky().is_some(),
            "M not positive definite at {y:?}"
        );
        let qd = nalgebra::DVector::from_column_slice(&y[n..2 * n]);
        let t_from_m = 0.5 * (qd.transpose() * &mass * &qd)[(0, 0)];
        let (t_energy, _) = m.energy(0.0, &y, &p);
        assert!(
            (t_from_m - t_energy).abs() <= 1e-10 * t_energy.abs().max(1.0),
            "T = {t_energy} vs ½q̇ᵀMq̇ = {t_from_m}"
        );
    }
}

#[test]
fn arenstorf_orbit_returns_to_its_start_after_one_period() {
    let sys = system(&example("arenstorf.emtm"));
    let m = model(&sys, Backend::Jit);
    let period = 17.065_216_560_157_96_f64;
    let cfg = config(1e-12, 1e-14, OutputGrid::Times(vec![period]));
    let sol = simulate(&m, period, &cfg);
    let y = sol.last_y().expect("a sample at the period");
    let start = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
    for k in 0..4 {
        assert!(
            (y[k] - start[k]).abs() <= 1e-6,
            "component {k}: {} vs {}",
            y[k],
            start[k]
        );
    }
}

/// Every example's compiled M, at random states: symmetric bit for bit (M_ij and M_ji are one
/// expression), positive definite (Cholesky succeeds, every eigenvalue positive), and the
/// quadratic form of the kinetic energy (T = ½ q̇ᵀ M q̇, T computed independently from the
/// body velocities).
mod mass_matrix_properties {
    use std::sync::OnceLock;

    use emtm_compiler::compiled::{Backend, CompiledModel};
    use emtm_runtime::linalg::spectrum::spectrum;
    use emtm_runtime::model::{Model, Prepared};
    use proptest::prelude::*;

    use super::common::{example, model, system};

    const MECHANICAL_EXAMPLES: [&str; 3] = ["pendulum.emtm", "double_pendulum.emtm", "crane.emtm"];

    fn models() -> &'static [(CompiledModel, Prepared)] {
        static MODELS: OnceLock<Vec<(CompiledModel, Prepared)>> = OnceLock::new();
        MODELS.get_or_init(|| {
            MECHANICAL_EXAMPLES
                .iter()
                .map(|file| {
                    let compiled = model(&system(&example(file)), Backend::Jit);
                    let p = compiled.default_prepared();
                    (compiled, p)
                })
                .collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(
            std::env::var("EMTM_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(300)
        ))]

        #[test]
        fn symmetric_positive_definite_and_consistent_with_t(
            which in 0..MECHANICAL_EXAMPLES.len(),
            values in proptest::collection::vec(-4.0_f64..4.0, 16),
            pressures in proptest::collection::vec(-2e7_f64..2e7, 2),
        ) {
            let (m, p) = &models()[which];
            let dims = m.dims();
            let n = dims.n_coords;
            let mut y: Vec<f64> = values[..2 * n].to_vec();
            y.extend(&pressures[..dims.n_states]);
            let mut out = vec![0.0; dims.n_dynamics()];
            m.eval_dynamics(0.0, &y, p, &mut out);
            let mass = &out[..n * n];
            for i in 0..n {
                for j in 0..i {
                    prop_assert_eq!(mass[i * n + j].to_bits(), mass[j * n + i].to_bits());
                }
            }
            let analysis = spectrum(mass, n).expect("finite M");
            prop_assert!(
                analysis.eigenvalues[0] > 0.0,
                "{}: eigenvalues {:?} at {:?}", MECHANICAL_EXAMPLES[which], analysis.eigenvalues, y
            );
            prop_assert!(nalgebra::DMatrix::from_row_slice(n, n, mass).cholesky().is_some());
            let qd = &y[n..2 * n];
            let quadratic: f64 = (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| qd[i] * mass[i * n + j] * qd[j])
                .sum();
            let (kinetic, _) = m.energy(0.0, &y, p);
            prop_assert!(
                (0.5 * quadratic - kinetic).abs() <= 1e-10 * kinetic.abs().max(1.0),
                "T = {} vs ½q̇ᵀMq̇ = {}", kinetic, 0.5 * quadratic
            );
        }
    }
}
