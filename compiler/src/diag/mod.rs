//! Diagnostics: every stage collects these instead of stopping at the first problem.
//!
//! A diagnostic has a stable [`Code`] (its kebab-case text is documented in
//! `spec/diagnostics.md`; the code fixes the severity), a short lowercase message, labelled
//! source spans, notes and an optional help line. Rendering to text lives in [`render`];
//! nothing else in the compiler knows codespan-reporting.

mod code;
pub mod render;
pub mod suggest;

pub use code::{Code, CodeInfo};

use std::fmt;

/// A source file known to the compiler, identified by its index in [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

/// A byte range in one source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Span {
        Span {
            file,
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both (they must be in the same file to make sense).
    pub fn to(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Warning,
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
    /// The primary label marks where the problem is; secondary labels give context.
    pub primary: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    pub labels: Vec<Label>,
    pub notes: Vec<String>,
    pub help: Option<String>,
}

impl Diagnostic {
    /// A diagnostic of `code`, with the severity its code has.
    pub fn new(code: Code, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            code,
            severity: code.severity(),
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
            help: None,
        }
    }

    #[must_use]
    /// `duplicate-definition`: `what` (e.g. "model `A`") is defined at `again` after `first`.
    pub fn duplicate(what: &str, again: Span, first: Span) -> Diagnostic {
        Diagnostic::new(
            Code::DuplicateDefinition,
            format!("{what} is defined twice"),
        )
        .primary(again, "defined again here")
        .secondary(first, "first defined here")
    }

    pub fn primary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: true,
        });
        self
    }

    #[must_use]
    pub fn secondary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: false,
        });
        self
    }

    #[must_use]
    pub fn note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    #[must_use]
    pub fn help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// An accumulating list of diagnostics, passed by `&mut` through the stages.
#[derive(Clone, Debug, Default)]
#[must_use]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.items.push(diagnostic);
    }

    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_error()).count()
    }

    pub fn extend(&mut self, other: Diagnostics) {
        self.items.extend(other.items);
    }
}

/// The diagnostics in the order a reader wants them: by file and line of their primary label
/// (those without a location first), and within one line in the order the stages found them,
/// which puts a cause before the errors that follow from it; exact duplicates (the same
/// problem reached twice, e.g. through two instances of one component) are shown once.
/// `line_of` gives the line of a span's start.
pub fn in_source_order(items: &[Diagnostic], line_of: impl Fn(Span) -> usize) -> Vec<&Diagnostic> {
    let location = |d: &Diagnostic| {
        d.labels
            .iter()
            .find(|label| label.primary)
            .or_else(|| d.labels.first())
            .map(|label| (label.span.file, line_of(label.span)))
    };
    let mut keyed: Vec<(Option<(FileId, usize)>, &Diagnostic)> =
        items.iter().map(|d| (location(d), d)).collect();
    // Stable, so diagnostics on one line keep their discovery order.
    keyed.sort_by_key(|(key, _)| *key);
    let mut order: Vec<&Diagnostic> = keyed.into_iter().map(|(_, d)| d).collect();
    order.dedup_by(|later, earlier| later == earlier);
    order
}

/// The source files of one compilation: the root file, its imports and the stdlib.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    /// Where the lines start, found on first use: diagnostics convert many offsets, and a
    /// scan from the start of the file for each made long files quadratic.
    lines: std::sync::OnceLock<LineIndex>,
}

/// The start of every line of a text, and whether the line is ASCII (where a column is a
/// byte count and needs no scan).
#[derive(Clone, Debug)]
struct LineIndex {
    starts: Vec<usize>,
    ascii: Vec<bool>,
}

impl LineIndex {
    fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        let mut ascii = Vec::new();
        let mut line_is_ascii = true;
        for (index, byte) in text.bytes().enumerate() {
            if byte == b'\n' {
                starts.push(index + 1);
                ascii.push(line_is_ascii);
                line_is_ascii = true;
            } else if !byte.is_ascii() {
                line_is_ascii = false;
            }
        }
        ascii.push(line_is_ascii);
        LineIndex { starts, ascii }
    }
}

impl SourceMap {
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        self.files.push(SourceFile {
            name: name.into(),
            text: text.into(),
            lines: std::sync::OnceLock::new(),
        });
        FileId((self.files.len() - 1) as u32)
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f))
    }

    /// Find a file by the name it was added under.
    pub fn find(&self, name: &str) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.name == name)
            .map(|i| FileId(i as u32))
    }

    /// One-based line and column of a byte offset, counting columns in characters.
    pub fn line_col(&self, file: FileId, offset: u32) -> (usize, usize) {
        let source = self.get(file);
        let text = &source.text;
        let offset = (offset as usize).min(text.len());
        let lines = source.lines.get_or_init(|| LineIndex::new(text));
        // The line holding `offset`: the last start at or before it.
        let line = lines.starts.partition_point(|&start| start <= offset) - 1;
        let line_start = lines.starts[line];
        let col = if lines.ascii[line] {
            offset - line_start + 1
        } else {
            text.get(line_start..offset)
                .map_or(offset - line_start, |before| before.chars().count())
                + 1
        };
        (line + 1, col)
    }
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}
