//! Tests for diagnostic rendering: the exact text of the rich format, one-line locations
//! counted by hand, and robustness against spans that do not fit their file.

use super::{render, render_short};
use crate::diag::{Code, Diagnostic, FileId, SourceMap, Span};

const CRANE: &str = "model Crane {\n    param m: kg = 450 kg;\n    let f: N = m + 2 m;\n}\n";
const HYDRAULICS: &str = "component Pump(flow: L/min) {\n}\n";

/// Line 3 of `CRANE` starts after 14 + 26 bytes; `m` is its 16th column, `2 m` starts at
/// the 20th.
const LINE_3_START: usize = 14 + 26;

struct Fixture {
    sources: SourceMap,
    mismatch: Diagnostic,
    unused: Diagnostic,
}

fn fixture() -> Fixture {
    let mut sources = SourceMap::default();
    let crane = sources.add("crane.emtm", CRANE);
    let hydraulics = sources.add("std/hydraulics.emtm", HYDRAULICS);
    let mass_start = LINE_3_START + 15;
    let length_start = LINE_3_START + 19;
    let mismatch = Diagnostic::new(Code::UnitMismatch, "cannot add mass and length")
        .primary(
            Span::new(crane, length_start, length_start + 3),
            "this has dimension length (m)",
        )
        .secondary(
            Span::new(crane, mass_start, mass_start + 1),
            "this has dimension mass (kg)",
        )
        .note("both sides of `+` must have the same dimension")
        .help("did you mean `2 kg`?");
    // `flow` is the 16th character of the first line.
    let unused = Diagnostic::new(
        Code::CorrelationIgnored,
        "`flow` is fixed, so its correlation is ignored",
    )
    .primary(Span::new(hydraulics, 15, 19), "fixed here");
    Fixture {
        sources,
        mismatch,
        unused,
    }
}

#[test]
fn render_shows_labels_notes_and_help_across_files() {
    let Fixture {
        sources,
        mismatch,
        unused,
    } = fixture();
    let expected = "\
error[unit-mismatch]: cannot add mass and length
  ┌─ crane.emtm:3:20
  │
3 │     let f: N = m + 2 m;
  │                -   ^^^ this has dimension length (m)
  │                │    
  │                this has dimension mass (kg)
  │
  = both sides of `+` must have the same dimension
  = help: did you mean `2 kg`?

warning[correlation-ignored]: `flow` is fixed, so its correlation is ignored
  ┌─ std/hydraulics.emtm:1:16
  │
1 │ component Pump(flow: L/min) {
  │                ^^^^ fixed here

";
    assert_eq!(render(&[mismatch, unused], &sources, false), expected);
}

#[test]
fn render_handles_diagnostics_without_labels() {
    let sources = SourceMap::default();
    let bare = Diagnostic::new(Code::NoModel, "this file declares no model")
        .note("the file holds only components")
        .help("add `model Name { ... }`");
    let expected = "\
error[no-model]: this file declares no model
 = the file holds only components
 = help: add `model Name { ... }`

";
    assert_eq!(render(&[bare], &sources, false), expected);
    assert_eq!(render(&[], &sources, false), "");
}

#[test]
fn render_short_gives_one_line_per_diagnostic() {
    let Fixture {
        sources,
        mismatch,
        unused,
    } = fixture();
    assert_eq!(
        render_short(&mismatch, &sources),
        "crane.emtm:3:20: error[unit-mismatch]: cannot add mass and length"
    );
    assert_eq!(
        render_short(&unused, &sources),
        "std/hydraulics.emtm:1:16: warning[correlation-ignored]: `flow` is fixed, so its correlation is ignored"
    );
    // Without a primary label the first label locates the diagnostic.
    let secondary_only = Diagnostic::new(Code::UnitMismatch, "mismatch")
        .secondary(Span::new(FileId(0), LINE_3_START, LINE_3_START + 1), "here");
    assert_eq!(
        render_short(&secondary_only, &sources),
        "crane.emtm:3:1: error[unit-mismatch]: mismatch"
    );
    let bare = Diagnostic::new(Code::NoModel, "no model in the file");
    assert_eq!(
        render_short(&bare, &sources),
        "error[no-model]: no model in the file"
    );
}

#[test]
fn color_adds_only_escape_sequences() {
    let Fixture {
        sources,
        mismatch,
        unused,
    } = fixture();
    let diagnostics = [mismatch, unused];
    let colored = render(&diagnostics, &sources, true);
    assert!(
        colored.contains("\u{1b}["),
        "no ANSI escapes in {colored:?}"
    );
    assert_eq!(strip_ansi(&colored), render(&diagnostics, &sources, false));
}

#[test]
fn spans_that_do_not_fit_their_file_still_render() {
    let mut sources = SourceMap::default();
    let file = sources.add("micro.emtm", "param d: µm = 5 µm;\n");
    // Offset 10 is inside the two-byte `µ`, and 400 is past the end of the file.
    let inside_a_character =
        Diagnostic::new(Code::UnitMismatch, "odd span").primary(Span::new(file, 10, 400), "here");
    let rendered = render(std::slice::from_ref(&inside_a_character), &sources, false);
    assert!(rendered.starts_with("error[unit-mismatch]: odd span\n  ┌─ micro.emtm:1:10\n"));
    assert_eq!(
        render_short(&inside_a_character, &sources),
        "micro.emtm:1:10: error[unit-mismatch]: odd span"
    );

    let unknown_file = Diagnostic::new(Code::UnknownUnit, "unknown unit `xyz`")
        .primary(Span::new(FileId(7), 0, 3), "not a known unit");
    let expected = "\
error[unknown-unit]: unknown unit `xyz`
 = not a known unit (in a source file that is no longer loaded)

";
    assert_eq!(
        render(std::slice::from_ref(&unknown_file), &sources, false),
        expected
    );
    assert_eq!(
        render_short(&unknown_file, &sources),
        "error[unknown-unit]: unknown unit `xyz`"
    );
}

/// Removes `ESC [ ... m` colour sequences, the only ones codespan-reporting writes.
fn strip_ansi(text: &str) -> String {
    let mut plain = String::with_capacity(text.len());
    let mut characters = text.chars();
    while let Some(character) = characters.next() {
        if character == '\u{1b}' {
            for escaped in characters.by_ref() {
                if escaped == 'm' {
                    break;
                }
            }
        } else {
            plain.push(character);
        }
    }
    plain
}

/// Diagnostics come out by file and line, those without a location first; on one line in the
/// order they were found; an exact duplicate once.
#[test]
fn diagnostics_render_in_source_order_without_duplicates() {
    let mut sources = SourceMap::default();
    let file = sources.add("m.emtm", "a\nb c\nd\n");
    let at = |start: usize, message: &str| {
        Diagnostic::new(Code::InternalError, message)
            .primary(Span::new(file, start, start + 1), "here")
    };
    let found = [
        at(6, "line 3"),
        at(4, "line 2, found first"),
        at(2, "line 2, found second"),
        Diagnostic::new(Code::InternalError, "no location"),
        at(0, "line 1"),
        at(6, "line 3"),
    ];
    let text = render(&found, &sources, false);
    let order: Vec<&str> = text
        .lines()
        .filter_map(|line| line.strip_prefix("error[internal-error]: "))
        .collect();
    assert_eq!(
        order,
        [
            "no location",
            "line 1",
            "line 2, found first",
            "line 2, found second",
            "line 3"
        ]
    );
}
