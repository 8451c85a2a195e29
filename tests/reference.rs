//! Derived equations of non-planar chains against an independent derivation.
//!
//! The expected values come from `tests/reference/lagrange_reference.py`, which writes the same
//! models with explicit rotation matrices, angular velocity from Rᵀ dR/dt and T from the
//! velocities, and differentiates the Lagrangian with SymPy — no code shared with emtm. They are
//! printed to 17 digits there and compared here to 1e-12 relative to each group's magnitude.

#![expect(
    clippy::excessive_precision,
    reason = "the reference values are quoted with every digit the derivation printed"
)]

use crate::common;

use common::{model, system_with_form};
use emtm_compiler::compiled::Backend;
use emtm_compiler::symbolic::lagrange::Form;
use emtm_runtime::model::Model;

struct Reference {
    file: &'static str,
    y: &'static [f64],
    mass: &'static [f64],
    forcing: &'static [f64],
    kinetic: f64,
    potential: f64,
}

const SPATIAL_ARM: Reference = Reference {
    file: "spatial_arm.emtm",
    y: &[0.4, 0.7, 1.3, -0.8],
    mass: &[
        0.956_752_069_862_175_65,
        -0.278_604_191_773_069_05,
        -0.278_604_191_773_069_05,
        0.340_000_000_000_000_08,
    ],
    forcing: &[-0.127_350_563_596_943_41, -2.666_207_177_351_451_7],
    kinetic: 1.207_003_858_477_530_2,
    potential: 4.660_508_127_353_041_1,
};

const SLIDER_ARM: Reference = Reference {
    file: "slider_arm.emtm",
    y: &[0.4, 0.1, -0.6, 1.3, -0.8, 0.5],
    mass: &[
        2.198_082_085_615_165_9,
        -0.530_134_245_963_871_49,
        0.431_541_042_807_582_82,
        -0.530_134_245_963_871_49,
        2.5,
        -0.330_134_245_963_871_36,
        0.431_541_042_807_582_82,
        -0.330_134_245_963_871_36,
        0.230_000_000_000_000_04,
    ],
    forcing: &[
        -78.436_812_435_451_898,
        7.197_234_767_005_652_7,
        -39.012_347_777_757_846,
    ],
    kinetic: 3.650_024_354_357_719_3,
    potential: 48.244_342_203_584_203,
};

const ORIENTED_ARM: Reference = Reference {
    file: "oriented_arm.emtm",
    y: &[0.3, -0.5, 0.9, 1.4],
    mass: &[
        1.253_432_053_017_515_6,
        0.383_820_397_515_577_65,
        0.383_820_397_515_577_65,
        0.178_711_043_159_790_60,
    ],
    forcing: &[-0.142_143_231_231_884_14, 1.485_696_592_678_888_9],
    kinetic: 1.166_390_504_638_316_4,
    potential: 12.810_940_347_833_589,
};

fn close(got: &[f64], expected: &[f64], what: &str, file: &str) {
    let scale = expected.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= 1e-12 * scale,
            "{file}: {what}[{k}] = {g}, reference {e}"
        );
    }
}

fn check(reference: &Reference) {
    let path = format!(
        "{}/tests/reference/{}",
        env!("CARGO_MANIFEST_DIR"),
        reference.file
    );
    let source = std::fs::read_to_string(&path).expect("reference model");
    // Both forms of the velocity terms, on both back ends.
    for (form, backend) in [
        (Form::Christoffel, Backend::Jit),
        (Form::Momentum, Backend::Jit),
        (Form::Christoffel, Backend::Interpreter),
        (Form::Momentum, Backend::Interpreter),
    ] {
        let m = model(&system_with_form(&source, Some(form)), backend);
        let p = m.default_prepared();
        let n = m.dims().n_coords;
        let mut out = vec![0.0; m.dims().n_dynamics()];
        m.eval_dynamics(0.0, reference.y, &p, &mut out);
        close(&out[..n * n], reference.mass, "M", reference.file);
        close(
            &out[n * n..n * n + n],
            reference.forcing,
            "f",
            reference.file,
        );
        let (kinetic, potential) = m.energy(0.0, reference.y, &p);
        close(
            &[kinetic, potential],
            &[reference.kinetic, reference.potential],
            "[T, V]",
            reference.file,
        );
    }
}

#[test]
fn a_spatial_two_link_arm_matches_the_sympy_derivation() {
    check(&SPATIAL_ARM);
}

#[test]
fn joints_with_fixed_orientations_match_the_sympy_derivation() {
    check(&ORIENTED_ARM);
}

#[test]
fn a_revolute_prismatic_revolute_chain_with_force_elements_matches_the_sympy_derivation() {
    check(&SLIDER_ARM);
}

/// A spatial chain of `n` links with full inertia tensors and axes cycling through y, x, z.
fn spatial_chain(n: usize) -> String {
    let axes = ["[0, 1, 0]", "[1, 0, 0]", "[0, 0, 1]"];
    let mut s = String::from("model Chain {\n    gravity = [0, 0, -9.81] m/s^2;\n");
    for i in 0..n {
        s.push_str(&format!(
            "    body b{i} {{ mass = {} kg; com = [0.1 m, 0.02 m, -0.5 m]; inertia = [[0.1, 0.01, 0], [0.01, 0.12, 0.005], [0, 0.005, 0.05]] kg*m^2; }}\n",
            1.0 + 0.1 * i as f64
        ));
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let origin = if i == 0 {
            "[0, 0, 0] m"
        } else {
            "[0.05, 0, -1] m"
        };
        s.push_str(&format!(
            "    joint q{i}: revolute({parent} -> b{i}) {{ axis = {}; origin = {origin}; init = {} deg; }}\n",
            axes[i % 3],
            10 + i
        ));
    }
    s.push_str("}\n");
    s
}

/// The two forms of the velocity terms are different expressions of the same Lagrange
/// equations: on a 7-link spatial chain they agree at random states.
#[test]
fn christoffel_and_momentum_forms_agree_on_a_seven_link_chain() {
    let source = spatial_chain(7);
    let christoffel = model(
        &system_with_form(&source, Some(Form::Christoffel)),
        Backend::Jit,
    );
    let momentum = model(
        &system_with_form(&source, Some(Form::Momentum)),
        Backend::Jit,
    );
    let p = christoffel.default_prepared();
    let n_dyn = christoffel.dims().n_dynamics();
    let (mut a, mut b) = (vec![0.0; n_dyn], vec![0.0; n_dyn]);
    let mut rng = common::Rng(0x7c4a_1000);
    for _ in 0..100 {
        let y: Vec<f64> = (0..14)
            .map(|k| {
                if k < 7 {
                    rng.uniform(-3.0, 3.0)
                } else {
                    rng.uniform(-2.0, 2.0)
                }
            })
            .collect();
        christoffel.eval_dynamics(0.0, &y, &p, &mut a);
        momentum.eval_dynamics(0.0, &y, &p, &mut b);
        let scale = a.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for k in 0..n_dyn {
            assert!(
                (a[k] - b[k]).abs() <= 1e-11 * scale,
                "entry {k}: {} vs {} at {y:?}",
                a[k],
                b[k]
            );
        }
    }
}

/// The compiler keeps the smaller form: Christoffel for the 3-link crane, momentum for a
/// 9-link chain (where it is about half the size).
#[test]
fn the_automatic_form_is_the_smaller_one() {
    let crane = std::fs::read_to_string(format!(
        "{}/examples/crane.emtm",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("crane");
    for source in [crane, spatial_chain(5)] {
        let auto = system_with_form(&source, None).nodes.simplified;
        let christoffel = system_with_form(&source, Some(Form::Christoffel))
            .nodes
            .simplified;
        let momentum = system_with_form(&source, Some(Form::Momentum))
            .nodes
            .simplified;
        assert_eq!(auto, christoffel.min(momentum));
    }
    let chain = spatial_chain(9);
    let auto = system_with_form(&chain, None).nodes.simplified;
    let momentum = system_with_form(&chain, Some(Form::Momentum))
        .nodes
        .simplified;
    assert_eq!(auto, momentum);
}

/// A joint axis given through a parameter takes the general frame update (no axis run, the
/// axis normalised symbolically); it must give the same equations as the constant axis.
#[test]
fn a_parameter_dependent_axis_gives_the_same_equations_as_a_constant_one() {
    let path = format!(
        "{}/tests/reference/{}",
        env!("CARGO_MANIFEST_DIR"),
        SLIDER_ARM.file
    );
    let constant = std::fs::read_to_string(&path).expect("reference model");
    let with_param = constant
        .replace(
            "model SliderArm {",
            "model SliderArm {\n    param axis_scale = 3;",
        )
        .replace(
            "joint q3: revolute(b2 -> b3) { axis = [0, 1, 0];",
            "joint q3: revolute(b2 -> b3) { axis = [0, axis_scale, 0];",
        );
    assert_ne!(constant, with_param, "the axis was not replaced");
    let a = model(&system_with_form(&constant, None), Backend::Jit);
    let b = model(&system_with_form(&with_param, None), Backend::Jit);
    let (pa, pb) = (a.default_prepared(), b.default_prepared());
    let n_dyn = a.dims().n_dynamics();
    let (mut out_a, mut out_b) = (vec![0.0; n_dyn], vec![0.0; n_dyn]);
    a.eval_dynamics(0.0, SLIDER_ARM.y, &pa, &mut out_a);
    b.eval_dynamics(0.0, SLIDER_ARM.y, &pb, &mut out_b);
    close(
        &out_b,
        &out_a,
        "[M, f]",
        "slider_arm.emtm with axis [0, axis_scale, 0]",
    );
}
