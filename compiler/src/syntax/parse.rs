//! The pest parser and the two entry points built on it.
//!
//! A whole-file parse either succeeds, and the tree is built from it, or stops at the first
//! syntax error. In that case the leading top-level items that do parse are parsed again one
//! by one and returned, so that tools still see the part of the file before the mistake.

use pest::Parser;
use pest_derive::Parser;

use super::brackets;
use super::build::Builder;
use super::errors;
use crate::ast;
use crate::diag::{Diagnostic, FileId, Span};

#[derive(Parser)]
#[grammar = "syntax/grammar.pest"]
pub(super) struct EmtmParser;

/// More nested brackets than this are rejected before pest sees the text: no real model comes
/// close, and it keeps parser recursion (and the stack it needs) bounded on hostile input.
pub(super) const MAX_BRACKET_NESTING: usize = 64;

pub(super) fn parse_file(file: FileId, source: &str) -> (ast::File, Vec<Diagnostic>) {
    let empty = ast::File { items: Vec::new() };
    if let Some(diagnostic) = nesting_diagnostic(file, source) {
        return (empty, vec![diagnostic]);
    }
    match EmtmParser::parse(Rule::file, source) {
        Ok(mut pairs) => {
            let mut builder = Builder::new(file, 0);
            let items = match pairs.next() {
                Some(file_pair) => builder.file(file_pair),
                None => Vec::new(),
            };
            (ast::File { items }, builder.finish())
        }
        Err(error) => {
            let syntax_error = errors::from_pest(file, source, &error);
            let error_offset = errors::offset(&error);
            let (items, mut diagnostics) = leading_items(file, source, error_offset);
            diagnostics.push(syntax_error);
            (ast::File { items }, diagnostics)
        }
    }
}

pub(super) fn parse_expression(file: FileId, source: &str) -> (Option<ast::Expr>, Vec<Diagnostic>) {
    if let Some(diagnostic) = nesting_diagnostic(file, source) {
        return (None, vec![diagnostic]);
    }
    match EmtmParser::parse(Rule::expression, source) {
        Ok(mut pairs) => {
            let mut builder = Builder::new(file, 0);
            let expr = pairs.next().and_then(|pair| builder.expression_entry(pair));
            (expr, builder.finish())
        }
        Err(error) => (None, vec![errors::from_pest(file, source, &error)]),
    }
}

/// Re-parse the top-level items that end before `error_offset`, one at a time.
fn leading_items(
    file: FileId,
    source: &str,
    error_offset: usize,
) -> (Vec<ast::TopItem>, Vec<Diagnostic>) {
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
        let mut builder = Builder::new(file, offset);
        items.extend(builder.leading_item(pair));
        diagnostics.extend(builder.finish());
        offset = end;
    }
    (items, diagnostics)
}

fn nesting_diagnostic(file: FileId, source: &str) -> Option<Diagnostic> {
    let offset = brackets::first_too_deep(source, MAX_BRACKET_NESTING)?;
    let end = offset + 1;
    Some(
        Diagnostic::error(
            "syntax-error",
            format!("brackets are nested more than {MAX_BRACKET_NESTING} levels deep"),
        )
        .primary(Span::new(file, offset, end), "too deeply nested")
        .help("split the expression with `let` bindings"),
    )
}
