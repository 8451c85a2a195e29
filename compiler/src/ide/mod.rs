//! Language intelligence for editors: pure functions from source text to answers, used by
//! `emtm lsp` and testable without a protocol.
//!
//! [`Analysis`] parses a file with the compiler's parser, which recovers from syntax errors and
//! keeps every item that parses, follows its imports as the compiler does and collects its
//! declarations ([`symbols`]); [`hover`], [`definition`], [`references`] and
//! [`completion::completions`] answer questions at a byte offset of the root file. Positions in
//! editor coordinates are converted by [`lines`].

pub mod analysis;
pub mod completion;
pub mod docs;
pub mod hover;
pub mod lines;
pub mod names;
pub mod symbols;
pub mod walk;

#[cfg(test)]
mod broken_tests;
#[cfg(test)]
mod tests;

pub use analysis::{Analysis, SymbolRef};
pub use completion::{Completion, CompletionKind, completions};
pub use hover::hover;

use crate::ast;
use symbols::SymbolKind;

/// The declaration the name at byte `offset` of the root file refers to (a declaration's own
/// name refers to itself).
pub fn definition(analysis: &Analysis, offset: usize) -> Option<SymbolRef> {
    let root = analysis.root();
    if hover::unit_at(analysis, offset)
        .is_some_and(|w| w.unit.start as usize <= offset && offset <= w.unit.end as usize)
    {
        return None;
    }
    let at = names::name_at(&root.source, offset)?;
    if let Some(target) = instance_context(analysis, offset) {
        return Some(target);
    }
    let (start, end) = at.range();
    let own = root.symbols.symbols.iter().position(|s| {
        s.name_span.start as usize == start
            && s.name_span.end as usize == end
            && !matches!(s.kind, SymbolKind::World | SymbolKind::Timeline)
    });
    if let Some(symbol) = own {
        return Some(SymbolRef { file: 0, symbol });
    }
    let container = root.symbols.container_at(offset);
    analysis.resolve_path(0, container, &at.names(), at.index)
}

/// In an instance: its component's name, or an argument's name (the component's parameter).
fn instance_context(analysis: &Analysis, offset: usize) -> Option<SymbolRef> {
    let offset = offset as u32;
    let inside = |span: crate::diag::Span| span.start <= offset && offset <= span.end;
    for item in &analysis.root().ast.items {
        let items = match item {
            ast::TopItem::Model(m) => &m.items,
            ast::TopItem::Component(c) => &c.items,
            _ => continue,
        };
        for item in items {
            let ast::Item::Instance(instance) = item else {
                continue;
            };
            if !inside(instance.span) {
                continue;
            }
            let component = analysis.component(&instance.component.dotted());
            if inside(instance.component.span) {
                return component;
            }
            let argument = instance.args.iter().find(|a| inside(a.name.span))?;
            let component = component?;
            return analysis.files[component.file]
                .symbols
                .children(Some(component.symbol))
                .find(|(_, s)| s.kind == SymbolKind::ComponentParam && s.name == argument.name.name)
                .map(|(symbol, _)| SymbolRef {
                    file: component.file,
                    symbol,
                });
        }
    }
    None
}

/// Every place in the root file that names the same declaration as the name at `offset`,
/// as byte ranges, in order; the declaration itself when it is in the root file and
/// `include_declaration` is set.
pub fn references(
    analysis: &Analysis,
    offset: usize,
    include_declaration: bool,
) -> Vec<(usize, usize)> {
    let Some(target) = definition(analysis, offset) else {
        return Vec::new();
    };
    let declaration = analysis.symbol(target).name_span;
    let name = &analysis.symbol(target).name;
    let root = analysis.root();
    names::identifiers(&root.source)
        .into_iter()
        .filter(|(start, end)| &root.source[*start..*end] == name)
        .filter(|(start, _)| definition(analysis, *start) == Some(target))
        .filter(|(start, _)| {
            include_declaration || target.file != 0 || *start != declaration.start as usize
        })
        .collect()
}
