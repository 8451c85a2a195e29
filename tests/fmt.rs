//! `emtm fmt`: on every example, library module and test model that parses, formatting is
//! idempotent, keeps the syntax tree (spans aside) and every comment, and leaves the derived
//! equations unchanged; the examples and the library are formatted; `--check`, in-place
//! formatting, standard input and files with syntax errors behave as documented.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use emtm_compiler::diag::FileId;
use emtm_compiler::format::{FormatError, comments, format_source};
use emtm_compiler::symbolic::expr::Var;
use emtm_compiler::symbolic::print::to_text;
use emtm_compiler::syntax::{self, print};

use common::{emtm, root};

fn model_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            model_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "emtm") {
            out.push(path);
        }
    }
}

fn all_model_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["examples", "stdlib", "tests"] {
        model_files(&root().join(dir), &mut files);
    }
    files
}

fn tree(source: &str) -> String {
    print::file(&syntax::parse(FileId(0), source).0, print::Spans::Hide)
}

#[test]
fn formatting_is_idempotent_and_keeps_the_tree_and_the_comments() {
    let mut formatted_count = 0;
    for path in all_model_files() {
        let source = std::fs::read_to_string(&path).expect("readable");
        let once = match format_source(&source) {
            Ok(text) => text,
            Err(FormatError::Syntax(_)) => continue,
            Err(FormatError::Unsafe(why)) => panic!("{}: {why}", path.display()),
        };
        formatted_count += 1;
        let twice = format_source(&once).expect("formatted text formats");
        assert_eq!(once, twice, "{}: not idempotent", path.display());
        assert_eq!(
            tree(&source),
            tree(&once),
            "{}: tree changed",
            path.display()
        );
        assert_eq!(
            comments::scan(&source).len(),
            comments::scan(&once).len(),
            "{}: comments lost",
            path.display()
        );
    }
    assert!(
        formatted_count > 50,
        "only {formatted_count} files formatted"
    );
}

/// The diagnostics' codes and messages, or the derived equations, of a text compiled without
/// file imports.
fn outcome(source: &str) -> String {
    let compilation = common::compile_source("fmt.emtm", source, None, None);
    let mut text: Vec<String> = compilation
        .diags
        .items
        .iter()
        .map(|d| format!("{} {}", d.code, d.message))
        .collect();
    if let Some(system) = &compilation.system {
        text.push(format!(
            "{} {:?} {:?}",
            system.name, system.nodes.derived, system.nodes.simplified
        ));
        let names = |var: Var| format!("{var:?}");
        for &root in system
            .mass_matrix
            .iter()
            .chain(&system.forcing)
            .chain(&system.state_rates)
        {
            text.push(to_text(&system.arena, root, &names));
        }
    }
    text.join("\n")
}

#[test]
fn formatted_models_compile_to_the_same_equations() {
    for path in all_model_files() {
        let source = std::fs::read_to_string(&path).expect("readable");
        if source.contains("use \"") {
            continue;
        }
        let Ok(formatted) = format_source(&source) else {
            continue;
        };
        assert_eq!(outcome(&source), outcome(&formatted), "{}", path.display());
    }
}

#[test]
fn the_examples_and_the_library_are_formatted() {
    let out = emtm(&["fmt", "--check", "examples", "stdlib"]);
    assert!(
        out.status.success(),
        "not formatted:\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-fmt-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn check_lists_files_and_formatting_rewrites_them() {
    let path = scratch("messy.emtm", "model M{param a:kg=1 kg; // mass\n}\n");
    let name = path.to_str().expect("utf-8 path");
    let out = emtm(&["fmt", "--check", name]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("messy.emtm"));
    let out = emtm(&["fmt", name]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&path).expect("read");
    assert_eq!(text, "model M {\n    param a: kg = 1 kg; // mass\n}\n");
    assert!(emtm(&["fmt", "--check", name]).status.success());
}

#[test]
fn syntax_errors_are_reported_and_the_file_is_left_alone() {
    let source = "model M { param a = ; }\n";
    let path = scratch("broken.emtm", source);
    let out = emtm(&["fmt", path.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("syntax-error"));
    assert_eq!(std::fs::read_to_string(&path).expect("read"), source);
}

#[test]
fn standard_input_is_formatted_to_standard_output() {
    use std::io::Write as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(b"model M { let x=1; }")
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "model M {\n    let x = 1;\n}\n"
    );
}

/// A `table(X -> Y)` parameter keeps its units as written, with one space around the arrow,
/// and the result formats to itself and compiles to the same equations.
#[test]
fn table_parameters_are_printed_with_their_units() {
    let source = "component Engine(characteristic:table( 1/s->N*m ),  ratio : table(1 -> 1)=own // the ratio\n) { table own(linear) { x = [0, 1]; y = [1, 1]; }\nstate w: 1/s = 0 Hz; der(w) = characteristic(w) * ratio(0.5) / (1 kg*m^2); }\nmodel M { table t(linear) { x = [0, 1] Hz; y = [1, 1] N*m; } instance e: Engine(characteristic=t); }\n";
    let formatted = format_source(source).expect("formats");
    assert!(
        formatted.contains("    characteristic: table(1/s -> N*m),\n"),
        "{formatted}"
    );
    assert!(
        formatted.contains("    ratio: table(1 -> 1) = own, // the ratio\n"),
        "{formatted}"
    );
    assert_eq!(format_source(&formatted).expect("formats again"), formatted);
    assert_eq!(tree(source), tree(&formatted));
    assert_eq!(outcome(source), outcome(&formatted));
    assert!(!outcome(source).contains("error"), "{}", outcome(source));
}

/// `warn` is printed like `log`: the keyword, one space and the text.
#[test]
fn warn_actions_are_printed_like_log_actions() {
    let source = "model M { state x = 0; der(x) = 1 Hz; timeline { event e when x > 1 {warn   \"too far\" ;log \"far\";} } }\n";
    let formatted = format_source(source).expect("formats");
    assert!(
        formatted.contains("{ warn \"too far\"; log \"far\"; }"),
        "{formatted}"
    );
    assert_eq!(format_source(&formatted).expect("formats again"), formatted);
    assert_eq!(tree(source), tree(&formatted));
}

/// Inputs the fuzzer (`fuzz/`, target `fmt_roundtrip`) found formatting differently on a
/// second run, shrunk: each formats, to a text that keeps the tree and formats to itself.
const FMT_FUZZ_FINDINGS: &[&str] = &[
    // Two carriage returns ending a line comment: the first run kept one, which the second
    // read as part of a CRLF line break.
    "// a\r\r",
    "model M { let x = 1; // a\r\r\n}\r\r\n",
    // Carriage returns, then blanks, ending the file's last line comment: the first run
    // trimmed the blanks and left the carriage returns, which the second dropped.
    "//\u{ff}modu\r\r\r'\r\r\r  ",
    "model M { let x = 1; // a\r \r\t\n}",
];

#[test]
fn fuzz_findings_format_idempotently() {
    for source in FMT_FUZZ_FINDINGS {
        let once = format_source(source).unwrap_or_else(|e| panic!("{source:?}: {e:?}"));
        let twice = format_source(&once).unwrap_or_else(|e| panic!("{once:?}: {e:?}"));
        assert_eq!(once, twice, "{source:?}: not idempotent");
        assert_eq!(tree(source), tree(&once), "{source:?}: tree changed");
    }
}
