//! Run tests: every `tests/run/*.emtm` states expected values in its comments,
//!
//! ```text
//! // run: NAME(TIME) = VALUE ± TOLERANCE
//! ```
//!
//! where NAME is a coordinate, `der(coordinate)`, a state or an output, TIME is in seconds and
//! VALUE in SI (outputs in their declared unit). Each file is simulated on the JIT and on the
//! interpreter, and both must meet every expectation. The expected values are closed-form
//! solutions, written next to the model with their derivation.

use crate::common;

use common::{config, system};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::model::Model;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid};

struct Expectation {
    name: String,
    time: f64,
    value: f64,
    tolerance: f64,
    line: usize,
}

fn expectations(source: &str) -> Vec<Expectation> {
    let mut out = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let Some(rest) = line.trim().strip_prefix("// run:") else {
            continue;
        };
        let (lhs, rhs) = rest
            .split_once('=')
            .unwrap_or_else(|| panic!("line {}: expected `=`", i + 1));
        let lhs = lhs.trim();
        let open = lhs
            .rfind('(')
            .unwrap_or_else(|| panic!("line {}: expected NAME(TIME)", i + 1));
        let name = lhs[..open].trim().to_string();
        let time: f64 = lhs[open + 1..lhs.len() - 1].trim().parse().expect("time");
        let (value, tolerance) = rhs
            .split_once('±')
            .unwrap_or_else(|| panic!("line {}: expected `±`", i + 1));
        out.push(Expectation {
            name,
            time,
            value: value.trim().parse().expect("value"),
            tolerance: tolerance.trim().parse().expect("tolerance"),
            line: i + 1,
        });
    }
    out
}

fn check(file: &str, source: &str, backend: Backend) -> Vec<String> {
    let sys = system(source);
    let model = CompiledModel::build(&sys, backend).expect("code generation");
    let expected = expectations(source);
    assert!(!expected.is_empty(), "{file}: no `// run:` lines");
    let mut times: Vec<f64> = expected.iter().map(|e| e.time).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let t_end = *times.last().expect("a time");
    let rtol = sys.simulation.rtol.unwrap_or(1e-10);
    let atol = sys.simulation.atol.unwrap_or(rtol * 1e-3);
    let cfg = config(rtol, atol, OutputGrid::Times(times.clone()));
    let solution = RunPlan::new(&model, t_end, cfg).simulate(&mut Dopri5::new());
    if let Some(f) = &solution.failure {
        return vec![format!("{file} ({backend:?}): run failed: {f}")];
    }
    let y_names = model.y_names();
    let output_names = model.output_names();
    let mut failures = Vec::new();
    for e in &expected {
        let k = times
            .iter()
            .position(|&t| t == e.time)
            .expect("time on the grid");
        let got = if let Some(i) = y_names.iter().position(|n| *n == e.name) {
            solution.y(k).expect("sample")[i]
        } else if let Some(i) = output_names.iter().position(|n| *n == e.name) {
            solution.outputs_at(k).expect("sample")[i] / model.output_scales[i]
        } else {
            failures.push(format!(
                "{file}:{}: no variable `{}` (have {y_names:?}, {output_names:?})",
                e.line, e.name
            ));
            continue;
        };
        let within = (got - e.value).abs() <= e.tolerance;
        if !within {
            failures.push(format!(
                "{file}:{} ({backend:?}): {}({}) = {got}, expected {} ± {} (off by {:e})",
                e.line,
                e.name,
                e.time,
                e.value,
                e.tolerance,
                (got - e.value).abs()
            ));
        }
    }
    failures
}

#[test]
fn every_run_file_meets_its_expectations_on_both_back_ends() {
    let dir = format!("{}/tests/run", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/run")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "emtm"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "expected the run files, found {files:?}");
    let mut failures = Vec::new();
    for path in &files {
        let source = std::fs::read_to_string(path).expect("read");
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        for backend in [Backend::Jit, Backend::Interpreter] {
            failures.extend(check(&name, &source, backend));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn expectations_are_parsed_from_comments() {
    let e = expectations("// run: der(q)(1.5) = -2 ± 1e-6\nmodel M {}\n");
    assert_eq!(e.len(), 1);
    assert_eq!(
        (e[0].name.as_str(), e[0].time, e[0].value, e[0].tolerance),
        ("der(q)", 1.5, -2.0, 1e-6)
    );
}

/// Components are checked only where they are instantiated, so every component of the
/// standard library must be instantiated by some run file (and so compiled and simulated
/// against a closed-form solution).
#[test]
fn every_stdlib_component_is_exercised_by_a_run_file() {
    use emtm_compiler::ast::TopItem;
    use emtm_compiler::diag::FileId;
    let dir = format!("{}/tests/run", env!("CARGO_MANIFEST_DIR"));
    let run_sources: String = std::fs::read_dir(&dir)
        .expect("tests/run")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "emtm"))
        .map(|e| std::fs::read_to_string(e.path()).expect("read"))
        .collect();
    let mut missing = Vec::new();
    for (module, source) in emtm_compiler::resolve::stdlib::all() {
        let (file, diags) = emtm_compiler::syntax::parse(FileId(0), source);
        assert!(diags.is_empty(), "{module} does not parse: {diags:?}");
        for item in &file.items {
            if let TopItem::Component(c) = item
                && !run_sources.contains(&format!(": {}(", c.name.name))
            {
                missing.push(format!("{module}.{}", c.name.name));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not instantiated by any tests/run file: {missing:?}"
    );
}
