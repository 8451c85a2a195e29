//! Golden tests for the parser: `tests/parse/ok/*.emtm` must parse without diagnostics into the
//! tree in the `.ast` file beside it, and `tests/parse/err/*.emtm` must produce the diagnostics
//! in the `.diag` file beside it (code, message and `line:col`, plain text).
//!
//! Run with `EMTM_UPDATE_GOLDEN=1` to rewrite the expected files from the current output; then
//! review the diff like any other change.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use emtm_compiler::diag::{Diagnostic, SourceMap};
use emtm_compiler::syntax::{self, print};

fn golden_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/parse")
}

fn update_mode() -> bool {
    std::env::var("EMTM_UPDATE_GOLDEN").is_ok_and(|value| value == "1")
}

/// The `.emtm` files of one golden directory, sorted so that failures come in a stable order.
fn cases(dir: &str) -> Vec<PathBuf> {
    let dir = golden_root().join(dir);
    let mut cases: Vec<PathBuf> = fs::read_dir(&dir)
        .unwrap_or_else(|error| panic!("cannot read {}: {error}", dir.display()))
        .map(|entry| entry.expect("readable directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "emtm"))
        .collect();
    cases.sort();
    cases
}

/// Compare `actual` with the file at `expected_path` (or rewrite it in update mode); returns a
/// failure description.
fn check(expected_path: &Path, actual: &str) -> Option<String> {
    if update_mode() {
        fs::write(expected_path, actual).expect("writable golden file");
        return None;
    }
    let expected = fs::read_to_string(expected_path).unwrap_or_default();
    if expected.replace("\r\n", "\n") == actual {
        return None;
    }
    Some(format!(
        "{} differs\n--- expected\n{expected}\n--- actual\n{actual}",
        expected_path.display()
    ))
}

/// The file name as the golden files show it, independent of where the checkout lives.
fn display_name(case: &Path) -> String {
    case.file_name()
        .map_or_else(String::new, |name| name.to_string_lossy().into_owned())
}

fn render_plain(sources: &SourceMap, diagnostics: &[Diagnostic]) -> String {
    let mut out = String::new();
    for diagnostic in diagnostics {
        let position = diagnostic
            .labels
            .iter()
            .find(|label| label.primary)
            .map(|label| {
                let (line, col) = sources.line_col(label.span.file, label.span.start);
                format!(" at {line}:{col}")
            })
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "{}[{}]{position}: {}",
            diagnostic.severity, diagnostic.code, diagnostic.message
        );
        for label in &diagnostic.labels {
            let (start_line, start_col) = sources.line_col(label.span.file, label.span.start);
            let (end_line, end_col) = sources.line_col(label.span.file, label.span.end);
            let kind = if label.primary {
                "primary"
            } else {
                "secondary"
            };
            let _ = writeln!(
                out,
                "  {kind} {start_line}:{start_col}..{end_line}:{end_col}: {}",
                label.message
            );
        }
        for note in &diagnostic.notes {
            let _ = writeln!(out, "  note: {note}");
        }
        if let Some(help) = &diagnostic.help {
            let _ = writeln!(out, "  help: {help}");
        }
    }
    out
}

#[test]
fn ok_files_parse_to_their_trees() {
    let cases = cases("ok");
    assert!(cases.len() >= 5, "the ok corpus went missing");
    let mut failures = Vec::new();
    for case in &cases {
        let source = fs::read_to_string(case).expect("readable case");
        let mut sources = SourceMap::default();
        let file_id = sources.add(display_name(case), source.clone());
        let (file, diagnostics) = syntax::parse(file_id, &source);
        if !diagnostics.is_empty() {
            failures.push(format!(
                "{} should parse cleanly:\n{}",
                case.display(),
                render_plain(&sources, &diagnostics)
            ));
            continue;
        }
        let actual = print::file(&file, print::Spans::Show);
        failures.extend(check(&case.with_extension("ast"), &actual));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn err_files_give_their_diagnostics() {
    let cases = cases("err");
    assert!(cases.len() >= 8, "the err corpus went missing");
    let mut failures = Vec::new();
    for case in &cases {
        let source = fs::read_to_string(case).expect("readable case");
        let mut sources = SourceMap::default();
        let file_id = sources.add(display_name(case), source.clone());
        let (_, diagnostics) = syntax::parse(file_id, &source);
        if diagnostics.is_empty() {
            failures.push(format!("{} should have failed to parse", case.display()));
            continue;
        }
        let actual = render_plain(&sources, &diagnostics);
        failures.extend(check(&case.with_extension("diag"), &actual));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
