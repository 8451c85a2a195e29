//! JIT and reference interpreter agree bit for bit on every example and test model, at random
//! states, the exact Jacobian included.
//!
//! Both back ends implement the tape semantics with the same math functions, so any difference
//! is a code generation bug, not rounding.

use crate::common;

use common::{Rng, example, model, systems};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel, MAX_SOLVED_COORDS};
use emtm_compiler::pipeline::System;
use emtm_runtime::linalg::spectrum::spectrum;
use emtm_runtime::linalg::{cholesky_in_place, cholesky_solve_in_place};
use emtm_runtime::model::Model;

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fn check_model(file: &str) {
    check_source(file, &example(file));
}

fn check_source(file: &str, source: &str) {
    for (label, sys) in systems(file, source) {
        check_system(&label, &sys);
    }
}

fn check_system(file: &str, sys: &System) {
    let jit = model(sys, Backend::Jit);
    let interp = model(sys, Backend::Interpreter);
    let p = jit.default_prepared();
    let dims = jit.dims();
    let (mut y0_jit, mut y0_interp) = (vec![0.0; dims.n_y()], vec![0.0; dims.n_y()]);
    jit.initial_state(&p, &mut y0_jit);
    interp.initial_state(&p, &mut y0_interp);
    assert!(
        same_bits(&y0_jit, &y0_interp),
        "{file}: initial states differ"
    );
    let mut rng = Rng(0xd1ff_0000 ^ file.len() as u64);
    let (mut a, mut b) = (vec![0.0; dims.n_dynamics()], vec![0.0; dims.n_dynamics()]);
    let (mut oa, mut ob) = (vec![0.0; dims.n_outputs], vec![0.0; dims.n_outputs]);
    let (mut sa, mut sb) = (vec![0.0; dims.n_solved()], vec![0.0; dims.n_solved()]);
    assert_eq!(
        jit.has_solved_dynamics(),
        (1..=MAX_SOLVED_COORDS).contains(&dims.n_coords),
        "{file}: the solve is generated exactly for 1 to {MAX_SOLVED_COORDS} coordinates"
    );
    for _ in 0..2000 {
        let t = rng.uniform(0.0, 20.0);
        let y: Vec<f64> = y0_jit
            .iter()
            .map(|&v| v * rng.uniform(0.5, 1.5) + rng.uniform(-3.0, 3.0))
            .collect();
        jit.eval_dynamics(t, &y, &p, &mut a);
        interp.eval_dynamics(t, &y, &p, &mut b);
        assert!(
            same_bits(&a, &b),
            "{file}: dynamics differ at t = {t}, y = {y:?}:\n{a:?}\n{b:?}"
        );
        jit.eval_outputs(t, &y, &p, &mut oa);
        interp.eval_outputs(t, &y, &p, &mut ob);
        assert!(
            same_bits(&oa, &ob),
            "{file}: outputs differ at t = {t}, y = {y:?}"
        );
        if jit.has_solved_dynamics() {
            jit.eval_solved_dynamics(t, &y, &p, &mut sa);
            interp.eval_solved_dynamics(t, &y, &p, &mut sb);
            assert!(
                same_bits(&sa, &sb),
                "{file}: solved dynamics differ at t = {t}, y = {y:?}:\n{sa:?}\n{sb:?}"
            );
            check_solve_against_cholesky(file, &a, &sa, dims.n_coords, dims.n_states);
        }
        let (ea, eb) = (jit.energy(t, &y, &p), interp.energy(t, &y, &p));
        assert!(
            same_bits(&[ea.0, ea.1], &[eb.0, eb.1]),
            "{file}: energies differ"
        );
    }
    check_jacobian(file, sys, &y0_jit, &mut rng);
}

/// The Jacobian tape on both back ends, at random states around `y0`. Fewer states than the
/// other tapes: it is built separately, and its instructions are the same kinds.
fn check_jacobian(file: &str, sys: &System, y0: &[f64], rng: &mut Rng) {
    let options = BuildOptions { jacobian: true };
    let build = |backend| {
        CompiledModel::build_with(sys, backend, options).expect("code generation with Jacobian")
    };
    let (jit, interp) = (build(Backend::Jit), build(Backend::Interpreter));
    assert!(jit.has_jacobian() && interp.has_jacobian());
    let p = jit.default_prepared();
    assert!(
        same_bits(&p, &interp.default_prepared()),
        "{file}: prepared parameters differ"
    );
    let n = jit.dims().n_jacobian();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..300 {
        let t = rng.uniform(0.0, 20.0);
        let y: Vec<f64> = y0
            .iter()
            .map(|&v| v * rng.uniform(0.5, 1.5) + rng.uniform(-3.0, 3.0))
            .collect();
        jit.eval_jacobian(t, &y, &p, &mut a);
        interp.eval_jacobian(t, &y, &p, &mut b);
        assert!(
            same_bits(&a, &b),
            "{file}: Jacobians differ at t = {t}, y = {y:?}:\n{a:?}\n{b:?}"
        );
    }
}

/// The generated `L D Lᵀ` solve (`solved = [q̈, g, d, diag M]`) against the runtime's
/// Cholesky factorization of the same `[M, f, g]` (`dynamics`): a second algorithm, so they
/// agree to rounding amplified by the condition number of M. Skipped where M is not clearly
/// positive definite (the random states can be far from any pose the model is built for).
fn check_solve_against_cholesky(
    file: &str,
    dynamics: &[f64],
    solved: &[f64],
    n: usize,
    n_states: usize,
) {
    let mut factor = dynamics[..n * n].to_vec();
    let Some(analysis) = spectrum(&factor, n) else {
        return;
    };
    let condition = analysis.condition_number();
    if cholesky_in_place(&mut factor, n).is_err() || condition > 1e8 {
        return;
    }
    let mut qdd = dynamics[n * n..n * n + n].to_vec();
    cholesky_solve_in_place(&factor, n, &mut qdd);
    let scale = qdd.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (k, (generated, reference)) in solved[..n].iter().zip(&qdd).enumerate() {
        let tolerance = 1e-13 * condition.max(1.0) * scale;
        assert!(
            (generated - reference).abs() <= tolerance,
            "{file}: q̈[{k}] = {generated} from the generated solve, {reference} from Cholesky \
             (condition number {condition:e})"
        );
    }
    // g passes through unchanged; the pivots are positive exactly when Cholesky succeeds.
    assert!(same_bits(&solved[n..n + n_states], &dynamics[n * n + n..]));
    assert!(
        solved[n + n_states..2 * n + n_states]
            .iter()
            .all(|&d| d > 0.0)
    );
}

#[test]
fn every_example_agrees_between_jit_and_interpreter() {
    let dir = format!("{}/examples", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("examples directory")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".emtm"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 4,
        "expected the shipped examples, found {files:?}"
    );
    for f in &files {
        check_model(f);
    }
}

/// The self-contained test models (run expectations, reference derivations, masses that
/// depend on states) on both back ends.
#[test]
fn every_test_model_agrees_between_jit_and_interpreter() {
    let mut checked = 0;
    for dir in ["tests/run", "tests/reference", "tests/variable_mass"] {
        let path = format!("{}/{dir}", env!("CARGO_MANIFEST_DIR"));
        let mut files: Vec<_> = std::fs::read_dir(&path)
            .unwrap_or_else(|e| panic!("cannot list {path}: {e}"))
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|ext| ext == "emtm"))
            .collect();
        files.sort();
        for file in files {
            let source = std::fs::read_to_string(&file).expect("readable test model");
            check_source(&file.display().to_string(), &source);
            checked += 1;
        }
    }
    assert!(checked >= 10, "found only {checked} test models");
}
