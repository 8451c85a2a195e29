//! The `emtm` binary end to end: exit codes, written files, emitted equations.

use crate::common;

use std::path::PathBuf;
use std::process::{Command, Output};

use common::{emtm, root};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// The CLI prints what the library emits (`tests/equations.rs` and `tests/latex` check that
/// against the goldens), for a model with a time diagram too.
#[test]
fn compile_emit_equations_prints_the_golden_equations() {
    for (example, emit, golden) in [
        ("pendulum.emtm", "equations", "equations/pendulum.txt"),
        ("crane_cycle.emtm", "equations", "equations/crane_cycle.txt"),
        ("pendulum.emtm", "latex", "latex/pendulum.tex"),
    ] {
        let out = emtm(&["compile", &format!("examples/{example}"), "--emit", emit]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let golden = std::fs::read_to_string(root().join("tests").join(golden)).expect("golden");
        assert_eq!(
            String::from_utf8(out.stdout).expect("utf-8"),
            golden,
            "{example} {emit}"
        );
    }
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
    let csv = scratch("imports.csv");
    let code = common::emtm_in_process(&[
        "run",
        "tests/cli/imports.emtm",
        "-o",
        csv.to_str().expect("path"),
    ]);
    assert_eq!(code, std::process::ExitCode::SUCCESS);
    let text = std::fs::read_to_string(&csv).expect("trajectory written");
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
fn the_explicit_solvers_close_the_arenstorf_orbit() {
    for solver in ["dopri5", "tsit5", "vern7", "dop853"] {
        let csv = scratch(&format!("arenstorf-{solver}.csv"));
        let code = common::emtm_in_process(&[
            "run",
            "examples/arenstorf.emtm",
            "--solver",
            solver,
            "--rtol",
            "1e-12",
            "--atol",
            "1e-14",
            "-o",
            csv.to_str().expect("path"),
        ]);
        assert_eq!(code, std::process::ExitCode::SUCCESS, "{solver}");
        let text = std::fs::read_to_string(&csv).expect("trajectory written");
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

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `args` exits with `code` and its standard error contains `message`.
fn assert_fails(args: &[&str], code: i32, message: &str) {
    let out = emtm(args);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(
        stderr.contains(message),
        "{args:?}: expected `{message}` in: {stderr}"
    );
}

#[test]
fn malformed_overrides_are_usage_errors_that_blame_the_override() {
    for (setting, message) in [
        (
            "=5kg",
            "`--set =5kg`: the parameter name before `=` is missing",
        ),
        (
            "m_cargo=",
            "`--set m_cargo=`: the value after `=` is missing",
        ),
        (
            "m_cargo=1e400kg",
            "`--set m_cargo=1e400kg`: the value is not a finite number",
        ),
        (
            "m_cargo=nan kg",
            "`--set m_cargo=nan kg`: the value is not a finite number",
        ),
        (
            "m_cargo=inf kg",
            "`--set m_cargo=inf kg`: the value is not a finite number",
        ),
        // Finite as written, infinite in SI.
        (
            "m_cargo=1e308 Mg",
            "`--set m_cargo=1e308 Mg`: the value is not a finite number",
        ),
    ] {
        let args = [
            "check",
            "examples/crane.emtm",
            "--set",
            setting,
            "--color",
            "never",
        ];
        assert_fails(&args, 2, message);
        let stderr = stderr_of(&emtm(&args));
        assert!(!stderr.contains("error["), "{setting}: {stderr}");
    }
}

#[test]
fn malformed_states_for_eval_are_usage_errors() {
    for (at, message) in [
        ("q=[1,2], q=[3,4]", "`q` is given twice"),
        ("t=1, t=2", "`t` is given twice"),
        ("qd=[1,,2]", "empty entry in `qd=[1,,2]`"),
        ("q=[,1,2]", "empty entry in `q=[,1,2]`"),
        ("q=[1,2,]", "empty entry in `q=[1,2,]`"),
        ("q=[0.1, 0.2] qd=[1, 2]", "expected `,` after the `q` part"),
        ("q=[inf, 0]", "`inf` in `q` is not a finite number"),
        ("q=[nan, 0]", "`nan` in `q` is not a finite number"),
        ("t=1e400", "`1e400` in `t` is not a finite number"),
        ("z=[1]", "unknown part `z`"),
        ("q=[1, 2] junk", "found `junk`"),
        ("q=[1, 2], t=0 junk", "found `junk`"),
        ("q=[1, 2],", "nothing after the last `,`"),
        ("q=[1 2]", "`1 2` in `q` is not a number"),
    ] {
        assert_fails(
            &["eval", "examples/double_pendulum.emtm", "--at", at],
            2,
            message,
        );
    }
    // Spaces anywhere, and the empty list for a model without first-order states.
    let out = emtm(&[
        "eval",
        "examples/double_pendulum.emtm",
        "--at",
        " q = [ 0.1 , 0.2 ] , qd=[1,2],x=[], t = 1 ",
    ]);
    assert!(out.status.success(), "{}", stderr_of(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(doc["t"].as_f64(), Some(1.0));
}

/// A copy of `tests/cli/imports.emtm` and its part in a scratch folder, each file's bytes
/// prefixed by `main_prefix` and `part_prefix`; returns the main file.
fn import_pair(folder: &str, main_prefix: &[u8], part_prefix: &[u8]) -> PathBuf {
    let dir = scratch(folder);
    std::fs::create_dir_all(dir.join("parts")).expect("dir");
    for (path, prefix) in [
        ("imports.emtm", main_prefix),
        ("parts/arm.emtm", part_prefix),
    ] {
        let mut bytes = prefix.to_vec();
        bytes.extend(std::fs::read(root().join("tests/cli").join(path)).expect("fixture"));
        std::fs::write(dir.join(path), bytes).expect("write");
    }
    dir.join("imports.emtm")
}

#[test]
fn a_byte_order_mark_is_ignored_in_the_root_file_and_in_imports() {
    let main = import_pair("bom", b"\xEF\xBB\xBF", b"\xEF\xBB\xBF");
    let code =
        common::emtm_in_process(&["check", main.to_str().expect("path"), "--color", "never"]);
    assert_eq!(code, std::process::ExitCode::SUCCESS);
}

#[test]
fn a_file_that_is_not_utf8_is_located() {
    // "// caf\xE9\n" before the model: the bad byte is the 7th of line 1.
    let main = import_pair("latin1-main", b"// caf\xE9\n", b"");
    let path = main.to_str().expect("path");
    assert_fails(
        &["check", path, "--color", "never"],
        2,
        &format!("{path}: not valid UTF-8 at byte 6 (line 1, column 7)"),
    );
    let main = import_pair("latin1-part", b"", b"\n// caf\xE9\n");
    let part = main.with_file_name("parts").join("arm.emtm");
    assert_fails(
        &["check", main.to_str().expect("path"), "--color", "never"],
        1,
        &format!(
            "{}: not valid UTF-8 at byte 7 (line 2, column 7)",
            part.display()
        ),
    );
}

#[test]
fn run_setting_messages_quote_what_was_typed() {
    let p = "examples/pendulum.emtm";
    assert_fails(
        &["run", p, "--rtol", "0"],
        2,
        "`--rtol 0`: must be at least 1e-14 and less than 1",
    );
    assert_fails(
        &["run", p, "--rtol", "1"],
        2,
        "`--rtol 1`: must be at least 1e-14 and less than 1",
    );
    assert_fails(
        &["run", p, "--rtol", "abc"],
        2,
        "`--rtol abc`: not a number",
    );
    assert_fails(
        &["run", p, "--atol", "-1"],
        2,
        "`--atol -1`: must be a finite positive number",
    );
    assert_fails(
        &["run", p, "--atol=-1"],
        2,
        "`--atol -1`: must be a finite positive number",
    );
    assert_fails(
        &["run", p, "--t-end", "1e400"],
        2,
        "`--t-end 1e400`: must be a finite positive time",
    );
    assert_fails(
        &["run", p, "--t-end", "-1s"],
        2,
        "`--t-end -1s`: must be a positive time",
    );
    assert_fails(
        &["run", p, "--dt-out", "-5ms"],
        2,
        "`--dt-out -5ms`: must be a positive time",
    );
    // Just below 1 is accepted, as the message says.
    let out = emtm(&["run", p, "--rtol", "0.5", "--t-end", "0.1"]);
    assert!(out.status.success(), "{}", stderr_of(&out));
}

#[test]
fn the_run_summary_is_compact_and_counts_in_english() {
    let out = emtm(&["run", "examples/pendulum.emtm", "--t-end", "1e-300"]);
    assert!(out.status.success(), "{}", stderr_of(&out));
    let stderr = stderr_of(&out);
    assert!(
        stderr.starts_with("Pendulum: t = 0 .. 1e-300 s, dopri5, 1 step (0 rejected), "),
        "{stderr}"
    );
    let out = emtm(&["check", "examples/pendulum.emtm"]);
    assert!(
        stderr_of(&out).contains("(1 coordinate, 0 states, 3 parameters)"),
        "{}",
        stderr_of(&out)
    );
}

#[test]
fn the_summary_of_a_model_without_coordinates_says_none() {
    let out = emtm(&["compile", "examples/arenstorf.emtm"]);
    assert!(out.status.success(), "{}", stderr_of(&out));
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(text.contains("\n  coordinates: none\n"), "{text}");
    assert!(text.contains("\n  outputs: none\n"), "{text}");
    assert!(!text.contains("M q̈ = f"), "{text}");
    let text =
        String::from_utf8(emtm(&["compile", "examples/pendulum.emtm"]).stdout).expect("utf-8");
    assert!(text.contains("\n  coordinates (1): theta\n"), "{text}");
    assert!(text.contains("\n  states: none\n"), "{text}");
}

#[test]
fn every_option_has_help() {
    for command in ["run", "eval"] {
        let out = emtm(&[command, "--help"]);
        let text = String::from_utf8(out.stdout).expect("utf-8");
        let backend = text.find("--backend <BACKEND>").expect("--backend listed");
        let next = text[backend..].lines().nth(1).expect("a line after it");
        assert!(next.contains("interpreter"), "{command}: {next:?}");
    }
}

#[cfg(unix)]
#[test]
fn a_failed_write_is_an_error_of_the_run_not_of_its_usage() {
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    assert_fails(
        &["run", "examples/pendulum.emtm", "-o", "/dev/full"],
        1,
        "error: cannot write /dev/full: ",
    );
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    for args in [
        &["run", "examples/pendulum.emtm", "-o", "-"][..],
        &["compile", "examples/pendulum.emtm"],
        &["eval", "examples/pendulum.emtm"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_emtm"))
            .args(args)
            .current_dir(root())
            .stdout(full.try_clone().expect("clone"))
            .output()
            .expect("run emtm");
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(
            stderr_of(&out).contains("error: cannot write standard output: "),
            "{args:?}: {}",
            stderr_of(&out)
        );
    }
}

/// Kills the child when dropped, so a failing test leaves no long run behind.
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn an_interrupted_run_keeps_the_rows_computed_so_far() {
    let csv = scratch("interrupted.csv");
    // About a minute of integration: far longer than this test waits.
    let child = Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args([
            "run",
            "examples/pendulum.emtm",
            "--t-end",
            "1e6s",
            "--dt-out",
            "1s",
            "--rtol",
            "1e-10",
            "-o",
            csv.to_str().expect("path"),
        ])
        .current_dir(root())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start emtm");
    let mut child = KillOnDrop(child);
    let directory = csv.parent().expect("the scratch directory");
    common::wait::until_changed(
        directory,
        std::time::Duration::from_secs(60),
        "two rows of the trajectory",
        || {
            let text = std::fs::read(&csv).unwrap_or_default();
            text.iter().filter(|&&b| b == b'\n').count() >= 3
        },
    );
    child.0.kill().expect("kill");
    child.0.wait().expect("wait");
    let text = std::fs::read_to_string(&csv).expect("csv");
    // Only whole rows reach the file.
    assert!(
        text.ends_with('\n'),
        "a partial row: {:?}",
        text.lines().last()
    );
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,theta,der(theta),x [m],z [m]"));
    for (k, line) in lines.enumerate() {
        let cols: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().unwrap_or_else(|_| panic!("row {k}: {line}")))
            .collect();
        assert_eq!(cols.len(), 5, "row {k}: {line}");
        assert_eq!(cols[0], k as f64, "row {k}: {line}");
    }
}

/// What `emtm run FILE --t-end T --energy -o -` writes, computed in this process with the
/// runtime's recorder and CSV writer.
fn recorded_csv(file: &str, t_end: f64) -> Vec<u8> {
    use emtm_compiler::compiled::{Backend, CompiledModel};
    use emtm_compiler::diag::{Diagnostics, SourceMap};
    use emtm_compiler::pipeline::{self, CompileOptions, Timings};
    use emtm_compiler::resolve::NoFiles;
    use emtm_runtime::model::Model;
    use emtm_runtime::run::{RunPlan, RunSettings};
    use emtm_runtime::solvers::Dopri5;

    let text = std::fs::read_to_string(root().join(file)).expect("model");
    let mut sources = SourceMap::default();
    let id = sources.add(file, text);
    let options = CompileOptions {
        model: None,
        overrides: Vec::new(),
        simplify: true,
        form: None,
    };
    let system = pipeline::compile(
        &mut sources,
        id,
        &NoFiles,
        &options,
        &mut Diagnostics::default(),
        &mut Timings::default(),
    )
    .expect("compiles");
    let model = CompiledModel::build(&system, Backend::Jit).expect("codegen");
    // `--t-end` over the model's `simulation` block, with `emtm run`'s defaults.
    let settings = RunSettings {
        t_end: Some(t_end),
        ..RunSettings::default()
    }
    .or(system.run_settings());
    let mut solution = RunPlan::from_settings(&model, &settings).simulate(&mut Dopri5::new());
    let prepared = model.default_prepared();
    let n_out = solution.n_outputs;
    let mut outputs = Vec::new();
    for k in 0..solution.n_samples() {
        let y = solution.y(k).expect("sample");
        for (v, scale) in solution
            .outputs_at(k)
            .expect("sample")
            .iter()
            .zip(&model.output_scales)
        {
            outputs.push(v / scale);
        }
        let (kinetic, potential) = model.energy(solution.times[k], y, &prepared);
        outputs.extend([kinetic, potential]);
    }
    solution.outputs = outputs;
    solution.n_outputs = n_out + 2;
    let mut names: Vec<String> = system
        .outputs
        .iter()
        .map(|o| match &o.unit_text {
            Some(u) => format!("{} [{u}]", o.name),
            None => o.name.clone(),
        })
        .collect();
    names.extend(["kinetic_energy [J]".into(), "potential_energy [J]".into()]);
    let mut csv = Vec::new();
    emtm_runtime::output::csv::write_solution(&mut csv, &model.y_names(), &names, &solution)
        .expect("csv");
    csv
}

#[test]
fn the_streamed_csv_is_the_recorded_csv() {
    // A complete run with outputs in declared units, and one that fails part way.
    for (file, t_end, code) in [
        ("examples/crane.emtm", "1", 0),
        ("tests/cli/blowup.emtm", "2", 1),
    ] {
        let out = emtm(&["run", file, "--t-end", t_end, "--energy", "-o", "-"]);
        assert_eq!(out.status.code(), Some(code), "{file}: {}", stderr_of(&out));
        let expected = recorded_csv(file, t_end.parse().expect("t_end"));
        assert!(expected.len() > 100, "{file}");
        assert!(
            out.stdout == expected,
            "{file}: the streamed CSV differs from the runtime's writer"
        );
    }
}

#[test]
fn the_output_may_not_overwrite_the_model_file() {
    let model = scratch("overwrite-me.emtm");
    let original = std::fs::read_to_string(root().join("examples/pendulum.emtm")).expect("example");
    std::fs::write(&model, &original).expect("copy");
    let path = model.to_str().expect("path");
    let out = emtm(&["run", path, "-o", path]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("would overwrite the model file"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&model).expect("still there"),
        original
    );
}

#[test]
fn a_file_over_the_size_limit_is_refused_unread() {
    // Sparse: 65 MiB long, nothing on disk.
    let model = scratch("huge.emtm");
    let file = std::fs::File::create(&model).expect("create");
    file.set_len(65 << 20).expect("set length");
    let out = emtm(&["check", model.to_str().expect("path")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("is larger than 64 MiB"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_device_that_never_ends_is_refused_not_read_into_memory() {
    let out = emtm(&["check", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("is a device, not a regular file"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn an_output_that_turns_nan_is_written_and_warned_about() {
    let model = scratch("nan-output.emtm");
    std::fs::write(
        &model,
        "model M { state x = 1; der(x) = -1 / 1 s; output r = sqrt(x); \
         simulation { t_end = 2 s; dt_out = 0.5 s; } }\n",
    )
    .expect("model");
    let out = emtm(&["run", model.to_str().expect("path"), "-o", "-"]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    // x = 1 - t is negative from t = 1.5 on the grid: rows 1.5 and 2.
    assert!(
        stderr.contains(
            "warning: output `r` was not a finite number in 2 of 5 rows (first at t = 1.5 s)"
        ),
        "{stderr}"
    );
    let csv = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        csv.lines().filter(|line| line.ends_with("NaN")).count(),
        2,
        "{csv}"
    );
}

#[test]
fn a_time_diagram_run_writes_segments_and_the_event_log() {
    let csv = scratch("two_mode.csv");
    let events = scratch("two_mode_events.csv");
    let out = emtm(&[
        "run",
        "tests/events/two_mode.emtm",
        "--t-end",
        "3",
        "--dt-out",
        "1",
        "-o",
        csv.to_str().expect("path"),
        "--events",
        events.to_str().expect("path"),
    ]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("  event low: 1 firing, at t = 2.40794560865"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,x,segment,pump [idle=0 filling=1]");
    // Four grid rows and two rows at the switch, before (segment 0) and after (segment 1).
    assert_eq!(lines.len(), 1 + 4 + 2, "{text}");
    let switch: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("2.40794560865"))
        .collect();
    assert_eq!(switch.len(), 2, "{text}");
    assert!(
        switch[0].ends_with(",0,0") && switch[1].ends_with(",1,1"),
        "{switch:?}"
    );
    // The switch time is tau ln(x0 / x_low) = 2 ln(1 / 0.3) s.
    let t_switch: f64 = switch[0]
        .split(',')
        .next()
        .expect("time")
        .parse()
        .expect("number");
    assert!(
        (t_switch - 2.0 * (1.0_f64 / 0.3).ln()).abs() < 1e-9,
        "{t_switch}"
    );

    let log = std::fs::read_to_string(&events).expect("event log written");
    let rows: Vec<&str> = log.lines().collect();
    assert_eq!(
        rows[0],
        "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning"
    );
    assert_eq!(rows.len(), 2, "{log}");
    assert!(rows[1].starts_with("0,2.40794560865"), "{}", rows[1]);
    assert!(
        rows[1].contains(",1,low,falling,x = ") && rows[1].contains(",pump=idle,pump=filling,"),
        "{}",
        rows[1]
    );
}

#[test]
fn a_stop_action_ends_the_run_successfully_and_says_why() {
    let out = emtm(&["run", "tests/events/time_events.emtm"]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("t = 0 .. 4.25 s (planned 10 s), "),
        "{stderr}"
    );
    assert!(
        stderr.contains("stopped by event `end` at t = 4.25 s: done"),
        "{stderr}"
    );
}

#[test]
fn a_chattering_model_fails_with_the_event_named_and_keeps_its_rows() {
    let csv = scratch("chattering.csv");
    let out = emtm(&[
        "run",
        "tests/events/chattering.emtm",
        "-o",
        csv.to_str().expect("path"),
    ]);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error[run-failed]: event `below` is chattering at t = 1.000000000"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&csv).expect("csv written");
    assert!(text.lines().count() > 10, "{text}");
    assert!(stderr.contains("note: the"), "{stderr}");
}

#[test]
fn the_event_log_cannot_share_standard_output_with_the_trajectory() {
    assert_fails(
        &[
            "run",
            "tests/events/two_mode.emtm",
            "-o",
            "-",
            "--events",
            "-",
        ],
        2,
        "cannot both write to standard output",
    );
}

#[test]
fn radau5_closes_the_arenstorf_orbit_and_reports_its_work() {
    // The implicit solver on a non-stiff orbit: slower than the explicit ones, as accurate.
    let out = emtm(&[
        "run",
        "examples/arenstorf.emtm",
        "--solver",
        "radau5",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-14",
        "-o",
        "-",
    ]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains(", radau5, ")
            && stderr.contains(" Jacobians, ")
            && stderr.contains(" LU decompositions, "),
        "{stderr}"
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let last: Vec<f64> = text
        .lines()
        .last()
        .expect("row")
        .split(',')
        .map(|c| c.parse().expect("number"))
        .collect();
    assert!(
        (last[1] - 0.994).abs() < 1e-6 && last[2].abs() < 1e-6,
        "{last:?}"
    );
}

#[test]
fn solver_auto_says_what_it_chose_and_why() {
    let out = emtm(&["run", "examples/pendulum.emtm", "--solver", "auto"]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.starts_with("solver auto: dopri5 (not stiff: spectral radius "),
        "{stderr}"
    );
    assert!(stderr.contains(", dopri5, "), "{stderr}");
    // `explicit` picks the pair by tolerance: the example's rtol 1e-8 gets dop853, 1e-6 tsit5.
    let out = emtm(&["run", "examples/pendulum.emtm", "--solver", "explicit"]);
    assert!(
        stderr_of(&out).contains(", dop853, "),
        "{}",
        stderr_of(&out)
    );
    let out = emtm(&[
        "run",
        "examples/pendulum.emtm",
        "--solver",
        "explicit",
        "--rtol",
        "1e-6",
    ]);
    assert!(stderr_of(&out).contains(", tsit5, "), "{}", stderr_of(&out));
}

/// The first and last firing times of a `warning:` line, in seconds.
fn warning_times(line: &str) -> (f64, f64) {
    let number = |after: &str| -> f64 {
        let rest = &line[line.find(after).expect("time in the line") + after.len()..];
        let end = rest.find(" s").expect("unit after the time");
        rest[..end].parse().expect("a number")
    };
    (number("first at "), number("last at "))
}

/// `warn` is a log line that the run summary reports as a warning: its text, the event, how
/// often it fired and when (first at 1/12 s, last at 25/12 s for the load sin(2 pi t / 1 s)
/// rising through 0.5), and the event log marks every firing in its `warning` column.
#[test]
fn a_warn_action_is_summarized_as_a_warning_and_marked_in_the_event_log() {
    let events = scratch("warn-events.csv");
    let out = emtm(&[
        "run",
        "tests/cli/warn.emtm",
        "--events",
        events.to_str().expect("path"),
    ]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert!(
        warnings[0]
            .starts_with("warning: engine power exceeded (event overload: 3 times, first at "),
        "{stderr}"
    );
    let (first, last) = warning_times(warnings[0]);
    assert!((first - 1.0 / 12.0).abs() < 1e-9, "{first}");
    assert!((last - 25.0 / 12.0).abs() < 1e-9, "{last}");
    // The event that never fired has no warning; its ordinary note stays.
    assert!(!stderr.contains("never reached"), "{stderr}");
    assert!(
        stderr.contains("info: `when` event `runaway` never fired"),
        "{stderr}"
    );

    let log = std::fs::read_to_string(&events).expect("event log written");
    let rows: Vec<&str> = log.lines().collect();
    assert_eq!(
        rows[0],
        "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning"
    );
    assert_eq!(rows.len(), 1 + 3, "{log}");
    for row in &rows[1..] {
        assert!(
            row.contains(",overload,rising,")
                && row.ends_with(",over the limit,,engine power exceeded"),
            "{row}"
        );
    }
}

/// The levels drawn in a Monte-Carlo run, from `samples.csv` (column `level [1]`).
fn drawn_levels(dir: &std::path::Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let column = header
        .iter()
        .position(|h| *h == "level [1]")
        .expect("a level column");
    lines
        .map(|l| {
            l.split(',')
                .nth(column)
                .expect("level")
                .parse()
                .expect("number")
        })
        .collect()
}

fn warned_samples(dir: &std::path::Path, file: &str) -> u64 {
    let text = std::fs::read_to_string(dir.join(file)).expect("summary written");
    let summary: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let warnings = summary["warnings"].as_array().expect("warnings");
    assert_eq!(warnings.len(), 1, "{text}");
    assert_eq!(warnings[0]["event"], "passed");
    assert_eq!(warnings[0]["texts"][0], "ramp passed the level");
    warnings[0]["samples"].as_u64().expect("an integer count")
}

/// A level drawn uniform on [0, 1] and a ramp to 0.6: the warning fires in exactly the
/// samples whose level is below 0.6. The count in `summary.json` equals that number read from
/// `samples.csv`, for any thread count and for merged shards, and it agrees with the closed
/// form 0.6 N within four binomial standard deviations.
#[test]
fn warning_events_count_the_samples_they_fired_in() {
    let dir = scratch("warn-samples-1");
    let dir_text = dir.display().to_string();
    let out = emtm(&[
        "run",
        "tests/cli/warn_samples.emtm",
        "--results",
        &dir_text,
        "--threads",
        "1",
        "--quiet",
    ]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    let levels = drawn_levels(&dir);
    assert_eq!(levels.len(), 200);
    let below = levels.iter().filter(|&&level| level < 0.6).count() as u64;
    assert_eq!(warned_samples(&dir, "summary.json"), below);
    assert!(
        stderr.contains(&format!(
            "warning: ramp passed the level (event passed: fired in {below} of 200 completed samples)"
        )),
        "{stderr}"
    );
    let (n, p) = (200.0, 0.6);
    let sd = (n * p * (1.0_f64 - p)).sqrt();
    assert!((below as f64 - n * p).abs() < 4.0 * sd, "{below}");

    let other = scratch("warn-samples-3");
    let other_text = other.display().to_string();
    let succeeds = |args: &[&str]| {
        let code = common::emtm_in_process(args);
        assert_eq!(code, std::process::ExitCode::SUCCESS, "emtm {args:?}");
    };
    succeeds(&[
        "run",
        "tests/cli/warn_samples.emtm",
        "--results",
        &other_text,
        "--threads",
        "3",
        "--quiet",
    ]);
    assert_eq!(warned_samples(&other, "summary.json"), below);

    let shards = scratch("warn-samples-shards");
    let shards_text = shards.display().to_string();
    for shard in ["0/2", "1/2"] {
        succeeds(&[
            "run",
            "tests/cli/warn_samples.emtm",
            "--results",
            &shards_text,
            "--shard",
            shard,
            "--quiet",
        ]);
    }
    let merged = shards.join("summary.json");
    succeeds(&[
        "merge",
        shards
            .join("summary-shard-0-of-2.json")
            .to_str()
            .expect("path"),
        shards
            .join("summary-shard-1-of-2.json")
            .to_str()
            .expect("path"),
        "-o",
        merged.to_str().expect("path"),
    ]);
    assert_eq!(warned_samples(&shards, "summary.json"), below);
}

/// The summary's per-event lines follow the firing order of the event log (first firings;
/// events first firing at one instant in declaration order), not the declaration order.
#[test]
fn event_lines_are_in_the_order_the_events_first_fired() {
    let out = emtm(&["run", "tests/cli/event_order.emtm", "--events", "-"]);
    let stderr = stderr_of(&out);
    assert!(out.status.success(), "{stderr}");
    let log = String::from_utf8(out.stdout).expect("utf-8");
    let mut fired: Vec<String> = Vec::new();
    for row in log.lines().skip(1) {
        let name = row.split(',').nth(3).expect("event column").to_string();
        if !fired.contains(&name) {
            fired.push(name);
        }
    }
    assert_eq!(fired, ["tie_b", "tie_a", "late"], "{log}");
    let listed: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("  event "))
        .map(|l| l.split(':').next().expect("name"))
        .collect();
    assert_eq!(listed, fired, "{stderr}");
}

/// The summary gives the time the integration reached, not the last output row: x' = x^2
/// from x(0) = 1 fails at its singularity t = 1, with only the row at t = 0 written on a
/// 1.5 s grid; and it names the planned end. The kept rows are called rows.
#[test]
fn a_failed_run_reports_the_time_it_reached_and_its_rows() {
    let csv = scratch("blowup-coarse.csv");
    let out = emtm(&[
        "run",
        "tests/cli/blowup.emtm",
        "--dt-out",
        "1.5s",
        "-o",
        csv.to_str().expect("path"),
    ]);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let reached: f64 = stderr
        .split("Blowup: t = 0 .. ")
        .nth(1)
        .and_then(|rest| rest.split(" s (planned 2 s), ").next())
        .expect("time reached and planned end")
        .parse()
        .expect("a number");
    assert!((reached - 1.0).abs() < 1e-3, "{stderr}");
    let rows = std::fs::read_to_string(&csv).expect("csv").lines().count() - 1;
    assert_eq!(rows, 1);
    assert!(
        stderr.contains("note: the 1 output row computed before the failure was written"),
        "{stderr}"
    );
}
