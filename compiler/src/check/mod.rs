//! Checking a compilation's names: every declaration of the loaded files with what it is,
//! and every name use in their models and components bound to the declaration it means.
//!
//! The stage sits between [`crate::resolve`] (files, the component table) and
//! [`crate::lower`]: it reads the resolved syntax trees and produces [`Checked`], owned data
//! that borrows nothing: the declarations ([`decls`]), each model's and component's names
//! ([`scope`]), the bound uses, and an [`index`] from position to declaration for every
//! definition and every reference. Its one report is of names that bind to nothing
//! ([`unbound`]); what a name that binds means in its place (a variant out of its
//! enumeration's context, a point where a value is needed) is lowering's to judge, with the
//! types it knows. It runs on files with
//! syntax errors too (their items that parsed), so the editor answers from it while the text
//! is being typed.

mod bind;
pub mod decls;
pub mod index;
pub mod scope;
#[cfg(test)]
mod tests;
mod unbound;

use std::ops::Range;

use crate::ast;
use crate::diag::{FileId, Span};
use crate::resolve::{ComponentTable, Files};
pub use decls::{Decl, DeclId, DeclKind, Port, WrittenUnit};
pub use index::{Index, Occurrence};
pub use scope::Scope;
pub use unbound::Unbound;

/// A name use and the declaration it is bound to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reference {
    pub span: Span,
    pub decl: DeclId,
}

/// The checked names of a compilation.
#[derive(Debug, Default)]
pub struct Checked {
    /// Every declaration, file by file in load order, each file's in source order.
    pub decls: Vec<Decl>,
    /// Every bound name use, in the order the pass met them.
    pub references: Vec<Reference>,
    pub index: Index,
    /// Every name that binds to nothing, with the model or component it is written in.
    pub unbound: Vec<Unbound>,
    /// By file id: the range of that file's declarations.
    file_decls: Vec<Range<u32>>,
    tables: scope::Tables,
}

/// Check the names of every loaded file against the compiler's component table.
pub fn check(files: &Files, components: &ComponentTable<'_>) -> Checked {
    let parsed: Vec<(FileId, &ast::File)> = files.parsed.iter().map(|(id, f)| (*id, f)).collect();
    check_files(&parsed, components)
}

/// [`check`] over files given one by one (the editor keeps its own copies of the trees).
pub fn check_files(files: &[(FileId, &ast::File)], components: &ComponentTable<'_>) -> Checked {
    let mut decls = Vec::new();
    let mut file_decls: Vec<Range<u32>> = Vec::new();
    for (id, file) in files {
        let start = decls.len() as u32;
        decls::collect(file, &mut decls);
        let index = id.0 as usize;
        if file_decls.len() <= index {
            file_decls.resize(index + 1, 0..0);
        }
        file_decls[index] = start..decls.len() as u32;
    }
    let tables = scope::Tables::new(&decls, components);
    let mut binder = bind::Binder {
        decls: &decls,
        tables: &tables,
        refs: Vec::new(),
        unbound: Vec::new(),
    };
    for (id, file) in files {
        let range = file_decls[id.0 as usize].clone();
        let mut containers = range
            .map(DeclId)
            .filter(|d| decls[d.0 as usize].kind.is_container());
        for item in &file.items {
            match item {
                ast::TopItem::Model(m) => {
                    if let Some(c) = containers.next() {
                        binder.items(c, &m.items);
                    }
                }
                ast::TopItem::Component(k) => {
                    if let Some(c) = containers.next() {
                        binder.component(c, k);
                    }
                }
                ast::TopItem::Use(_) | ast::TopItem::Enum(_) => {}
            }
        }
    }
    let references = binder.refs;
    let unbound = binder.unbound;
    let definitions = decls.iter().enumerate().map(|(i, d)| Occurrence {
        span: d.name_span,
        decl: DeclId(i as u32),
        definition: true,
    });
    let uses = references.iter().map(|r| Occurrence {
        span: r.span,
        decl: r.decl,
        definition: false,
    });
    let index = Index::new(definitions.chain(uses));
    Checked {
        decls,
        references,
        index,
        unbound,
        file_decls,
        tables,
    }
}

impl Checked {
    pub fn decl(&self, id: DeclId) -> &Decl {
        &self.decls[id.0 as usize]
    }

    /// The declarations of `file`, in source order.
    pub fn file_decls(&self, file: FileId) -> Range<u32> {
        self.file_decls
            .get(file.0 as usize)
            .cloned()
            .unwrap_or(0..0)
    }

    /// The declaration the name at byte `offset` of `file` is or means.
    pub fn at(&self, file: FileId, offset: u32) -> Option<Occurrence> {
        self.index.at(file, offset)
    }

    /// Every use of `decl`, in every loaded file, by file and position.
    pub fn uses_of(&self, decl: DeclId) -> Vec<Span> {
        let mut spans: Vec<Span> = self
            .references
            .iter()
            .filter(|r| r.decl == decl)
            .map(|r| r.span)
            .collect();
        spans.sort_by_key(|s| (s.file, s.start));
        spans.dedup();
        spans
    }

    /// The names visible inside model or component `container`.
    pub fn scope(&self, container: DeclId) -> Option<&Scope> {
        self.tables.scope(container)
    }

    /// The component a component path names (`SpringDamper`, `std.mechanics.SpringDamper`),
    /// as the compiler's component table has it.
    pub fn component(&self, path: &str) -> Option<DeclId> {
        self.tables.components.get(path).copied()
    }

    /// The component an instance instantiates.
    pub fn component_of(&self, instance: DeclId) -> Option<DeclId> {
        let decl = self.decl(instance);
        if decl.kind != DeclKind::Instance {
            return None;
        }
        self.component(decl.type_name.as_deref()?)
    }

    /// The declarations whose parent is `parent`, in source order.
    pub fn children(&self, parent: DeclId) -> impl Iterator<Item = DeclId> + '_ {
        let file = self.decl(parent).span.file;
        self.file_decls(file)
            .map(DeclId)
            .filter(move |d| self.decl(*d).parent == Some(parent))
    }

    /// The model or component of `file` whose text holds `offset`.
    pub fn container_at(&self, file: FileId, offset: u32) -> Option<DeclId> {
        self.file_decls(file).map(DeclId).find(|&d| {
            let decl = self.decl(d);
            decl.kind.is_container() && decl.span.start <= offset && offset <= decl.span.end
        })
    }

    /// What a name use in `container` written as `path` binds to, segment by segment, as far
    /// as it binds (for text the parser has not made into a tree, such as a name being typed).
    pub fn resolve(&self, container: DeclId, path: &ast::Path) -> Vec<(Span, DeclId)> {
        let binder = bind::Binder {
            decls: &self.decls,
            tables: &self.tables,
            refs: Vec::new(),
            unbound: Vec::new(),
        };
        binder.resolve(container, path)
    }

    /// The model declared with its name at `name_span`.
    pub fn model(&self, name_span: Span) -> Option<DeclId> {
        let file = self.file_decls(name_span.file);
        file.map(DeclId).find(|&d| {
            let decl = self.decl(d);
            decl.kind == DeclKind::Model && decl.name_span == name_span
        })
    }

    /// The unknown names of model `model` and of every component it instantiates, directly or
    /// through other components, each once: what compiling the model reports of names.
    pub fn unbound_in(&self, model: DeclId) -> Vec<&crate::diag::Diagnostic> {
        let mut containers = vec![model];
        let mut next = 0;
        while let Some(&container) = containers.get(next) {
            next += 1;
            for child in self.children(container) {
                if let Some(component) = self.component_of(child)
                    && !containers.contains(&component)
                {
                    containers.push(component);
                }
            }
        }
        self.unbound
            .iter()
            .filter(|u| containers.contains(&u.container))
            .map(|u| &u.diagnostic)
            .collect()
    }

    /// Whether the check reported the name use at `span` as unknown.
    pub fn reported(&self, span: Span) -> bool {
        self.unbound
            .iter()
            .any(|u| u.diagnostic.labels.first().is_some_and(|l| l.span == span))
    }
}
