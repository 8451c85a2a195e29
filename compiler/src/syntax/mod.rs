//! Parsing: `grammar.pest` and its conversion into the owned [`crate::ast`].
//!
//! [`parse`] never fails and never panics: it always returns a [`ast::File`] together with the
//! diagnostics found. A syntax error costs the item or statement it is in and nothing else:
//! that piece is skipped to a synchronisation point (its `;`, its closing `}`, or the next
//! line that starts an item or an event) and parsing goes on, so one file gives the tree of every
//! item that parsed and every syntax error, each with its own span ([`ast::File::skipped`]
//! lists what was skipped). Problems found while building the tree (a number that overflows,
//! chained comparisons) are reported alongside. pest's types stay inside this module.
//!
//! The module is split by job: `parse` drives pest piece by piece, `recover` finds where to
//! resume after an error, `build` turns items into the AST, `expr` does expressions and
//! units, `errors` turns pest errors into readable diagnostics, `brackets` pre-checks
//! nesting, and [`print`](mod@print) writes the AST as text for golden tests.

mod brackets;
mod build;
mod errors;
mod expr;
mod parse;
pub mod print;
mod recover;

#[cfg(test)]
mod model_files;
#[cfg(test)]
mod pieces_tests;
#[cfg(test)]
mod recovery_tests;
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
