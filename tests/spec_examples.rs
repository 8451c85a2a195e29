//! Every ```` ```emtm ```` block of every `spec/*.md` chapter is compiled here, so the language
//! reference cannot drift from the compiler.
//!
//! Fence tags:
//! - ```` ```emtm ```` — a complete file that must compile without error diagnostics.
//! - ```` ```emtm,error-CODE ```` — a complete file that must fail with diagnostic `CODE`.
//! - ```` ```emtm,error ```` — a file that must fail with some error.
//! - anything else (```` ```text ````, ```` ```sh ````, ...) — not compiled.
//!
//! Chapters written as references of the whole language (`STRICT_CHAPTERS`) must use complete
//! models in every `emtm` block. Other chapters may show fragments under an `emtm` tag; those
//! blocks (they contain no `model `) are skipped and listed on standard error, so that they can
//! be retagged by the chapter's author. `syntax.md` promises only that its `emtm` blocks parse
//! (its own test, `spec_examples_parse`, checks that); here its blocks must parse and should
//! compile, and the ones that parse but do not compile are listed rather than failed.

use crate::common;

use std::path::{Path, PathBuf};

use emtm_compiler::diag::{Diagnostics, SourceMap};

/// Chapters in which every `emtm` block must be a complete, compiling file.
const STRICT_CHAPTERS: &[&str] = &["language.md", "cli.md", "README.md"];

/// Chapters whose `emtm` blocks are promised to parse, not to compile.
const PARSE_ONLY_CHAPTERS: &[&str] = &["syntax.md"];

/// What a fenced block claims about itself.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Expectation {
    Compiles,
    Fails,
    FailsWith(String),
}

/// One fenced `emtm` block of a Markdown file.
#[derive(Clone, Debug)]
struct Block {
    /// 1-based line of the opening fence.
    line: usize,
    expectation: Expectation,
    text: String,
}

/// The `emtm` blocks of a Markdown text, in order. Fences may be indented (inside lists); the
/// closing fence is the next line that is a bare run of backticks.
fn emtm_blocks(markdown: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<(usize, Option<Expectation>, Vec<&str>)> = None;
    for (index, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        match open.take() {
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some((index + 1, expectation(info.trim()), Vec::new()));
                }
            }
            Some((start, expect, mut body)) => {
                if trimmed.trim_end() == "```" {
                    if let Some(expectation) = expect {
                        blocks.push(Block {
                            line: start,
                            expectation,
                            text: body.join("\n"),
                        });
                    }
                } else {
                    // Indented fences indent their content the same way; the parser does not care.
                    body.push(line);
                    open = Some((start, expect, body));
                }
            }
        }
    }
    blocks
}

/// `emtm` → must compile; `emtm,error` → must fail; `emtm,error-CODE` → must fail with CODE;
/// anything else → `None`.
fn expectation(info: &str) -> Option<Expectation> {
    let mut parts = info.split(',').map(str::trim);
    if parts.next() != Some("emtm") {
        return None;
    }
    let mut expectation = Expectation::Compiles;
    for part in parts {
        if part == "error" {
            expectation = Expectation::Fails;
        } else if let Some(code) = part.strip_prefix("error-") {
            expectation = Expectation::FailsWith(code.to_string());
        }
    }
    Some(expectation)
}

/// Whether a text parses without any diagnostic.
fn parses_cleanly(text: &str) -> bool {
    let mut sources = SourceMap::default();
    let file = sources.add("block.emtm", text);
    let (_, diagnostics) = emtm_compiler::syntax::parse(file, text);
    diagnostics.is_empty()
}

/// Compile one block as the root file `name`; the rendered diagnostics and whether a system
/// came out.
fn compile(name: &str, text: &str) -> (Diagnostics, String, bool) {
    let compilation = common::compile_source(name, text, None, None);
    let rendered = compilation.rendered();
    (compilation.diags, rendered, compilation.system.is_some())
}

fn spec_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("spec")
}

/// Every `spec/*.md` file, sorted by name so failures are reported in a stable order.
fn chapters() -> Vec<PathBuf> {
    let dir = spec_dir();
    let entries =
        std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|ext| ext == "md"))
        .collect();
    paths.sort();
    paths
}

/// Check one block; a description of the failure, if any.
fn check_block(file_name: &str, block: &Block) -> Option<String> {
    let name = format!("spec/{file_name}:{}", block.line);
    let (diags, rendered, compiled) = compile(&name, &block.text);
    match &block.expectation {
        Expectation::Compiles => {
            if diags.has_errors() || !compiled {
                return Some(format!(
                    "spec/{file_name}, block at line {} should compile but does not:\n{rendered}",
                    block.line
                ));
            }
        }
        Expectation::Fails => {
            if !diags.has_errors() {
                return Some(format!(
                    "spec/{file_name}, block at line {} should fail but compiles cleanly",
                    block.line
                ));
            }
        }
        Expectation::FailsWith(code) => {
            let found = diags
                .items
                .iter()
                .any(|d| d.is_error() && d.code.as_str() == code);
            if !found {
                return Some(format!(
                    "spec/{file_name}, block at line {} should fail with `{code}`; diagnostics were:\n{}",
                    block.line,
                    if rendered.is_empty() {
                        "(none)"
                    } else {
                        &rendered
                    }
                ));
            }
        }
    }
    None
}

#[test]
fn every_emtm_block_in_the_spec_compiles_as_tagged() {
    let mut failures = Vec::new();
    let mut skipped = Vec::new();
    let mut parse_only = Vec::new();
    let mut checked = 0;
    for path in chapters() {
        let file_name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let markdown = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let strict = STRICT_CHAPTERS.contains(&file_name.as_str());
        let lenient = PARSE_ONLY_CHAPTERS.contains(&file_name.as_str());
        for block in emtm_blocks(&markdown) {
            if !block.text.contains("model ") {
                if strict {
                    failures.push(format!(
                        "spec/{file_name}, block at line {}: an `emtm` block must be a complete file with a model (tag fragments `text`)",
                        block.line
                    ));
                } else {
                    skipped.push(format!("spec/{file_name}:{}", block.line));
                }
                continue;
            }
            checked += 1;
            let Some(failure) = check_block(&file_name, &block) else {
                continue;
            };
            if lenient && block.expectation == Expectation::Compiles && parses_cleanly(&block.text)
            {
                parse_only.push(format!("spec/{file_name}:{}", block.line));
            } else {
                failures.push(failure);
            }
        }
    }
    if !skipped.is_empty() {
        eprintln!(
            "skipped {} `emtm` blocks without a model: {}",
            skipped.len(),
            skipped.join(", ")
        );
    }
    if !parse_only.is_empty() {
        eprintln!(
            "{} `emtm` blocks parse but do not compile: {}",
            parse_only.len(),
            parse_only.join(", ")
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} spec blocks failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

/// The language reference must keep its examples: a chapter that lost its fences (or a parser
/// that stopped finding them) would otherwise pass the test above vacuously.
#[test]
fn the_language_reference_has_compiling_and_failing_examples() {
    let path = spec_dir().join("language.md");
    let markdown = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let blocks = emtm_blocks(&markdown);
    let compiling = blocks
        .iter()
        .filter(|b| b.expectation == Expectation::Compiles)
        .count();
    let failing = blocks
        .iter()
        .filter(|b| matches!(b.expectation, Expectation::FailsWith(_)))
        .count();
    assert!(
        compiling >= 15,
        "expected at least 15 compiling examples, found {compiling}"
    );
    assert!(
        failing >= 2,
        "expected at least 2 error examples with a code, found {failing}"
    );
}

#[test]
fn fences_are_split_by_tag_and_closed_by_a_bare_fence() {
    let markdown = "text\n```emtm\nmodel A {}\n```\n```text\nmodel B\n```\n  ```emtm,error-unknown-name\n  model C { let a = b; }\n  ```\n```emtm-fragment\nx\n```\n```emtm,error\nmodel D {\n```\n";
    let blocks = emtm_blocks(markdown);
    assert_eq!(blocks.len(), 3, "{blocks:?}");
    assert_eq!(blocks[0].line, 2);
    assert_eq!(blocks[0].expectation, Expectation::Compiles);
    assert_eq!(blocks[0].text, "model A {}");
    assert_eq!(blocks[1].line, 8);
    assert_eq!(
        blocks[1].expectation,
        Expectation::FailsWith("unknown-name".to_string())
    );
    assert_eq!(blocks[1].text, "  model C { let a = b; }");
    assert_eq!(blocks[2].line, 14);
    assert_eq!(blocks[2].expectation, Expectation::Fails);
    assert_eq!(blocks[2].text, "model D {");
}

#[test]
fn an_error_block_fails_the_check_when_the_code_differs() {
    let block = Block {
        line: 1,
        expectation: Expectation::FailsWith("unit-mismatch".to_string()),
        text: "model A { let a = b; }".to_string(),
    };
    let failure = check_block("test.md", &block);
    assert!(
        failure
            .as_deref()
            .is_some_and(|f| f.contains("unknown-name")),
        "{failure:?}"
    );
    let good = Block {
        expectation: Expectation::FailsWith("unknown-name".to_string()),
        ..block
    };
    assert_eq!(check_block("test.md", &good), None);
}

/// `emtm fmt` is idempotent on every `emtm` block of the spec that parses, and keeps its
/// comments: the examples are what users copy, comments and all.
#[test]
fn every_spec_block_formats_idempotently() {
    use emtm_compiler::format::{FormatError, comments, format_source};
    let mut formatted = 0;
    for path in chapters() {
        let markdown = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        for block in emtm_blocks(&markdown) {
            let at = format!("{}:{}", path.display(), block.line);
            let once = match format_source(&block.text) {
                Ok(text) => text,
                Err(FormatError::Syntax(_)) => continue,
                Err(FormatError::Unsafe(why)) => panic!("{at}: {why}"),
            };
            let twice = format_source(&once).unwrap_or_else(|e| panic!("{at}: {e:?}"));
            assert_eq!(twice, once, "{at}: formatting is not idempotent");
            let texts = |text: &str| -> Vec<String> {
                comments::scan(text)
                    .iter()
                    .map(|c| c.text(text).trim_end().to_owned())
                    .collect()
            };
            assert_eq!(texts(&once), texts(&block.text), "{at}: comments changed");
            formatted += 1;
        }
    }
    eprintln!("{formatted} spec blocks formatted twice");
    assert!(formatted >= 30, "only {formatted} spec blocks formatted");
}
