//! Large models of every kind that once exhausted the stack, the memory or the patience of the
//! compiler: each compiles to the right numbers or ends in a clear diagnostic. Sizes are cut
//! to keep the suite fast; `benches/scale.sh` measures the full sizes and how they grow.

use crate::common;
#[path = "scale/models.rs"]
mod models;

use common::{Compilation, compile_source, system, system_with_form};
use emtm_compiler::diag::Code;
use emtm_compiler::pipeline::System;
use emtm_compiler::symbolic::eval::{Env, eval};
use emtm_compiler::symbolic::expr::ExprId;
use emtm_compiler::symbolic::lagrange::Form;

fn compile(source: &str) -> Compilation {
    compile_source("scale.emtm", source, None, None)
}

/// The errors of a compilation that must fail.
fn errors(compilation: &Compilation) -> Vec<&emtm_compiler::diag::Diagnostic> {
    assert!(compilation.system.is_none(), "{}", compilation.rendered());
    compilation.diags.items.iter().collect()
}

fn values(system: &System, roots: &[ExprId], q: &[f64], qd: &[f64], states: &[f64]) -> Vec<f64> {
    let params = system.input_values();
    let env = Env {
        time: 0.0,
        coords: q,
        rates: qd,
        states,
        params: params.as_slice(),
    };
    eval(&system.arena, roots, &env)
}

fn assert_close(what: &str, got: &[f64], want: &[f64], rtol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs())).max(1e-300);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rtol * scale,
            "{what}[{i}]: {g} against {w} (scale {scale})"
        );
    }
}

/// 2 000 lets, each the next plus `x`: lowered without deep recursion (the test thread's
/// stack is 2 MiB), and `l0` is 2 000 x.
#[test]
fn a_long_chain_of_lets_sums_to_n_times_x() {
    let n = 2_000;
    let system = system(&models::let_chain(n, false));
    // der(x) = -l0 / 1 s at x = 1.5 m.
    let rate = values(&system, &system.state_rates, &[], &[], &[1.5]);
    assert_close("der(x)", &rate, &[-(n as f64) * 1.5], 1e-12);
}

/// A cycle through 2 000 lets is one `cyclic-definition`, at its first let.
#[test]
fn a_long_cycle_of_lets_is_one_cyclic_definition() {
    let source = models::let_chain(2_000, true);
    let compilation = compile(&source);
    let errors = errors(&compilation);
    assert_eq!(errors.len(), 1, "{}", compilation.rendered());
    assert_eq!(errors[0].code, Code::CyclicDefinition);
    assert_eq!(errors[0].message, "`l0` depends on itself");
    let label = errors[0].labels[0].span;
    assert_eq!(&source[label.start as usize..label.end as usize], "l0");
}

/// Two uniform rods (m, l; centre of mass at l/2, I = m l²/12 about it), the second hinged
/// to the first's end, in relative angles: the textbook double pendulum.
fn double_pendulum(q: [f64; 2], qd: [f64; 2]) -> (Vec<f64>, Vec<f64>) {
    let (m, l, g) = (1.0, 0.5, 9.81);
    let c = l / 2.0;
    let inertia = m * l * l / 12.0;
    let coupling = m * l * c * q[1].cos();
    let m11 = 2.0 * inertia + m * c * c + m * (l * l + c * c) + 2.0 * coupling;
    let m12 = inertia + m * c * c + coupling;
    let m22 = inertia + m * c * c;
    let h = m * l * c * q[1].sin();
    let velocity = [
        -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
        h * qd[0] * qd[0],
    ];
    let gravity = [
        m * g * ((c + l) * q[0].sin() + c * (q[0] + q[1]).sin()),
        m * g * c * (q[0] + q[1]).sin(),
    ];
    (
        vec![m11, m12, m12, m22],
        vec![-velocity[0] - gravity[0], -velocity[1] - gravity[1]],
    )
}

/// The composite form against the textbook double pendulum.
#[test]
fn composite_form_matches_the_double_pendulum() {
    let system = system_with_form(&models::link_chain(2), Some(Form::Composite));
    assert_eq!(system.form, Form::Composite);
    for (q, qd) in [([0.3, -0.7], [1.1, -0.4]), ([2.0, 1.0], [-0.5, 2.5])] {
        let (mass, forcing) = double_pendulum(q, qd);
        let m = values(&system, &system.mass_matrix, &q, &qd, &[]);
        let f = values(&system, &system.forcing, &q, &qd, &[]);
        assert_close("M", &m, &mass, 1e-12);
        assert_close("f", &f, &forcing, 1e-12);
    }
}

/// The composite form against the direct momentum form on a chain of eight links, at a state
/// with every angle and rate nonzero.
#[test]
fn composite_form_matches_the_direct_derivation() {
    let source = models::link_chain(8);
    let composite = system_with_form(&source, Some(Form::Composite));
    let direct = system_with_form(&source, Some(Form::Momentum));
    let q: Vec<f64> = (0..8).map(|k| 0.4 * (k as f64 + 1.0).sin()).collect();
    let qd: Vec<f64> = (0..8).map(|k| 1.3 * (2.0 * k as f64 + 0.5).cos()).collect();
    for (what, a, b) in [
        ("M", &composite.mass_matrix, &direct.mass_matrix),
        ("f", &composite.forcing, &direct.forcing),
    ] {
        let got = values(&composite, a, &q, &qd, &[]);
        let want = values(&direct, b, &q, &qd, &[]);
        assert_close(what, &got, &want, 1e-12);
    }
    let energy = |s: &System| values(s, &[s.kinetic, s.potential], &q, &qd, &[]);
    assert_close("T, V", &energy(&composite), &energy(&direct), 1e-12);
}

/// The same on a spatial chain (joints about y and x in turn), where the bodies' angular
/// velocities depend on the coordinates.
#[test]
fn composite_form_matches_the_direct_derivation_on_a_spatial_chain() {
    let source = models::spatial_chain(7);
    let composite = system_with_form(&source, Some(Form::Composite));
    let direct = system_with_form(&source, Some(Form::Momentum));
    let q: Vec<f64> = (0..7).map(|k| 0.5 * (k as f64 + 0.2).cos()).collect();
    let qd: Vec<f64> = (0..7).map(|k| 1.1 * (3.0 * k as f64 + 1.0).sin()).collect();
    for (what, a, b) in [
        ("M", &composite.mass_matrix, &direct.mass_matrix),
        ("f", &composite.forcing, &direct.forcing),
    ] {
        let got = values(&composite, a, &q, &qd, &[]);
        let want = values(&direct, b, &q, &qd, &[]);
        assert_close(what, &got, &want, 1e-12);
    }
}

/// A chain of 40 links takes the composite form by itself, with n² nodes: 820 entries of M
/// at well under a hundred nodes each.
#[test]
fn a_long_chain_compiles_through_the_composite_form() {
    let links = 40;
    let system = system(&models::link_chain(links));
    assert_eq!(system.form, Form::Composite);
    assert_eq!(system.n_coords(), links);
    let pairs = links * (links + 1) / 2;
    assert!(
        system.nodes.derived < 100 * pairs,
        "{} nodes for {pairs} entries",
        system.nodes.derived
    );
}

/// A chain beyond the size bound is refused at its deepest joint, before anything is derived.
#[test]
fn a_chain_too_large_to_derive_is_a_diagnostic() {
    let links = 450;
    let source = models::link_chain(links);
    let compilation = compile(&source);
    let errors = errors(&compilation);
    assert_eq!(errors.len(), 1, "{}", compilation.rendered());
    assert_eq!(errors[0].code, Code::ModelTooLarge);
    let primary = errors[0]
        .labels
        .iter()
        .find(|l| l.primary)
        .expect("primary label");
    assert_eq!(
        &source[primary.span.start as usize..primary.span.end as usize],
        "j449"
    );
    assert!(
        errors[0].message.contains("101475 pairs"),
        "{}",
        errors[0].message
    );
}

/// An enum of 20 000 variants: the match and the comparison with the last variant.
#[test]
fn a_large_enum_compiles_and_matches() {
    let system = system(&models::big_enum(20_000));
    let rate = values(&system, &system.state_rates, &[], &[], &[0.0]);
    assert_close("der(x) at v0", &rate, &[1.0], 0.0);
    let last = values(&system, &[system.outputs[0].value], &[], &[], &[0.0]);
    assert_close("last at v0", &last, &[0.0], 0.0);
}

/// The last of 20 000 variants repeating the first is reported at both.
#[test]
fn a_repeated_variant_at_the_end_of_a_large_enum_is_found() {
    let source = models::big_enum(20_000).replacen(" v19999 }", " v0 }", 1);
    let compilation = compile(&source);
    let errors = errors(&compilation);
    let duplicate = errors
        .iter()
        .find(|d| d.code == Code::DuplicateDefinition)
        .unwrap_or_else(|| panic!("{}", compilation.rendered()));
    let starts: Vec<u32> = duplicate.labels.iter().map(|l| l.span.start).collect();
    assert_eq!(
        starts,
        [source.rfind(" v0 }").expect("last") as u32 + 1, 11]
    );
}

/// Many diagnostics on one line of 20 000 lets: each shows a window of the line, not all of
/// it, at the right column.
#[test]
fn diagnostics_on_a_long_line_show_a_window_of_it() {
    let terms = 20_000;
    let source = models::long_line(terms, 1_000);
    let compilation = compile(&source);
    let errors = errors(&compilation);
    assert_eq!(
        errors.len(),
        terms / 1_000,
        "{}",
        &compilation.rendered()[..2_000]
    );
    let rendered = compilation.rendered();
    // Without the window each of the 20 reports would print the whole 400 kB line.
    assert!(rendered.len() < 40_000, "{} bytes", rendered.len());
    // The last `1 m` of the line, with its column counted from the line's start.
    let last = source.rfind("1 m").expect("an error");
    let line_start = source[..last].rfind('\n').expect("a line") + 1;
    let location = format!("scale.emtm:4:{}", last - line_start + 1);
    assert!(
        rendered.contains(&location),
        "no {location} in {}",
        &rendered[..2_000]
    );
    assert!(rendered.contains(&format!("let a{} = x + 1 m;", terms - 1)));
}

/// A table of 50 000 points interpolates between the right two.
#[test]
fn a_large_table_interpolates() {
    let points = 50_000;
    let system = system(&models::big_table(points));
    let y = |i: usize| (i % 7) as f64 * 0.5;
    let params = system.input_values();
    for t in [0.25, 1234.5, 49_998.75] {
        let env = Env {
            time: t,
            coords: &[],
            rates: &[],
            states: &[0.0],
            params: params.as_slice(),
        };
        let rate = eval(&system.arena, &system.state_rates, &env);
        let i = t.floor() as usize;
        let want = y(i) + (t - i as f64) * (y(i + 1) - y(i));
        assert_close(&format!("curve({t} s)"), &rate, &[want], 1e-12);
    }
}

/// Nesting far beyond the parser's bounds ends in a diagnostic, whether by brackets or by
/// prefix operators.
#[test]
fn deep_nesting_is_a_diagnostic() {
    let depth = 100_000;
    for expr in [
        format!("{}x{}", "(".repeat(depth), ")".repeat(depth)),
        format!("{}x", "-".repeat(depth)),
        format!("{}x", "not ".repeat(depth)),
        vec!["x"; depth].join("^"),
    ] {
        let source = format!("model Deep {{\n    state x: 1 = 0;\n    der(x) = {expr};\n}}\n");
        let compilation = compile(&source);
        let errors = errors(&compilation);
        assert_eq!(errors[0].code, Code::SyntaxError, "{}", errors[0].message);
    }
}

/// One sum of 100 000 terms is one diagnostic.
#[test]
fn a_sum_too_long_for_one_expression_is_a_diagnostic() {
    let compilation = compile(&models::long_sum(100_000));
    let errors = errors(&compilation);
    let syntax: Vec<_> = errors
        .iter()
        .filter(|d| d.code == Code::SyntaxError)
        .collect();
    assert_eq!(syntax.len(), 1, "{}", compilation.rendered());
    assert_eq!(syntax[0].message, "expression is nested too deeply");
}

/// A parameter computed from a chain of 2 000 parameter-only lets (the lets are lowered
/// before the parameters then, in dependency order).
#[test]
fn a_parameter_at_the_end_of_a_long_let_chain() {
    let n = 2_000;
    let mut source = String::from("model Params {\n    param p: m = l0;\n");
    for i in 0..n {
        let next = if i + 1 < n {
            format!("l{} + 1 m", i + 1)
        } else {
            "1 m".to_string()
        };
        source.push_str(&format!("    let l{i} = {next};\n"));
    }
    source.push_str("    state x: m = 0 m;\n    der(x) = p / 1 s;\n}\n");
    let system = system(&source);
    let rate = values(&system, &system.state_rates, &[], &[], &[0.0]);
    assert_close("der(x)", &rate, &[n as f64], 1e-12);
}

/// Every example's mechanism through the composite form against the direct momentum form:
/// trees, prismatic and fixed joints, point masses and masses that grow from states, at the
/// initial state with every coordinate and rate moved off it.
#[test]
fn composite_form_matches_the_direct_derivation_on_the_examples() {
    for file in [
        "pendulum.emtm",
        "double_pendulum.emtm",
        "crane.emtm",
        "crane_loading.emtm",
        "ast4a_crane.emtm",
        "bulldozer.emtm",
    ] {
        let source = common::example(file);
        for model in common::model_names(&source) {
            let label = format!("{file}, {model}");
            let compiled = |form| {
                let compilation =
                    compile_source(file, &source, Some(model.to_string()), Some(form));
                let rendered = compilation.rendered();
                compilation
                    .system
                    .unwrap_or_else(|| panic!("{label}: {rendered}"))
            };
            let (composite, direct) = (compiled(Form::Composite), compiled(Form::Momentum));
            let n = direct.n_coords();
            let y0 = direct.initial_state(direct.input_values().as_slice());
            let q: Vec<f64> = (0..n)
                .map(|k| y0[k] + 0.2 * (k as f64 + 0.7).sin())
                .collect();
            let qd: Vec<f64> = (0..n)
                .map(|k| y0[n + k] + 0.9 * (k as f64 + 0.3).cos())
                .collect();
            let states = &y0[2 * n..];
            for (what, a, b) in [
                ("M", &composite.mass_matrix, &direct.mass_matrix),
                ("f", &composite.forcing, &direct.forcing),
            ] {
                let got = values(&composite, a, &q, &qd, states);
                let want = values(&direct, b, &q, &qd, states);
                assert_close(&format!("{label}: {what}"), &got, &want, 1e-12);
            }
        }
    }
}
