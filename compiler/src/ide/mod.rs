//! Language intelligence for editors: pure functions from source text to answers, used by
//! `emtm lsp` and testable without a protocol.
//!
//! [`Analysis`] parses a file with the compiler's parser, which recovers from syntax errors and
//! keeps every item that parses, follows its imports as the compiler does and runs the
//! compiler's [`check`](crate::check) stage over them: names are bound once, as the compiler
//! binds them, and every answer reads that binding. [`hover`], [`definition`],
//! [`references`] and [`completion::completions`] answer questions at a byte offset of the
//! root file; [`symbols`] adds the text the outline and the hover show; [`tokens`] classifies
//! the names and units for highlighting, and [`rename`] checks a new name. Positions in editor
//! coordinates are converted by [`lines`].

pub mod analysis;
pub mod completion;
pub mod docs;
pub mod hover;
pub mod lines;
pub mod names;
pub mod rename;
pub mod symbols;
pub mod tokens;
pub mod walk;

#[cfg(test)]
mod bound_tests;
#[cfg(test)]
mod broken_tests;
#[cfg(test)]
mod tests;

pub use analysis::{Analysis, SymbolRef};
pub use completion::{Completion, CompletionKind, completions};
pub use hover::hover;

use crate::check::Occurrence;
use crate::diag::FileId;
use symbols::SymbolKind;

/// The checked name at byte `offset` of the root file: a declaration's own name, or a use
/// bound to one. Not the keyword of a `world` block or a timeline, and not inside a unit.
fn occurrence_at(analysis: &Analysis, offset: usize) -> Option<Occurrence> {
    if hover::unit_at(analysis, offset)
        .is_some_and(|w| w.unit.start as usize <= offset && offset <= w.unit.end as usize)
    {
        return None;
    }
    let offset = u32::try_from(offset).ok()?;
    let at = analysis.checked.at(FileId(0), offset)?;
    let kind = analysis.checked.decl(at.decl).kind;
    let keyword = matches!(kind, SymbolKind::World | SymbolKind::Timeline);
    (!keyword).then_some(at)
}

/// The declaration the name at byte `offset` of the root file refers to (a declaration's own
/// name refers to itself).
pub fn definition(analysis: &Analysis, offset: usize) -> Option<SymbolRef> {
    let at = occurrence_at(analysis, offset)?;
    analysis.symbol_of(at.decl)
}

/// A name's place: the file (an index into [`Analysis::files`]) and its byte range there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Place {
    pub file: usize,
    pub start: usize,
    pub end: usize,
}

/// Every place in the root file and the files it imports that names the same declaration
/// as the name at `offset`, by file and position; the declaration's own name first when
/// `include_declaration` is set.
pub fn references(analysis: &Analysis, offset: usize, include_declaration: bool) -> Vec<Place> {
    let Some(at) = occurrence_at(analysis, offset) else {
        return Vec::new();
    };
    references_to(analysis, at.decl, include_declaration)
}

/// Every use of declaration `decl`, and its own name when `include_declaration` is set.
pub fn references_to(
    analysis: &Analysis,
    decl: crate::check::DeclId,
    include_declaration: bool,
) -> Vec<Place> {
    let place = |span: crate::diag::Span| Place {
        file: span.file.0 as usize,
        start: span.start as usize,
        end: span.end as usize,
    };
    let mut places = Vec::new();
    if include_declaration {
        places.push(place(analysis.checked.decl(decl).name_span));
    }
    places.extend(analysis.checked.uses_of(decl).into_iter().map(place));
    places
}

/// The declaration of `analysis` in the file named `file` whose name starts at byte `start`:
/// the same declaration seen from another root file.
pub fn declaration_in(analysis: &Analysis, file: &str, start: u32) -> Option<crate::check::DeclId> {
    let index = analysis.files.iter().position(|f| f.name == file)?;
    let checked = &analysis.checked;
    checked
        .file_decls(FileId(index as u32))
        .map(crate::check::DeclId)
        .find(|&d| checked.decl(d).name_span.start == start)
}
