//! `emtm fmt` on any text that parses: the result parses to the same tree (spans aside), keeps
//! every comment, and formats to itself.

#![no_main]

use emtm_compiler::diag::{Diagnostic, FileId};
use emtm_compiler::format::{FormatError, comments, format_source};
use emtm_compiler::syntax::{self, print};
use emtm_fuzz::{MAX_SOURCE_BYTES, source_text};
use libfuzzer_sys::fuzz_target;

fn tree(source: &str) -> (String, bool) {
    let (file, diagnostics) = syntax::parse(FileId(0), source);
    let has_errors = diagnostics.iter().any(Diagnostic::is_error);
    (print::file(&file, print::Spans::Hide), has_errors)
}

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_SOURCE_BYTES {
        return;
    }
    let source = source_text(data);
    let once = match format_source(&source) {
        Ok(text) => text,
        Err(FormatError::Syntax(diagnostics)) => {
            assert!(
                diagnostics.iter().any(Diagnostic::is_error),
                "refused as a syntax error without an error"
            );
            return;
        }
        Err(FormatError::Unsafe(why)) => panic!("the formatter refused its own output: {why}"),
    };
    let (before, _) = tree(&source);
    let (after, after_has_errors) = tree(&once);
    assert!(!after_has_errors, "the formatted text does not parse");
    assert_eq!(before, after, "formatting changed the tree");
    let texts = |text: &str| -> Vec<String> {
        comments::scan(text)
            .iter()
            .map(|c| c.text(text).trim_end().to_owned())
            .collect()
    };
    assert_eq!(texts(&source), texts(&once), "formatting lost a comment");
    match format_source(&once) {
        Ok(twice) => assert_eq!(once, twice, "formatting is not idempotent"),
        Err(FormatError::Syntax(_)) => panic!("the formatted text does not parse"),
        Err(FormatError::Unsafe(why)) => panic!("the formatted text cannot be formatted: {why}"),
    }
});
