//! Parsing: `grammar.pest` and its conversion into the owned [`crate::ast`].
//!
//! [`parse`] never fails and never panics: it always returns a [`ast::File`] (empty or partial
//! when the text has a syntax error) together with the diagnostics found. pest stops at the
//! first syntax error, so there is at most one `syntax-error` from the grammar; problems found
//! while building the tree (a number that overflows, chained comparisons) are reported
//! alongside. pest's types stay inside this module.
//!
//! The module is split by job: `parse` drives pest and recovers a partial file, `build` turns
//! items into the AST, `expr` does expressions and units, `errors` turns pest errors into
//! readable diagnostics, `brackets` pre-checks nesting, and [`print`](mod@print) writes the AST as text
//! for golden tests.

mod brackets;
mod build;
mod errors;
mod expr;
mod parse;
pub mod print;

#[cfg(test)]
mod pieces_tests;
#[cfg(test)]
mod tests;

use crate::ast;
use crate::diag::{Diagnostic, FileId};

/// Parse one `.emtm` file. Spans in the result and in the diagnostics are byte offsets into
/// `source`, tagged with `file`.
pub fn parse(file: FileId, source: &str) -> (ast::File, Vec<Diagnostic>) {
    parse::parse_file(file, source)
}

/// Parse a lone expression, such as `2 kN*m * sin(time / 1 s)`; whitespace and comments may
/// surround it. Returns `None` (with at least one diagnostic) when the text is not exactly one
/// expression.
pub fn parse_expression(file: FileId, source: &str) -> (Option<ast::Expr>, Vec<Diagnostic>) {
    parse::parse_expression(file, source)
}
