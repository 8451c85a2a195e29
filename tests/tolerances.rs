//! Per-state absolute tolerances: `atol` on a state, a joint (`atol`, `rate_atol`) and a
//! compressible node, `--atol NAME=VALUE`, and the warning for a state that the model-wide
//! tolerance swamps. The numbers are checked on Robertson's kinetics against the reference
//! solution of the IVP test set (Mazzia and Magherini, problem ROBER) at t = 1e11 s.

use crate::common;

use common::{compile_source, emtm};
use std::path::PathBuf;

/// The test set's solution at t = 1e11 s.
const ROBER_END: [f64; 3] = [
    0.2083340149701255e-07,
    0.8333360770334713e-13,
    0.999999979166505,
];

/// Robertson at rtol 1e-8 with no absolute tolerance: the default, rtol / 1000 = 1e-11.
const ROBERTSON: &str = "
model Robertson {
    param k1: 1/s = 0.04 / 1 s;
    param k2: 1/s = 1e4 / 1 s;
    param k3: 1/s = 3e7 / 1 s;
    state y1 = 1;
    state y2 = 0;
    state y3 = 0;
    der(y1) = -k1 * y1 + k2 * y2 * y3;
    der(y2) = k1 * y1 - k2 * y2 * y3 - k3 * y2^2;
    der(y3) = k3 * y2^2;
    simulation { t_end = 1e11 s; dt_out = 1e10 s; rtol = 1e-8; }
}
";

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-tolerances-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write model");
    path
}

/// Run `model` with radau5 and `extra` arguments; the last row's states and the stderr.
fn run_robertson(model: &str, file: &str, extra: &[&str]) -> (Vec<f64>, String) {
    let path = scratch(file, model);
    let csv = path.with_extension("csv");
    let (path_text, csv_text) = (path.display().to_string(), csv.display().to_string());
    let mut args = vec!["run", &path_text, "--solver", "radau5", "-o", &csv_text];
    args.extend_from_slice(extra);
    let out = emtm(&args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    let rows = std::fs::read_to_string(&csv).expect("trajectory");
    let last = rows.lines().last().expect("a row");
    let values: Vec<f64> = last
        .split(',')
        .skip(1)
        .take(3)
        .map(|v| v.parse().expect("number"))
        .collect();
    (values, stderr)
}

/// The fewest correct significant digits over the three species.
fn digits(y: &[f64]) -> f64 {
    y.iter()
        .zip(ROBER_END)
        .map(|(got, want)| -((got - want) / want).abs().log10())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn robertson_at_the_default_tolerance_warns_that_y2_is_swamped() {
    let (y, stderr) = run_robertson(ROBERTSON, "default.emtm", &[]);
    // The default leaves y1 at t = 1e11 s (2e-8) with about five digits; the warning says so
    // for y2, whose peak (3.6e-5) is below atol / rtol = 1e-3.
    assert!(
        digits(&y) < 7.0,
        "{y:?}: the default was expected to fall short"
    );
    assert!(stderr.contains("warning: state `y2`"), "{stderr}");
    assert!(!stderr.contains("state `y1`"), "{stderr}");
    assert!(!stderr.contains("state `y3`"), "{stderr}");
}

#[test]
fn per_state_tolerances_in_the_model_give_robertson_seven_digits_without_a_warning() {
    let model = ROBERTSON
        .replace("state y1 = 1;", "state y1 = 1 { atol = 1e-16; }")
        .replace("state y2 = 0;", "state y2 = 0 { atol = 1e-16; }");
    let (y, stderr) = run_robertson(&model, "own.emtm", &[]);
    assert!(
        digits(&y) >= 7.0,
        "{y:?} vs {ROBER_END:?}: {} digits",
        digits(&y)
    );
    assert!(!stderr.contains("warning"), "{stderr}");
    // The command line's per-state tolerances are the same setting, to the bit.
    let (y_cli, _) = run_robertson(
        ROBERTSON,
        "cli.emtm",
        &["--atol", "y1=1e-16", "--atol", "y2=1e-16"],
    );
    assert_eq!(y, y_cli);
    // A per-state value on the command line overrides the model's.
    let (y_override, _) = run_robertson(&model, "override.emtm", &["--atol", "y2=1e-11"]);
    assert_ne!(y, y_override);
}

#[test]
fn a_bad_per_state_tolerance_on_the_command_line_is_refused() {
    let path = scratch("bad.emtm", ROBERTSON);
    let path = path.display().to_string();
    for (arg, expected) in [
        ("y9=1e-9", "the model has no state `y9`"),
        ("y2=1 m", "expected dimensionless, got length"),
        ("y2=-1", "must be a finite positive number"),
        ("y2=", "`--atol y2=`"),
    ] {
        let out = emtm(&["run", &path, "--atol", arg]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--atol {arg}: {stderr}");
        assert!(stderr.contains(expected), "--atol {arg}: {stderr}");
    }
}

#[test]
fn tolerances_on_states_joints_and_nodes_reach_the_solver_in_si() {
    let source = "
model M {
    state p_rel: bar = 0 bar { atol = 1 mbar; }
    der(p_rel) = 1 bar/s;
    body b { mass = 1 kg; }
    joint q: prismatic(world -> b) { axis = [1, 0, 0]; init = 0 m; atol = 1 um; rate_atol = 2 mm/s; }
    node tank { pressure = 1 bar; }
    node cap { volume = 1 L; bulk_modulus = 1.4 GPa; init = 1 bar; atol = 10 Pa; }
    flow leak(cap -> tank) = 1e-12 m^3/s/Pa * (cap - tank);
}
";
    let compilation = compile_source("m.emtm", source, None, None);
    let rendered = compilation.rendered();
    let system = compilation.system.unwrap_or_else(|| panic!("{rendered}"));
    let names = system.y_names();
    let atol = system.y_atol();
    let of = |name: &str| atol[names.iter().position(|n| n == name).expect(name)];
    assert_eq!(of("p_rel"), Some(100.0));
    assert_eq!(of("q"), Some(1e-6));
    assert_eq!(of("der(q)"), Some(2e-3));
    assert_eq!(of("cap"), Some(10.0));
}

#[test]
fn a_wrong_tolerance_in_the_model_is_a_diagnostic_at_its_place() {
    for (declaration, expected) in [
        ("state x: m = 0 m { atol = 1 s; }", "unit-mismatch"),
        (
            "state x: m = 0 m { atol = -1 mm; }",
            "must be a positive constant",
        ),
        ("state x: m = 0 m { atol = 1 mm * time; }", "atol"),
        ("state x: m = 0 m { nominal = 1 m; }", "unknown-property"),
    ] {
        let source = format!("model M {{\n    {declaration}\n    der(x) = 1 m/s;\n}}\n");
        let compilation = compile_source("m.emtm", &source, None, None);
        let rendered = compilation.rendered();
        assert!(compilation.system.is_none(), "{declaration}: compiled");
        assert!(rendered.contains(expected), "{declaration}: {rendered}");
        assert!(rendered.contains("m.emtm:2:"), "{declaration}: {rendered}");
    }
    let source = "model M {\n    node tank { pressure = 1 bar; atol = 1 Pa; }\n}\n";
    let rendered = compile_source("m.emtm", source, None, None).rendered();
    assert!(rendered.contains("conflicting-properties"), "{rendered}");
}

#[test]
fn a_state_with_properties_formats_to_itself() {
    let path = scratch(
        "fmt.emtm",
        "model M {\n    state y: m = 0 m { atol = 1 um; }\n    state z = 1;\n    der(y) = 1 m/s;\n    der(z) = -z / 1 s;\n}\n",
    );
    let path = path.display().to_string();
    let out = emtm(&["fmt", "--check", &path]);
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
