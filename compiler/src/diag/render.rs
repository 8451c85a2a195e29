//! Rendering diagnostics as text (the only user of codespan-reporting).
//!
//! [`render`] produces the rustc-style report with source snippets for people; [`render_short`]
//! produces `file:line:col: error[code]: message` one-liners for editors and scripts. Keeping
//! codespan-reporting behind this file means the rest of the compiler only knows
//! [`Diagnostic`], and the renderer could be swapped without touching any stage.
//!
//! A diagnostic is data produced by some stage, so it may carry a span that does not fit its
//! file (a stale offset, a stdlib span after an edit). Rendering never fails because of that:
//! spans are clamped into their file, and labels in files the [`SourceMap`] does not know are
//! turned into notes.

use std::ops::Range;

use codespan_reporting::diagnostic as codespan;
use codespan_reporting::files::{self, Files};
use codespan_reporting::term;
use codespan_reporting::term::termcolor::{Ansi, NoColor, WriteColor};

use super::{Diagnostic, FileId, Severity, SourceFile, SourceMap, Span};

/// All diagnostics in the rich format (codespan-reporting ends each with a blank line), with
/// ANSI colours when `color` is set.
pub fn render(diagnostics: &[Diagnostic], sources: &SourceMap, color: bool) -> String {
    let files = CodespanFiles::new(sources);
    let config = term::Config::default();
    let mut buffer = Vec::new();
    if color {
        let mut writer = Ansi::new(&mut buffer);
        emit_all(&mut writer, &config, &files, diagnostics);
    } else {
        let mut writer = NoColor::new(&mut buffer);
        emit_all(&mut writer, &config, &files, diagnostics);
    }
    String::from_utf8_lossy(&buffer).into_owned()
}

/// One line, `file:line:col: error[code]: message`, located at the primary label (or the first
/// label); without a usable label the location is left out. Lines and columns are one-based,
/// columns counted in characters.
pub fn render_short(diagnostic: &Diagnostic, sources: &SourceMap) -> String {
    let headline = format!(
        "{}[{}]: {}",
        diagnostic.severity, diagnostic.code, diagnostic.message
    );
    let label = diagnostic
        .labels
        .iter()
        .find(|label| label.primary)
        .or_else(|| diagnostic.labels.first());
    let Some(label) = label else {
        return headline;
    };
    let Some(file) = source_file(sources, label.span.file) else {
        return headline;
    };
    // Clamping keeps `line_col` on a character boundary inside the file; the result is at most
    // the original `u32` offset, so the cast back cannot truncate.
    let start = clamp_to_char_boundary(&file.text, label.span.start as usize) as u32;
    let (line, column) = sources.line_col(label.span.file, start);
    format!("{}:{line}:{column}: {headline}", file.name)
}

fn emit_all(
    writer: &mut dyn WriteColor,
    config: &term::Config,
    files: &CodespanFiles<'_>,
    diagnostics: &[Diagnostic],
) {
    let line_of = |span: Span| {
        files.line_starts(span.file).map_or(0, |starts| {
            starts.partition_point(|&start| start <= span.start as usize)
        })
    };
    for diagnostic in super::in_source_order(diagnostics, line_of) {
        let converted = to_codespan(diagnostic, files.sources);
        let emitted = if clip::needs_clipping(files, diagnostic) {
            let (clipped_files, clipped) = clip::clipped(files, converted);
            term::emit(writer, config, &clipped_files, &clipped)
        } else {
            term::emit(writer, config, files, &converted)
        };
        if emitted.is_err() {
            // Spans are clamped before emitting, so this only happens if writing to memory
            // fails; the headline still gets out.
            let headline = format!(
                "{}[{}]: {}\n",
                diagnostic.severity, diagnostic.code, diagnostic.message
            );
            // A failing writer has nothing better to report to.
            let _ = writer.write_all(headline.as_bytes());
        }
    }
}

fn to_codespan(diagnostic: &Diagnostic, sources: &SourceMap) -> codespan::Diagnostic<FileId> {
    let severity = match diagnostic.severity {
        Severity::Error => codespan::Severity::Error,
        Severity::Warning => codespan::Severity::Warning,
    };
    let mut labels = Vec::with_capacity(diagnostic.labels.len());
    let mut notes = Vec::with_capacity(diagnostic.notes.len() + 1);
    for label in &diagnostic.labels {
        match source_file(sources, label.span.file) {
            Some(file) => {
                let range = clamp_range(&file.text, label.span);
                let style = if label.primary {
                    codespan::LabelStyle::Primary
                } else {
                    codespan::LabelStyle::Secondary
                };
                labels.push(
                    codespan::Label::new(style, label.span.file, range)
                        .with_message(label.message.clone()),
                );
            }
            None => notes.push(format!(
                "{} (in a source file that is no longer loaded)",
                label.message
            )),
        }
    }
    notes.extend(diagnostic.notes.iter().cloned());
    if let Some(help) = &diagnostic.help {
        notes.push(format!("help: {help}"));
    }
    codespan::Diagnostic::new(severity)
        .with_code(diagnostic.code)
        .with_message(diagnostic.message.clone())
        .with_labels(labels)
        .with_notes(notes)
}

fn source_file(sources: &SourceMap, id: FileId) -> Option<&SourceFile> {
    sources.files().nth(id.0 as usize).map(|(_, file)| file)
}

fn clamp_range(text: &str, span: Span) -> Range<usize> {
    let start = clamp_to_char_boundary(text, span.start as usize);
    let end = clamp_to_char_boundary(text, span.end as usize).max(start);
    start..end
}

fn clamp_to_char_boundary(text: &str, offset: usize) -> usize {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// The [`SourceMap`] seen through codespan-reporting's file database trait, with the line
/// starts of every file computed once per render.
struct CodespanFiles<'sources> {
    sources: &'sources SourceMap,
    line_starts: Vec<Vec<usize>>,
}

impl<'sources> CodespanFiles<'sources> {
    fn new(sources: &'sources SourceMap) -> CodespanFiles<'sources> {
        let line_starts = sources
            .files()
            .map(|(_, file)| files::line_starts(&file.text).collect())
            .collect();
        CodespanFiles {
            sources,
            line_starts,
        }
    }

    fn file(&self, id: FileId) -> Result<&'sources SourceFile, files::Error> {
        source_file(self.sources, id).ok_or(files::Error::FileMissing)
    }

    /// The index of the line holding `offset`.
    fn line_index_of(&self, id: FileId, offset: usize) -> Option<usize> {
        let starts = self.line_starts(id).ok()?;
        Some(
            starts
                .partition_point(|&start| start <= offset)
                .saturating_sub(1),
        )
    }

    /// The byte range of line `index`, with its line break.
    fn line_range_of(&self, id: FileId, index: usize) -> Option<Range<usize>> {
        let starts = self.line_starts(id).ok()?;
        let start = *starts.get(index)?;
        let end = match starts.get(index + 1) {
            Some(&next) => next,
            None => self.file(id).ok()?.text.len(),
        };
        Some(start..end)
    }

    /// The byte range of the line holding `offset`.
    fn line_of(&self, id: FileId, offset: usize) -> Option<Range<usize>> {
        self.line_range_of(id, self.line_index_of(id, offset)?)
    }

    fn line_starts(&self, id: FileId) -> Result<&[usize], files::Error> {
        self.line_starts
            .get(id.0 as usize)
            .map(Vec::as_slice)
            .ok_or(files::Error::FileMissing)
    }
}

impl<'files> Files<'files> for CodespanFiles<'_> {
    type FileId = FileId;
    type Name = &'files str;
    type Source = &'files str;

    fn name(&'files self, id: FileId) -> Result<&'files str, files::Error> {
        Ok(&self.file(id)?.name)
    }

    fn source(&'files self, id: FileId) -> Result<&'files str, files::Error> {
        Ok(&self.file(id)?.text)
    }

    fn line_index(&'files self, id: FileId, byte_index: usize) -> Result<usize, files::Error> {
        let line_starts = self.line_starts(id)?;
        Ok(line_starts
            .binary_search(&byte_index)
            .unwrap_or_else(|next_line| next_line - 1))
    }

    fn line_range(
        &'files self,
        id: FileId,
        line_index: usize,
    ) -> Result<Range<usize>, files::Error> {
        let line_starts = self.line_starts(id)?;
        let text_len = self.file(id)?.text.len();
        let start = *line_starts
            .get(line_index)
            .ok_or(files::Error::LineTooLarge {
                given: line_index,
                max: line_starts.len() - 1,
            })?;
        let end = line_starts.get(line_index + 1).copied().unwrap_or(text_len);
        Ok(start..end)
    }
}

mod clip;

#[cfg(test)]
mod tests;
