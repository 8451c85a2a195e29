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

mod common;

use common::{model, system};
use emtm_compiler::compiled::Backend;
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
    for backend in [Backend::Jit, Backend::Interpreter] {
        let m = model(&system(&source), backend);
        let p = m.default_params();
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
fn a_revolute_prismatic_revolute_chain_with_force_elements_matches_the_sympy_derivation() {
    check(&SLIDER_ARM);
}
