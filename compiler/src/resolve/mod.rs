//! Resolving a compilation's files: the root file, the files and libraries it `use`s (and
//! theirs), and the table of components every model can instantiate.
//!
//! The compiler never touches the file system: local files come through a [`FileLoader`] the
//! caller provides, and the standard library is embedded ([`stdlib`]).

pub mod stdlib;

use std::collections::HashMap;

use crate::ast;
use crate::diag::{Code, Diagnostic, Diagnostics, FileId, SourceMap};

/// Components visible to a model, by name, from its own file and its imports.
pub type ComponentTable<'a> = HashMap<String, &'a ast::Component>;

/// Reads files named by `use "path";`. Paths are resolved relative to the importing file's name
/// by the loader, which returns the name to file the source under and its text.
pub trait FileLoader {
    fn load(&self, importer: &str, path: &str) -> Result<(String, String), String>;
}

/// A loader that finds nothing: for sources that do not import local files (the LSP's unsaved
/// buffers, tests).
pub struct NoFiles;

impl FileLoader for NoFiles {
    fn load(&self, _importer: &str, path: &str) -> Result<(String, String), String> {
        Err(format!("cannot read `{path}` here"))
    }
}

/// The name a library module's file goes by: `<std.mechanics>`, in diagnostics and in the
/// editor alike.
pub fn library_file_name(module: &str) -> String {
    format!("<{module}>")
}

/// The library module a file name stands for: `std.mechanics` for `<std.mechanics>`.
pub fn library_module(file_name: &str) -> Option<&str> {
    file_name.strip_prefix('<')?.strip_suffix('>')
}

/// Every parsed file of a compilation, root first.
#[derive(Debug, Default)]
pub struct Files {
    pub parsed: Vec<(FileId, ast::File)>,
}

impl Files {
    /// Parse `root` and everything it imports, transitively, each file once.
    pub fn load(
        sources: &mut SourceMap,
        root: FileId,
        loader: &dyn FileLoader,
        diags: &mut Diagnostics,
    ) -> Files {
        let mut files = Files::default();
        let mut queue = vec![root];
        let mut seen = vec![root];
        while let Some(file) = queue.pop() {
            let (parsed, parse_diags) = crate::syntax::parse(file, &sources.get(file).text);
            for d in parse_diags {
                diags.push(d);
            }
            for item in &parsed.items {
                let ast::TopItem::Use(u) = item else { continue };
                let importer = sources.get(file).name.clone();
                let loaded = match &u.target {
                    ast::UseTarget::Library(path) => {
                        let name = path.dotted();
                        match stdlib::source(&name) {
                            Some(text) => Ok((library_file_name(&name), text.to_string())),
                            None => Err(Diagnostic::new(
                                Code::UnknownLibrary,
                                format!("no library `{name}`"),
                            )
                            .primary(path.span, "not in the standard library")
                            .note(format!("available: {}", stdlib::names().join(", ")))),
                        }
                    }
                    ast::UseTarget::File { path, span } => {
                        loader.load(&importer, path).map_err(|e| {
                            Diagnostic::new(
                                Code::UnreadableImport,
                                format!("cannot import `{path}`"),
                            )
                            .primary(*span, e)
                        })
                    }
                };
                match loaded {
                    Ok((name, text)) => {
                        let id = match sources.find(&name) {
                            Some(id) => id,
                            None => sources.add(name, text),
                        };
                        if !seen.contains(&id) {
                            seen.push(id);
                            queue.push(id);
                        }
                    }
                    Err(d) => diags.push(d),
                }
            }
            files.parsed.push((file, parsed));
        }
        files
    }

    /// Whether a file skipped text at a syntax error.
    pub fn has_syntax_errors(&self) -> bool {
        self.parsed.iter().any(|(_, file)| !file.skipped.is_empty())
    }

    pub fn root(&self) -> &ast::File {
        &self.parsed[0].1
    }

    /// Components of every loaded file by name; a name defined twice is an error. Library
    /// components are also reachable by their qualified name (`std.mechanics.SpringDamper`).
    pub fn components(&self, sources: &SourceMap, diags: &mut Diagnostics) -> ComponentTable<'_> {
        let mut table: HashMap<String, &ast::Component> = HashMap::new();
        for (file_id, file) in &self.parsed {
            let file_name = &sources.get(*file_id).name;
            if let Some(library) = library_module(file_name) {
                for item in &file.items {
                    if let ast::TopItem::Component(c) = item {
                        table.insert(format!("{library}.{}", c.name.name), c);
                    }
                }
            }
            for item in &file.items {
                let ast::TopItem::Component(c) = item else {
                    continue;
                };
                if let Some(first) = table.get(&c.name.name) {
                    diags.push(Diagnostic::duplicate(
                        &format!("component `{}`", c.name.name),
                        c.name.span,
                        first.name.span,
                    ));
                    continue;
                }
                table.insert(c.name.name.clone(), c);
            }
        }
        table
    }

    /// Enumerations of every loaded file by name, in load order; a name defined twice, or a
    /// variant listed twice, is an error.
    pub fn enums(&self, diags: &mut Diagnostics) -> Vec<&ast::EnumDecl> {
        let mut enums: Vec<&ast::EnumDecl> = Vec::new();
        for (_, file) in &self.parsed {
            for item in &file.items {
                let ast::TopItem::Enum(decl) = item else {
                    continue;
                };
                if matches!(decl.name.name.as_str(), "int" | "bool") {
                    diags.push(
                        Diagnostic::new(
                            Code::ReservedName,
                            format!("an enum cannot be named `{}`", decl.name.name),
                        )
                        .primary(
                            decl.name.span,
                            "this is a built-in type of discrete variables",
                        )
                        .help("choose another name"),
                    );
                    continue;
                }
                if let Some(first) = enums.iter().find(|e| e.name.name == decl.name.name) {
                    diags.push(Diagnostic::duplicate(
                        &format!("enum `{}`", decl.name.name),
                        decl.name.span,
                        first.name.span,
                    ));
                    continue;
                }
                // The first declaration of each variant name, in one pass (enums may be long).
                let mut first_of: HashMap<&str, &ast::Ident> = HashMap::new();
                for variant in &decl.variants {
                    if let Some(first) = first_of.get(variant.name.as_str()) {
                        diags.push(Diagnostic::duplicate(
                            &format!("variant `{}`", variant.name),
                            variant.span,
                            first.span,
                        ));
                    } else {
                        first_of.insert(&variant.name, variant);
                    }
                }
                if decl.variants.is_empty() {
                    diags.push(
                        Diagnostic::new(
                            Code::EmptyEnum,
                            format!("enum `{}` has no variants", decl.name.name),
                        )
                        .primary(
                            decl.span,
                            "a discrete variable of this type could hold nothing",
                        )
                        .help("list its values: `enum Valve { lock, extend, retract }`"),
                    );
                    continue;
                }
                enums.push(decl);
            }
        }
        enums
    }

    /// The models of the root file.
    pub fn models(&self) -> Vec<&ast::Model> {
        self.root()
            .items
            .iter()
            .filter_map(|i| match i {
                ast::TopItem::Model(m) => Some(m),
                _ => None,
            })
            .collect()
    }
}
