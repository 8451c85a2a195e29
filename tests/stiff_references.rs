//! The stiff test problems written as emtm models (`tests/stiff/*.emtm`), compiled with their
//! symbolic Jacobian and integrated by Radau5 at each file's tolerances (rtol 1e-8), against
//! the reference solutions of the IVP test set (Mazzia and Magherini, University of Bari:
//! problems ROBER, HIRES and VDPOL, computed by RADAU5 at 1.1e-18), to 6 significant digits.

use crate::common;

use common::{compile_source, config};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_runtime::model::Model;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{OutputGrid, Radau5};

fn check(file: &str, reference: &[f64]) {
    let path = format!("{}/tests/stiff/{file}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).expect("stiff model");
    let compilation = compile_source(file, &source, None, None);
    let rendered = compilation.rendered();
    let system = compilation.system.unwrap_or_else(|| panic!("{rendered}"));
    let model = CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian: true })
        .expect("code generation");
    assert!(model.has_jacobian());
    let t_end = system.simulation.t_end.expect("t_end");
    let rtol = system.simulation.rtol.expect("rtol");
    let atol = system.simulation.atol.expect("atol");
    assert_eq!(rtol, 1e-8, "{file}: the check is stated at rtol 1e-8");
    let cfg = config(rtol, atol, OutputGrid::Times(vec![t_end]));
    let solution = RunPlan::new(&model, t_end, cfg).simulate(&mut Radau5::new());
    assert!(solution.failure.is_none(), "{file}: {:?}", solution.failure);
    let y = solution.last_y().expect("end state");
    let worst = y
        .iter()
        .zip(reference)
        .map(|(got, want)| ((got - want) / want).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{file}: worst relative error {worst:.2e}, {} steps, {} Jacobians, {} LU",
        solution.stats.n_accepted_steps,
        solution.stats.n_jacobian_evals,
        solution.stats.n_lu_decompositions
    );
    // Six significant digits on every component.
    assert!(worst <= 5e-7, "{file}: {y:?} vs {reference:?} ({worst:e})");
    assert!(solution.stats.n_jacobian_evals > 0);
}

#[test]
fn robertson_to_1e11_matches_the_test_set() {
    check(
        "robertson.emtm",
        &[
            0.2083340149701255e-07,
            0.8333360770334713e-13,
            0.999999979166505,
        ],
    );
}

#[test]
fn hires_matches_the_test_set() {
    check(
        "hires.emtm",
        &[
            0.7371312573325668e-3,
            0.1442485726316185e-3,
            0.5888729740967575e-4,
            0.1175651343283149e-2,
            0.2386356198831331e-2,
            0.6238968252742796e-2,
            0.2849998395185769e-2,
            0.2850001604814231e-2,
        ],
    );
}

#[test]
fn van_der_pol_with_eps_1e_6_matches_the_test_set() {
    check(
        "van_der_pol.emtm",
        &[1.706167732170483, -0.8928097010247975],
    );
}
