//! Editor answers in files with syntax errors: the items that parse are analysed as in a file
//! without any.

use super::analysis::Analysis;
use super::symbols::SymbolKind;
use crate::resolve::NoFiles;

/// The diagnostics golden with a syntax error in each of five items.
const FIVE_ERRORS: &str = include_str!("../../../tests/diagnostics/syntax-error-five-items.emtm");

fn offset_of(source: &str, needle: &str) -> usize {
    let cursor = needle.find('|').expect("a `|` in the needle");
    let text = needle.replace('|', "");
    source.find(&text).expect("needle in the source") + cursor
}

fn symbol_names(analysis: &Analysis) -> Vec<&str> {
    analysis
        .root()
        .symbols
        .symbols
        .iter()
        .map(|s| s.name.as_str())
        .collect()
}

#[test]
fn hover_and_definition_work_in_the_valid_items_of_a_file_with_five_errors() {
    let analysis = Analysis::new("five.emtm", FIVE_ERRORS, &NoFiles);
    assert_eq!(
        symbol_names(&analysis),
        ["M", "a", "c", "x", "y", "Valve", "open", "shut"]
    );
    let text = super::hover(&analysis, offset_of(FIVE_ERRORS, "let c = |a * 2")).expect("hover");
    assert!(text.contains("param a = 1"), "{text}");
    let target = super::definition(&analysis, offset_of(FIVE_ERRORS, "output y = |x")).expect("x");
    let symbol = analysis.symbol(target);
    assert_eq!(
        (symbol.kind, symbol.name.as_str()),
        (SymbolKind::State, "x")
    );
    assert_eq!(
        symbol.name_span.start as usize,
        offset_of(FIVE_ERRORS, "state |x")
    );
    let target =
        super::definition(&analysis, offset_of(FIVE_ERRORS, "enum Va|lve")).expect("Valve");
    assert_eq!(analysis.symbol(target).kind, SymbolKind::Enum);
    // A name only a skipped item declared means nothing.
    assert_eq!(
        super::definition(&analysis, offset_of(FIVE_ERRORS, "param |b")),
        None
    );
}

#[test]
fn completion_inside_a_model_with_errors_offers_its_names() {
    let analysis = Analysis::new("five.emtm", FIVE_ERRORS, &NoFiles);
    let labels: Vec<String> =
        super::completions(&analysis, offset_of(FIVE_ERRORS, "output y = |x"))
            .into_iter()
            .map(|c| c.label)
            .collect();
    for name in ["a", "c", "x", "sin", "pi"] {
        assert!(labels.iter().any(|l| l == name), "{name}: {labels:?}");
    }
}

#[test]
fn a_statement_being_typed_leaves_the_others_analysed() {
    let names = |source: &str| -> Vec<String> {
        let analysis = Analysis::new("m.emtm", source, &NoFiles);
        symbol_names(&analysis)
            .iter()
            .map(|s| (*s).to_owned())
            .collect()
    };
    let source = "model M {\n    param a = 1;\n    param b = ;\n    param c = 2;\n}\n";
    assert_eq!(names(source), ["M", "a", "c"]);
    let source =
        "model M {\n    param a = 1;\n    param b = a\n    param c = 2;\n    param d = 3;\n}\n";
    assert_eq!(names(source), ["M", "a", "c", "d"]);
    // An unfinished file: the model runs to the end, where the cursor is.
    let source = "model M {\n    param a = 1;\n    body b {\n        mass = 1 kg;\n";
    assert_eq!(names(source), ["M", "a"]);
    let analysis = Analysis::new("m.emtm", source, &NoFiles);
    let labels: Vec<String> = super::completions(&analysis, source.len())
        .into_iter()
        .map(|c| c.label)
        .collect();
    assert!(labels.iter().any(|l| l == "sampling"), "{labels:?}");
}
