//! One file seen by an editor, with the files it imports: parsed (with recovery, so a file
//! with syntax errors still has the items that parse), its symbols collected, and names
//! resolved to the declarations they mean. Imports are followed by the compiler's own
//! [`Files::load`], so the editor sees the files `emtm check` compiles, under the same names
//! (`<std.mechanics>` for a library module).

use super::symbols::{FileSymbols, Symbol, SymbolKind};
use crate::diag::{Diagnostics, SourceMap};
use crate::resolve::{self, FileLoader, Files};

/// One analysed file.
#[derive(Debug)]
pub struct AnalysedFile {
    /// The name the file goes by: the path given for the root, the loader's name for an
    /// import, `<std.NAME>` for a library module, as in the compiler's diagnostics.
    pub name: String,
    /// The library module this file is (`std.mechanics`), if it is one.
    pub library: Option<String>,
    pub source: String,
    pub ast: crate::ast::File,
    pub symbols: FileSymbols,
}

/// A root file and everything it imports; the root is `files[0]`, the others follow in the
/// order they were found.
#[derive(Debug)]
pub struct Analysis {
    pub files: Vec<AnalysedFile>,
}

/// A declaration: file index and symbol index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SymbolRef {
    pub file: usize,
    pub symbol: usize,
}

impl Analysis {
    /// Analyse `source` (named `name`) and, through `loader`, the files it imports.
    pub fn new(name: &str, source: &str, loader: &dyn FileLoader) -> Analysis {
        let mut sources = SourceMap::default();
        let root = sources.add(name, source);
        // Problems with imports are the check's to report; here they only leave files out.
        let mut parsed =
            Files::load(&mut sources, root, loader, &mut Diagnostics::default()).parsed;
        // By file id, so that `files[i]` is the file the spans tagged `FileId(i)` point into.
        parsed.sort_by_key(|(id, _)| *id);
        let files = parsed
            .into_iter()
            .map(|(id, ast)| {
                let file = sources.get(id);
                let symbols = FileSymbols::new(&ast, &file.text);
                AnalysedFile {
                    name: file.name.clone(),
                    library: resolve::library_module(&file.name).map(str::to_owned),
                    source: file.text.clone(),
                    ast,
                    symbols,
                }
            })
            .collect();
        Analysis { files }
    }

    pub fn root(&self) -> &AnalysedFile {
        &self.files[0]
    }

    pub fn symbol(&self, r: SymbolRef) -> &Symbol {
        &self.files[r.file].symbols.symbols[r.symbol]
    }

    /// Top-level declarations named `name` of one of `kinds`, root file first.
    pub fn top_level(&self, name: &str, kinds: &[SymbolKind]) -> Option<SymbolRef> {
        self.files.iter().enumerate().find_map(|(file, f)| {
            f.symbols
                .children(None)
                .find(|(_, s)| s.name == name && kinds.contains(&s.kind))
                .map(|(symbol, _)| SymbolRef { file, symbol })
        })
    }

    /// The component an instance's component path names (`SpringDamper`,
    /// `std.mechanics.SpringDamper`): a qualified name in its library module, as the compiler
    /// has it, else by its last segment in any file.
    pub fn component(&self, path: &str) -> Option<SymbolRef> {
        let (module, name) = path.rsplit_once('.').unwrap_or(("", path));
        let in_module = self.files.iter().enumerate().find_map(|(file, f)| {
            if f.library.as_deref() != Some(module) {
                return None;
            }
            f.symbols
                .children(None)
                .find(|(_, s)| s.name == name && s.kind == SymbolKind::Component)
                .map(|(symbol, _)| SymbolRef { file, symbol })
        });
        in_module.or_else(|| self.top_level(name, &[SymbolKind::Component]))
    }

    /// Every enum variant named `name`.
    pub fn variant(&self, name: &str) -> Option<SymbolRef> {
        self.files.iter().enumerate().find_map(|(file, f)| {
            f.symbols
                .symbols
                .iter()
                .position(|s| s.kind == SymbolKind::Variant && s.name == name)
                .map(|symbol| SymbolRef { file, symbol })
        })
    }

    /// The members reachable as `NAME.member` from symbol `r`: a body's markers, the world's
    /// markers, an instance's parameters and items.
    pub fn members(&self, r: SymbolRef) -> Vec<SymbolRef> {
        let symbol = self.symbol(r);
        let in_file = |file: usize, parent: usize| -> Vec<SymbolRef> {
            self.files[file]
                .symbols
                .scope(parent)
                .map(|(symbol, _)| SymbolRef { file, symbol })
                .collect()
        };
        match symbol.kind {
            SymbolKind::Body | SymbolKind::World => self.files[r.file]
                .symbols
                .children(Some(r.symbol))
                .map(|(symbol, _)| SymbolRef {
                    file: r.file,
                    symbol,
                })
                .collect(),
            SymbolKind::Instance => {
                match symbol.detail.as_deref().and_then(|c| self.component(c)) {
                    Some(component) => in_file(component.file, component.symbol),
                    None => Vec::new(),
                }
            }
            _ => Vec::new(),
        }
    }

    /// The world blocks' markers of the model or component `container` in `file`.
    pub(super) fn world_markers(&self, file: usize, container: usize) -> Vec<SymbolRef> {
        let symbols = &self.files[file].symbols;
        symbols
            .children(Some(container))
            .filter(|(_, s)| s.kind == SymbolKind::World)
            .flat_map(|(world, _)| {
                symbols
                    .children(Some(world))
                    .map(|(i, _)| i)
                    .collect::<Vec<_>>()
            })
            .map(|symbol| SymbolRef { file, symbol })
            .collect()
    }

    /// What the dotted name `segments` means inside `container` of `file`, up to and
    /// including segment `upto`.
    pub fn resolve_path(
        &self,
        file: usize,
        container: Option<usize>,
        segments: &[&str],
        upto: usize,
    ) -> Option<SymbolRef> {
        let first = *segments.first()?;
        let symbols = &self.files[file].symbols;
        let mut current = if first == "world" {
            // `world.anchor`: the world block is the head; `world` alone is no declaration.
            if upto == 0 {
                return None;
            }
            let container = container?;
            let marker = self
                .world_markers(file, container)
                .into_iter()
                .find(|m| self.symbol(*m).name == segments[1])?;
            if upto == 1 {
                return Some(marker);
            }
            return None;
        } else {
            let local = container.and_then(|c| {
                symbols
                    .scope(c)
                    .find(|(_, s)| s.name == first)
                    .map(|(symbol, _)| SymbolRef { file, symbol })
            });
            local
                .or_else(|| self.variant(first))
                .or_else(|| {
                    self.top_level(
                        first,
                        &[SymbolKind::Component, SymbolKind::Enum, SymbolKind::Model],
                    )
                })
                .or_else(|| {
                    // A marker named on its own (`at = tip;` in a point mass): a marker of one
                    // of the container's bodies.
                    let c = container?;
                    symbols
                        .scope(c)
                        .filter(|(_, s)| s.kind == SymbolKind::Body)
                        .flat_map(|(body, _)| symbols.children(Some(body)))
                        .find(|(_, s)| s.name == first)
                        .map(|(symbol, _)| SymbolRef { file, symbol })
                })?
        };
        for segment in segments.iter().take(upto + 1).skip(1) {
            current = self
                .members(current)
                .into_iter()
                .find(|m| self.symbol(*m).name == *segment)?;
        }
        Some(current)
    }
}
