//! One file seen by an editor, with the files it imports: parsed tolerantly, its symbols
//! collected, and names resolved to the declarations they mean.

use super::recover::parse_tolerant;
use super::symbols::{FileSymbols, Symbol, SymbolKind};
use crate::ast;
use crate::diag::FileId;
use crate::resolve::{FileLoader, stdlib};

/// At most this many files are followed through `use` (a guard against import cycles and
/// very large trees; each file is read once anyway).
const MAX_FILES: usize = 64;

/// One analysed file.
#[derive(Debug)]
pub struct AnalysedFile {
    /// The name the file goes by: the path given for the root, the loader's name for an import,
    /// `std.NAME` for a library module.
    pub name: String,
    /// Whether this is an embedded standard-library module.
    pub is_library: bool,
    pub source: String,
    pub ast: ast::File,
    pub symbols: FileSymbols,
}

/// A root file and everything it imports; the root is `files[0]`.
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
        let mut files = vec![analyse(name, false, source.to_owned(), 0)];
        let mut next = 0;
        while next < files.len() && files.len() < MAX_FILES {
            let imports: Vec<ast::UseTarget> = files[next]
                .ast
                .items
                .iter()
                .filter_map(|item| match item {
                    ast::TopItem::Use(u) => Some(u.target.clone()),
                    _ => None,
                })
                .collect();
            let importer = files[next].name.clone();
            for target in imports {
                let loaded = match &target {
                    ast::UseTarget::Library(path) => {
                        let name = path.dotted();
                        stdlib::source(&name).map(|text| (name, true, text.to_owned()))
                    }
                    ast::UseTarget::File { path, .. } => loader
                        .load(&importer, path)
                        .ok()
                        .map(|(name, text)| (name, false, text)),
                };
                let Some((name, is_library, text)) = loaded else {
                    continue;
                };
                if files.iter().any(|f| f.name == name) || files.len() >= MAX_FILES {
                    continue;
                }
                let id = files.len();
                files.push(analyse(&name, is_library, text, id));
            }
            next += 1;
        }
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
    /// `std.mechanics.SpringDamper`).
    pub fn component(&self, path: &str) -> Option<SymbolRef> {
        let name = path.rsplit('.').next().unwrap_or(path);
        self.top_level(name, &[SymbolKind::Component])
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

fn analyse(name: &str, is_library: bool, source: String, id: usize) -> AnalysedFile {
    let ast = parse_tolerant(FileId(id as u32), &source);
    let symbols = FileSymbols::new(&ast, &source);
    AnalysedFile {
        name: name.to_owned(),
        is_library,
        source,
        ast,
        symbols,
    }
}
