//! Diagnostics for an open document: the compiler run exactly as `emtm check` runs it
//! (`pipeline::check`, the one function both report with), with open documents standing in
//! for the files they show.

use emtm_compiler::diag::{self, Code, FileId, SourceMap, Span};
use emtm_compiler::ide::lines::LineIndex;
use emtm_compiler::pipeline::{self, CompileOptions, Timings};
use emtm_compiler::resolve::stdlib;
use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, InlayHint, InlayHintKind,
    InlayHintLabel, Location, NumberOrString, Position, Range, Uri,
};

use super::documents::{Documents, OverlayLoader};
use super::uri;

/// The name a document is compiled under: its path for a file, else its URI.
pub fn source_name(uri: &Uri) -> String {
    match uri::to_path(uri) {
        Some(path) => uri::normalize(&path).display().to_string(),
        None => uri.as_str().to_owned(),
    }
}

/// What checking a document gives the editor.
pub struct Report {
    pub diagnostics: Vec<Diagnostic>,
    /// The names of the local files the check read (the document's own among them), so that
    /// an edit of one of them re-checks it.
    pub reads: Vec<String>,
    /// The unit of each declaration of the document written without one, after its name.
    pub hints: Vec<InlayHint>,
}

/// Check document `uri` with text `text`.
pub fn check(uri: &Uri, text: &str, documents: &Documents) -> Report {
    let mut sources = SourceMap::default();
    let root = sources.add(source_name(uri), text);
    let loader = OverlayLoader { documents };
    // The function `emtm check` reports with, with its default options.
    let checked = pipeline::check(
        &mut sources,
        root,
        &loader,
        &CompileOptions::default(),
        &mut Timings::default(),
    );
    // Line starts of every file, once: finding a line by scanning the text from its start, for
    // each of thousands of diagnostics in a large file, would cost more than the check.
    let indexes: Vec<LineIndex> = sources
        .files()
        .map(|(_, file)| LineIndex::new(&file.text))
        .collect();
    let mut converter = Converter {
        sources: &sources,
        root,
        root_uri: uri,
        indexes: &indexes,
    };
    let diagnostics = checked
        .diagnostics
        .items
        .iter()
        .filter(|d| shown_in_editor(d))
        .map(|d| converter.diagnostic(d))
        .collect();
    let reads = sources
        .files()
        .map(|(_, file)| file.name.clone())
        .filter(|name| emtm_compiler::resolve::library_module(name).is_none())
        .collect();
    let hints = checked
        .inferred
        .iter()
        .filter(|found| found.name.file == root && !found.dim.is_dimensionless())
        .map(|found| {
            let end = converter.range(found.name).end;
            InlayHint {
                position: end,
                label: InlayHintLabel::String(format!(
                    ": {}",
                    emtm_compiler::ide::hover::si_unit(found.dim)
                )),
                kind: Some(InlayHintKind::TYPE),
                text_edits: None,
                tooltip: None,
                padding_left: None,
                padding_right: None,
                data: None,
            }
        })
        .collect();
    Report {
        diagnostics,
        reads,
        hints,
    }
}

/// Whether an editor shows a diagnostic of `emtm check`: all but `no-model`, since a file of
/// components alone is a library, not a mistake, in an editor.
pub fn shown_in_editor(d: &diag::Diagnostic) -> bool {
    d.code != Code::NoModel
}

/// One-based line and column of a span's start; an offset off a character boundary or past
/// the end (a stale span) is moved back onto the text.
fn line_col(sources: &SourceMap, span: Span) -> (usize, usize) {
    if (span.file.0 as usize) >= sources.files().count() {
        return (0, 0);
    }
    let text = &sources.get(span.file).text;
    let offset = emtm_compiler::ide::lines::floor_char_boundary(text, span.start as usize);
    sources.line_col(span.file, offset as u32)
}

struct Converter<'a> {
    sources: &'a SourceMap,
    root: FileId,
    root_uri: &'a Uri,
    /// Line starts by file id.
    indexes: &'a [LineIndex],
}

impl Converter<'_> {
    /// `span` must lie in a known file (see [`Converter::known`]).
    fn range(&mut self, span: Span) -> Range {
        let text = &self.sources.get(span.file).text;
        let index = &self.indexes[span.file.0 as usize];
        let position = |offset: u32| {
            let p = index.position(text, offset as usize);
            Position::new(p.line, p.character)
        };
        Range::new(position(span.start), position(span.end.max(span.start)))
    }

    fn uri_of(&self, file: FileId) -> Option<Uri> {
        if file == self.root {
            return Some(self.root_uri.clone());
        }
        let source = self.sources.get(file);
        let name = &source.name;
        if let Some(module) = emtm_compiler::resolve::library_module(name) {
            let text = stdlib::source(module)?;
            return uri::from_path(&uri::library_file(module, text)?);
        }
        uri::from_path(std::path::Path::new(name))
    }

    fn known(&self, span: Span) -> bool {
        (span.file.0 as usize) < self.sources.files().count()
    }

    fn diagnostic(&mut self, d: &diag::Diagnostic) -> Diagnostic {
        let primary = d
            .labels
            .iter()
            .find(|l| l.primary)
            .or_else(|| d.labels.first())
            .filter(|l| self.known(l.span));
        let mut message = d.message.clone();
        let mut related = Vec::new();
        // A suggestion for a name or unit in this document: the quick fix's edit
        // (`edits.rs`). A suggestion with a note is not the same quantity spelt right
        // (`5 kgf` is not `5 N`, `20 degC` not `20 K`, `mWh` not `MWh`): it is shown, never
        // offered as a one-click edit.
        let data = match (primary, &d.help) {
            (Some(label), Some(help)) if label.span.file == self.root && d.notes.is_empty() => {
                let text = &self.sources.get(label.span.file).text;
                let before = text.get(..label.span.start as usize).unwrap_or("");
                text.get(label.span.start as usize..label.span.end as usize)
                    .and_then(|written| super::edits::suggestion_data(help, written, before))
            }
            _ => None,
        };
        let range = match primary {
            Some(label) if label.span.file == self.root => {
                if !label.message.is_empty() {
                    message.push_str(&format!("\n{}", label.message));
                }
                self.range(label.span)
            }
            Some(label) => {
                // The problem is in an imported file: say where, and link to it.
                let (line, column) = line_col(self.sources, label.span);
                let name = &self.sources.get(label.span.file).name;
                message = format!("{name}:{line}:{column}: {message}");
                let range = self.range(label.span);
                if let Some(uri) = self.uri_of(label.span.file) {
                    related.push(DiagnosticRelatedInformation {
                        location: Location::new(uri, range),
                        message: label.message.clone(),
                    });
                }
                Range::default()
            }
            None => Range::default(),
        };
        for label in &d.labels {
            if Some(label) == primary || !self.known(label.span) {
                continue;
            }
            let range = self.range(label.span);
            if let Some(uri) = self.uri_of(label.span.file) {
                related.push(DiagnosticRelatedInformation {
                    location: Location::new(uri, range),
                    message: label.message.clone(),
                });
            }
        }
        for note in &d.notes {
            message.push_str(&format!("\nnote: {note}"));
        }
        if let Some(help) = &d.help {
            message.push_str(&format!("\nhelp: {help}"));
        }
        Diagnostic {
            range,
            severity: Some(match d.severity {
                diag::Severity::Error => DiagnosticSeverity::ERROR,
                diag::Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(d.code.as_str().to_owned())),
            source: Some("emtm".to_owned()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            data,
            ..Diagnostic::default()
        }
    }
}
