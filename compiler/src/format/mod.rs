//! `emtm fmt`: the one canonical layout of `.emtm` text.
//!
//! The formatter parses the file, writes the tree back in the canonical style and puts every
//! comment back where it was written ([`comments`] finds them, [`writer`] places them):
//! comments on lines of their own stay above the code that follows them, a comment after code
//! on the same line stays after it, and comments before a closing brace stay inside the
//! block. Numbers and units are written exactly as typed.
//!
//! The result is checked before it is returned: it must parse to the same tree (spans aside)
//! and keep every comment. A file that does not parse is refused with its diagnostics, so the
//! formatter never rewrites text it does not understand.

pub mod comments;
mod expr;
mod items;
mod writer;

use crate::ast;
use crate::diag::{Diagnostic, FileId};
use crate::syntax::{self, print};

/// Why a text was not formatted.
#[derive(Clone, Debug)]
pub enum FormatError {
    /// The text does not parse; these are the diagnostics, as `emtm check` reports them.
    Syntax(Vec<Diagnostic>),
    /// The formatted text would not mean the same as the input (a bug in the formatter); the
    /// input is left as it is.
    Unsafe(String),
}

/// The canonical form of `source`, which must parse without errors.
pub fn format_source(source: &str) -> Result<String, FormatError> {
    let file_id = FileId(0);
    let (file, diagnostics) = syntax::parse(file_id, source);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Err(FormatError::Syntax(diagnostics));
    }
    let formatted = format_file(source, &file);
    verify(source, &file, &formatted)?;
    Ok(formatted)
}

/// Write `file`, parsed from `source`, in the canonical style.
fn format_file(source: &str, file: &ast::File) -> String {
    let mut writer = writer::Writer::new(source, comments::scan(source));
    writer.file(file);
    writer.out
}

fn verify(source: &str, file: &ast::File, formatted: &str) -> Result<(), FormatError> {
    let (again, diagnostics) = syntax::parse(FileId(0), formatted);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Err(FormatError::Unsafe(
            "the formatted text does not parse".to_owned(),
        ));
    }
    if print::file(file, print::Spans::Hide) != print::file(&again, print::Spans::Hide) {
        return Err(FormatError::Unsafe(
            "the formatted text parses to a different model".to_owned(),
        ));
    }
    let texts = |text: &str| -> Vec<String> {
        comments::scan(text)
            .iter()
            .map(|c| c.text(text).trim_end().to_owned())
            .collect()
    };
    if texts(source) != texts(formatted) {
        return Err(FormatError::Unsafe(
            "the formatted text would lose or reorder a comment".to_owned(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
