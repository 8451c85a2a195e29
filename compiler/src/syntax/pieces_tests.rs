//! The piecewise parse against a whole-file parse: the same tree and the same diagnostics on
//! every model file of the repository, and on thousands of broken variants of them
//! (truncations and seeded byte edits) the same first syntax error, with the same items and
//! diagnostics in front of it; the piecewise parse then goes on past the error.
//!
//! The reference is the former implementation, kept here: one pest parse of the `file` rule;
//! on an error, the top-level items ending before it re-parsed one at a time.

use std::path::{Path, PathBuf};

use pest::Parser;

use super::build::Builder;
use super::errors;
use super::parse::{EmtmParser, Rule};
use crate::ast;
use crate::diag::{Diagnostic, FileId};

const FILE: FileId = FileId(3);

fn whole_file(source: &str) -> (ast::File, Vec<Diagnostic>) {
    if let Some(diagnostic) = super::parse::nesting_diagnostic(FILE, source) {
        let whole = crate::diag::Span::new(FILE, 0, source.len());
        let file = ast::File {
            items: Vec::new(),
            skipped: vec![whole],
        };
        return (file, vec![diagnostic]);
    }
    match EmtmParser::parse(Rule::file, source) {
        Ok(mut pairs) => {
            let mut builder = Builder::new(FILE, 0);
            let items = pairs
                .next()
                .map(|pair| builder.file(pair))
                .unwrap_or_default();
            let file = ast::File {
                items,
                skipped: Vec::new(),
            };
            (file, builder.finish())
        }
        Err(error) => {
            let syntax_error = errors::from_pest(FILE, source, &error);
            let error_offset = errors::offset(&error);
            let mut items = Vec::new();
            let mut diagnostics = Vec::new();
            let mut offset = 0;
            while offset < error_offset {
                let Some(rest) = source.get(offset..) else {
                    break;
                };
                let Ok(mut pairs) = EmtmParser::parse(Rule::leading_item, rest) else {
                    break;
                };
                let Some(pair) = pairs.next() else {
                    break;
                };
                let end = offset + pair.as_span().end();
                if end > error_offset || end == offset {
                    break;
                }
                let mut builder = Builder::new(FILE, offset);
                items.extend(builder.leading_item(pair));
                diagnostics.extend(builder.finish());
                offset = end;
            }
            diagnostics.push(syntax_error);
            // What is skipped is the piecewise parse's business: only whether is compared.
            let skipped = vec![crate::diag::Span::new(FILE, error_offset, error_offset)];
            (ast::File { items, skipped }, diagnostics)
        }
    }
}

pub(super) fn model_files() -> Vec<PathBuf> {
    super::model_files::model_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
}

fn assert_same(source: &str, what: &str) {
    let expected = whole_file(source);
    let actual = super::parse(FILE, source);
    let report = || {
        format!(
            "{what}: the piecewise parse differs\n--- source\n{source}\n--- whole file\n{expected:#?}\n--- pieces\n{actual:#?}"
        )
    };
    if expected.0.skipped.is_empty() {
        assert!(actual == expected, "{}", report());
        return;
    }
    let (items, diagnostics) = (&actual.0.items, &actual.1);
    assert!(!actual.0.skipped.is_empty(), "{}", report());
    assert!(items.starts_with(&expected.0.items), "{}", report());
    let Some((error, before)) = expected.1.split_last() else {
        panic!("{}", report());
    };
    assert!(diagnostics.starts_with(before), "{}", report());
    // The whole-file parse's error is the first syntax error the pieces report.
    let first = diagnostics[before.len()..].iter().position(|d| d == error);
    let Some(first) = first.map(|i| before.len() + i) else {
        panic!("{}", report());
    };
    let at = |d: &Diagnostic| d.labels.iter().find(|l| l.primary).map(|l| l.span.start);
    assert!(
        diagnostics[..first].iter().all(|d| at(d) <= at(error)),
        "{}",
        report()
    );
}

#[test]
fn every_model_file_parses_as_a_whole_file_does() {
    let files = model_files();
    assert!(files.len() > 250, "only {} model files found", files.len());
    for path in &files {
        let source = std::fs::read_to_string(path).expect("model file");
        assert_same(&source, &path.display().to_string());
    }
}

#[test]
fn broken_variants_parse_as_a_whole_file_does() {
    let files = model_files();
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut variants = 0;
    for path in files.iter().step_by(2) {
        let source = std::fs::read_to_string(path).expect("model file");
        let what = path.display().to_string();
        let boundaries: Vec<usize> = (0..=source.len())
            .filter(|&i| source.is_char_boundary(i))
            .collect();
        for &end in boundaries.iter().step_by(boundaries.len() / 40 + 1) {
            assert_same(&source[..end], &format!("{what} cut at {end}"));
            variants += 1;
        }
        let mut bytes = source.into_bytes();
        for _ in 0..60 {
            let r = next();
            let at = (r as usize) % bytes.len().max(1);
            match r % 3 {
                0 if !bytes.is_empty() => bytes[at] = b"{}();.:=\"/* x1"[(r >> 40) as usize % 14],
                1 if !bytes.is_empty() => {
                    bytes.remove(at);
                }
                _ => bytes.insert(at.min(bytes.len()), b"{}();,\"/*"[(r >> 40) as usize % 9]),
            }
            let text = String::from_utf8_lossy(&bytes).into_owned();
            assert_same(&text, &format!("{what} edited"));
            variants += 1;
        }
    }
    assert!(variants > 10_000, "only {variants} variants");
}
