//! One file seen by an editor, with the files it imports: parsed (with recovery, so a file
//! with syntax errors still has the items that parse), its names checked by the compiler's
//! own [`check`](crate::check) stage, and the symbols the outline shows. Imports are followed
//! by the compiler's own [`Files::load`], so the editor sees the files `emtm check` compiles,
//! under the same names (`<std.mechanics>` for a library module), and binds names as the
//! compiler does.

use super::symbols::{FileSymbols, Symbol, SymbolKind};
use crate::check::{Checked, DeclId};
use crate::diag::{Diagnostics, FileId, SourceMap};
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
    /// The checked names of all of them.
    pub checked: Checked,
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
        // Problems with imports, duplicate components and the like are the check's to
        // report; here they only leave files or declarations out.
        let mut quiet = Diagnostics::default();
        let files = Files::load(&mut sources, root, loader, &mut quiet);
        let checked = {
            let components = files.components(&sources, &mut quiet);
            crate::check::check(&files, &components)
        };
        let mut parsed = files.parsed;
        // By file id, so that `files[i]` is the file the spans tagged `FileId(i)` point into.
        parsed.sort_by_key(|(id, _)| *id);
        let files = parsed
            .into_iter()
            .map(|(id, ast)| {
                let file = sources.get(id);
                let range = checked.file_decls(id);
                let decls = &checked.decls[range.start as usize..range.end as usize];
                let symbols = FileSymbols::new(&ast, &file.text, decls, range.start);
                AnalysedFile {
                    name: file.name.clone(),
                    library: resolve::library_module(&file.name).map(str::to_owned),
                    source: file.text.clone(),
                    ast,
                    symbols,
                }
            })
            .collect();
        Analysis { files, checked }
    }

    pub fn root(&self) -> &AnalysedFile {
        &self.files[0]
    }

    pub fn symbol(&self, r: SymbolRef) -> &Symbol {
        &self.files[r.file].symbols.symbols[r.symbol]
    }

    /// The symbol of a checked declaration.
    pub fn symbol_of(&self, decl: DeclId) -> Option<SymbolRef> {
        let file = self.checked.decl(decl).span.file;
        let start = self.checked.file_decls(file).start;
        let r = SymbolRef {
            file: file.0 as usize,
            symbol: (decl.0 - start) as usize,
        };
        let exists = self
            .files
            .get(r.file)
            .is_some_and(|f| r.symbol < f.symbols.symbols.len());
        exists.then_some(r)
    }

    /// The checked declaration of a symbol.
    pub fn decl_of(&self, r: SymbolRef) -> DeclId {
        let start = self.checked.file_decls(FileId(r.file as u32)).start;
        DeclId(start + r.symbol as u32)
    }

    /// The model or component of the root file whose text holds `offset`.
    pub fn container_at(&self, offset: usize) -> Option<DeclId> {
        self.checked.container_at(FileId(0), offset as u32)
    }

    /// The names visible inside model or component `container`, as the outline lists them:
    /// its parameters and items, and its timelines' events.
    pub fn scope(&self, container: DeclId) -> Vec<SymbolRef> {
        let checked = &self.checked;
        let file = checked.decl(container).span.file;
        checked
            .file_decls(file)
            .map(DeclId)
            .filter(|&d| {
                let decl = checked.decl(d);
                let in_timeline = || {
                    decl.parent
                        .and_then(|timeline| checked.decl(timeline).parent)
                        == Some(container)
                };
                match decl.kind {
                    SymbolKind::World | SymbolKind::Timeline => false,
                    SymbolKind::Event => in_timeline(),
                    _ => decl.parent == Some(container),
                }
            })
            .filter_map(|d| self.symbol_of(d))
            .collect()
    }

    /// The members reachable as `NAME.member` from declaration `decl`: a body's markers, an
    /// instance's component's names, an enum's variants.
    pub fn members(&self, decl: DeclId) -> Vec<SymbolRef> {
        let checked = &self.checked;
        match checked.decl(decl).kind {
            SymbolKind::Body | SymbolKind::World | SymbolKind::Enum => checked
                .children(decl)
                .filter_map(|d| self.symbol_of(d))
                .collect(),
            SymbolKind::Instance => match checked.component_of(decl) {
                Some(component) => self.scope(component),
                None => Vec::new(),
            },
            _ => Vec::new(),
        }
    }

    /// The markers of the world blocks of model or component `container`.
    pub fn world_markers(&self, container: DeclId) -> Vec<SymbolRef> {
        let checked = &self.checked;
        checked
            .children(container)
            .filter(|&d| checked.decl(d).kind == SymbolKind::World)
            .flat_map(|world| checked.children(world).collect::<Vec<_>>())
            .filter_map(|d| self.symbol_of(d))
            .collect()
    }
}
