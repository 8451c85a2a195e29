//! Any text through the whole pipeline to a model, evaluated at its initial state: every
//! function the runtime calls, the interpreter's and (when the model is small) the JIT's, which
//! must agree bit for bit (NaN is a value like any other: both give it or neither). The
//! right-hand side is also taken as the solvers take it, through the runtime's mechanical
//! system (its own Cholesky solve of M, errors for singular M).

#![no_main]

use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_fuzz::{compile, model_names, source_text};
use emtm_runtime::model::Model;
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use libfuzzer_sys::fuzz_target;

/// Smaller than the other targets' limit: each input is derived, simplified and compiled twice.
const MAX_BYTES: usize = 16 * 1024;

/// Derived nodes (after simplification) up to which the Jacobian is derived and the JIT runs;
/// past it one execution would cost seconds under instrumentation.
const SMALL_MODEL_NODES: usize = 4_000;

/// Every value the runtime reads from a model at `(t, y0)`, in one list.
fn evaluate(model: &CompiledModel) -> Vec<f64> {
    let dims = model.dims();
    let p = model.prepare(&model.default_inputs());
    let mut values = Vec::new();
    let mut y0 = vec![0.0; dims.n_y()];
    model.initial_state(&p, &mut y0);
    values.extend_from_slice(&y0);
    let mut take = |n: usize, f: &dyn Fn(&mut [f64])| {
        let mut out = vec![0.0; n];
        f(&mut out);
        values.extend_from_slice(&out);
    };
    take(dims.n_dynamics(), &|out| {
        model.eval_dynamics(0.0, &y0, &p, out)
    });
    if model.has_solved_dynamics() {
        take(dims.n_solved(), &|out| {
            model.eval_solved_dynamics(0.0, &y0, &p, out)
        });
    }
    if model.has_jacobian() {
        take(dims.n_jacobian(), &|out| {
            model.eval_jacobian(0.0, &y0, &p, out)
        });
    }
    take(dims.n_outputs, &|out| model.eval_outputs(0.0, &y0, &p, out));
    take(model.n_roots(), &|out| model.eval_roots(0.0, &y0, &p, out));
    take(model.positive_quantities().len(), &|out| {
        model.eval_positive_quantities(&p, out)
    });
    take(model.n_monitors(), &|out| {
        model.eval_monitors(0.0, &y0, &p, out)
    });
    take(model.n_event_values(), &|out| {
        model.eval_event_values(0.0, &y0, &p, out)
    });
    let (kinetic, potential) = model.energy(0.0, &y0, &p);
    values.extend_from_slice(&[kinetic, potential]);
    values
}

/// The first-order right-hand side (and its Jacobian) as a solver sees it; errors are results.
fn solver_view(model: &CompiledModel) {
    let Ok(mut system) = MechanicalSystem::new(model, &model.default_inputs()) else {
        return;
    };
    let y0 = system.initial_state();
    let mut dy = vec![0.0; y0.len()];
    if system.rhs(0.0, &y0, &mut dy).is_ok() && system.has_jacobian() {
        let mut jacobian = vec![0.0; y0.len() * y0.len()];
        let _ = system.jacobian(0.0, &y0, &mut jacobian);
    }
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_BYTES {
        return;
    }
    let source = source_text(data);
    // A file of several models compiles its first, as `--model FIRST` would.
    let model = match model_names(&source).as_slice() {
        [_, _, ..] => model_names(&source).into_iter().next(),
        _ => None,
    };
    let compilation = compile(&source, model);
    let _text = compilation.render();
    let Some(system) = compilation.system else {
        return;
    };
    let small = system.nodes.simplified <= SMALL_MODEL_NODES;
    let options = BuildOptions { jacobian: small };
    let Ok(interpreted) = CompiledModel::build_with(&system, Backend::Interpreter, options) else {
        return;
    };
    let reference = evaluate(&interpreted);
    solver_view(&interpreted);
    if !small {
        return;
    }
    let jit = CompiledModel::build_with(&system, Backend::Jit, options)
        .expect("the JIT builds what the interpreter builds");
    let compiled = evaluate(&jit);
    assert!(
        same_bits(&reference, &compiled),
        "the JIT and the interpreter disagree:\n{reference:?}\n{compiled:?}"
    );
});
