//! The open documents: the latest text of each, nothing older.
//!
//! Each document is shared behind an [`Arc`], so that a check running in the background holds
//! a snapshot of every open text (a map of pointers, cheap to take) while edits go on.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use emtm_compiler::ide::lines::{LineIndex, Position};
use emtm_compiler::resolve::FileLoader;
use lsp_types::{TextDocumentContentChangeEvent, Uri};

use super::uri;

#[derive(Clone)]
pub struct Document {
    pub text: String,
    pub version: i32,
    /// The file's path, for `file://` documents.
    pub path: Option<PathBuf>,
}

#[derive(Clone, Default)]
pub struct Documents {
    open: HashMap<Uri, Arc<Document>>,
}

impl Documents {
    pub fn open(&mut self, uri: Uri, text: String, version: i32) {
        let path = uri::to_path(&uri).map(|p| uri::normalize(&p));
        self.open.insert(
            uri,
            Arc::new(Document {
                text,
                version,
                path,
            }),
        );
    }

    /// Apply edits: whole-text replacements (what the server asks for) or, should a client
    /// send them, ranged edits.
    pub fn change(
        &mut self,
        uri: &Uri,
        version: i32,
        changes: Vec<TextDocumentContentChangeEvent>,
    ) {
        let Some(shared) = self.open.get_mut(uri) else {
            return;
        };
        for change in changes {
            match change.range {
                // A new text: the old one is left to any snapshot that still reads it.
                None => {
                    *shared = Arc::new(Document {
                        text: change.text,
                        version,
                        path: shared.path.clone(),
                    });
                }
                Some(range) => {
                    let document = Arc::make_mut(shared);
                    let index = LineIndex::new(&document.text);
                    let position = |p: lsp_types::Position| Position {
                        line: p.line,
                        character: p.character,
                    };
                    let start = index.offset(&document.text, position(range.start));
                    let end = index.offset(&document.text, position(range.end)).max(start);
                    document.text.replace_range(start..end, &change.text);
                }
            }
        }
        if shared.version != version {
            Arc::make_mut(shared).version = version;
        }
    }

    pub fn close(&mut self, uri: &Uri) {
        self.open.remove(uri);
    }

    pub fn get(&self, uri: &Uri) -> Option<&Document> {
        self.open.get(uri).map(Arc::as_ref)
    }

    pub fn uris(&self) -> Vec<Uri> {
        self.open.keys().cloned().collect()
    }

    fn by_path(&self, path: &Path) -> Option<&Document> {
        self.open
            .values()
            .map(Arc::as_ref)
            .find(|d| d.path.as_deref() == Some(path))
    }
}

/// Loads `use "file";` imports relative to the importing file, preferring the text of an open
/// document over the file on disk.
pub struct OverlayLoader<'d> {
    pub documents: &'d Documents,
}

impl FileLoader for OverlayLoader<'_> {
    fn load(&self, importer: &str, path: &str) -> Result<(String, String), String> {
        let base = Path::new(importer).parent().unwrap_or(Path::new("."));
        let full = uri::normalize(&base.join(path));
        let name = full.display().to_string();
        if let Some(document) = self.documents.by_path(&full) {
            return Ok((name, document.text.clone()));
        }
        crate::load::read_text(&full).map(|text| (name, text))
    }
}
