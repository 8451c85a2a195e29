//! The `emtm` binary end to end: exit codes, written files, golden emitted equations.

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn emtm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run emtm")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// `emtm compile --emit equations` against `tests/equations/NAME.txt`
/// (`EMTM_UPDATE_GOLDEN=1` rewrites it).
fn golden_equations(example: &str, golden: &str) {
    let out = emtm(&[
        "compile",
        &format!("examples/{example}"),
        "--emit",
        "equations",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let path = root().join("tests/equations").join(golden);
    if std::env::var_os("EMTM_UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, &text).expect("write golden");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        text, expected,
        "emitted equations changed; rerun with EMTM_UPDATE_GOLDEN=1 if intended"
    );
}

#[test]
fn pendulum_equations_are_stable() {
    golden_equations("pendulum.emtm", "pendulum.txt");
}

#[test]
fn double_pendulum_equations_are_stable() {
    golden_equations("double_pendulum.emtm", "double_pendulum.txt");
}

#[test]
fn running_the_crane_writes_a_full_trajectory() {
    let csv = scratch("crane.csv");
    let out = emtm(&[
        "run",
        "examples/crane.emtm",
        "-o",
        csv.to_str().expect("path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let mut lines = text.lines();
    let header = lines.next().expect("header");
    assert!(
        header.starts_with("time,slew,lift,fold,der(slew)"),
        "{header}"
    );
    let rows: Vec<&str> = lines.collect();
    // t_end 5 s at dt_out 10 ms: 501 rows, the last one exactly at t = 5.
    assert_eq!(rows.len(), 501);
    assert!(rows[500].starts_with("5,"), "{}", rows[500]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("steps"), "summary line missing: {stderr}");
}

#[test]
fn a_run_that_blows_up_keeps_what_it_computed() {
    let csv = scratch("blowup.csv");
    let out = emtm(&[
        "run",
        "tests/cli/blowup.emtm",
        "-o",
        csv.to_str().expect("path"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error[run-failed]"), "{stderr}");
    let text = std::fs::read_to_string(&csv).expect("partial csv written");
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let mut cols = l.split(',').map(|c| c.parse::<f64>().expect("number"));
            (cols.next().expect("time"), cols.next().expect("x"))
        })
        .collect();
    // The exact solution 1/(1 - t) exists up to t = 1: the grid times up to there are kept
    // (the numerical solution lives a hair past 1, so t = 1 itself may be written).
    assert!(rows.len() >= 10, "rows: {rows:?}");
    assert!(rows.iter().all(|&(t, _)| t <= 1.0));
    for &(t, x) in rows.iter().filter(|(t, _)| *t < 0.95) {
        let exact = 1.0 / (1.0 - t);
        assert!(
            (x - exact).abs() <= 1e-4 * exact,
            "x({t}) = {x}, exact {exact}"
        );
    }
    // The failure names a time at the singularity.
    let at = stderr
        .split("at t = ")
        .nth(1)
        .and_then(|s| s.split(';').next())
        .expect("failure time");
    let at: f64 = at.trim().parse().expect("time");
    assert!((at - 1.0).abs() < 1e-3, "failed at t = {at}");
}

#[test]
fn check_reports_errors_with_exit_code_one() {
    let bad = scratch("bad.emtm");
    std::fs::write(&bad, "model M {\n    param a: m = 1 m + 2 N;\n}\n").expect("write");
    let out = emtm(&["check", bad.to_str().expect("path"), "--color", "never"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error[unit-mismatch]"), "{stderr}");
    assert!(stderr.contains("bad.emtm:2:"), "no file:line in {stderr}");
}

#[test]
fn a_parameter_override_with_the_wrong_dimension_is_an_error() {
    let out = emtm(&[
        "run",
        "examples/pendulum.emtm",
        "--set",
        "m=2m",
        "--color",
        "never",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`--set m` has the wrong dimension"));
}

#[test]
fn eval_prints_the_mass_matrix_as_json() {
    let out = emtm(&["eval", "examples/pendulum.emtm", "--at", "q=[0.5], qd=[0]"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    // Point mass m = 1 kg at l = 1 m: M = m l² = 1, f = -m g l sin q.
    assert_eq!(doc["M"][0][0].as_f64(), Some(1.0));
    let f = doc["f"][0].as_f64().expect("f");
    assert!((f + 9.81 * 0.5_f64.sin()).abs() < 1e-12, "f = {f}");
    // q̈ = f / M, and M's single eigenvalue is M itself.
    let qdd = doc["qdd"][0].as_f64().expect("qdd");
    assert!((qdd + 9.81 * 0.5_f64.sin()).abs() < 1e-12, "qdd = {qdd}");
    assert_eq!(doc["M_eigenvalues"][0].as_f64(), Some(1.0));
    assert_eq!(doc["M_condition"].as_f64(), Some(1.0));
}

#[test]
fn a_local_import_is_resolved_relative_to_the_importing_file() {
    let out = emtm(&["run", "tests/cli/imports.emtm", "-o", "-"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let header = text.lines().next().expect("header");
    assert_eq!(header, "time,arm.swing,der(arm.swing),arm.tip_z [m]");
    // At rest at 0.1 rad the tip of a 1 m rod hangs at z = -cos(0.1).
    let first: Vec<f64> = text
        .lines()
        .nth(1)
        .expect("row")
        .split(',')
        .map(|c| c.parse().expect("number"))
        .collect();
    assert!((first[3] + 0.1_f64.cos()).abs() < 1e-15, "{first:?}");
}

#[test]
fn both_solvers_close_the_arenstorf_orbit() {
    for solver in ["dopri5", "dop853"] {
        let out = emtm(&[
            "run",
            "examples/arenstorf.emtm",
            "--solver",
            solver,
            "--rtol",
            "1e-12",
            "--atol",
            "1e-14",
            "-o",
            "-",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains(solver));
        let text = String::from_utf8(out.stdout).expect("utf-8");
        let last: Vec<f64> = text
            .lines()
            .last()
            .expect("row")
            .split(',')
            .map(|c| c.parse().expect("number"))
            .collect();
        // After one period the orbit is back at x = 0.994, y = 0 (positions within 1e-6).
        assert!(
            (last[1] - 0.994).abs() < 1e-6 && last[2].abs() < 1e-6,
            "{solver}: {last:?}"
        );
    }
}

#[test]
fn two_runs_of_the_same_model_write_identical_bytes() {
    // Separate processes, so hash seeds and allocation addresses differ between the runs.
    let (a, b) = (scratch("same-a.csv"), scratch("same-b.csv"));
    for path in [&a, &b] {
        let out = emtm(&[
            "run",
            "examples/crane.emtm",
            "--energy",
            "-o",
            path.to_str().expect("path"),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (a, b) = (std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    assert!(!a.is_empty());
    assert!(a == b, "two runs of the crane differ");
}

#[test]
fn the_cli_reference_shows_the_equations_the_compiler_emits() {
    let spec = std::fs::read_to_string(root().join("spec/cli.md")).expect("spec/cli.md");
    let marker = "$ emtm compile --emit equations examples/pendulum.emtm\n";
    let start = spec.find(marker).expect("the example in spec/cli.md") + marker.len();
    let end = start + spec[start..].find("```").expect("end of the block");
    let golden =
        std::fs::read_to_string(root().join("tests/equations/pendulum.txt")).expect("golden");
    assert_eq!(
        &spec[start..end],
        golden,
        "spec/cli.md shows stale equations"
    );
}

#[test]
fn bad_run_settings_are_usage_errors_before_any_work() {
    for args in [
        &["run", "examples/pendulum.emtm", "--rtol", "1e-300"][..],
        &["run", "examples/pendulum.emtm", "--rtol", "inf"],
        &["run", "examples/pendulum.emtm", "--atol", "-1"],
        &[
            "run",
            "examples/pendulum.emtm",
            "--set",
            "l=1m",
            "--set",
            "l=2m",
        ],
        &[
            "run",
            "examples/pendulum.emtm",
            "-o",
            "/nonexistent-dir/x.csv",
        ],
        &["run", "examples/pendulum.emtm", "--dt-out", "1e-12s"],
    ] {
        let out = emtm(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            String::from_utf8_lossy(&out.stderr).starts_with("error: "),
            "{args:?}"
        );
    }
}

#[test]
fn an_unknown_parameter_override_is_reported_with_a_suggestion() {
    let out = emtm(&[
        "check",
        "examples/crane.emtm",
        "--set",
        "m_carg=450kg",
        "--color",
        "never",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error[unknown-parameter]"), "{stderr}");
    assert!(stderr.contains("did you mean `m_cargo`?"), "{stderr}");
}
