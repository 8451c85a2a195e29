//! Long source lines in snippets, cut to a window around the labels.
//!
//! codespan-reporting prints every line a label touches in full, so n diagnostics on one line
//! of L bytes print n·L bytes: a file with thousands of errors on one generated line printed
//! hundreds of megabytes. A diagnostic that touches a line longer than [`MAX_LINE`] bytes is
//! rendered from a small stand-in file instead: only the lines its labels touch, each cut to
//! the labels with [`CONTEXT`] bytes either side and `…` where text is left out. The stand-in
//! reports the original line and column numbers, so the header and the gutter read as usual.

use std::ops::Range;

use codespan_reporting::diagnostic as codespan;
use codespan_reporting::files::{self, Files};

use super::{CodespanFiles, clamp_range, clamp_to_char_boundary, source_file};
use crate::diag::{Diagnostic, FileId};

/// Lines up to this long are shown whole.
const MAX_LINE: usize = 240;
/// Bytes shown before the first label and after the last one on a cut line.
const CONTEXT: usize = 60;
/// Of a label longer than this, only the beginning is shown.
const MAX_LABEL: usize = 120;
const ELLIPSIS: &str = "…";

/// Whether a label of `diagnostic` touches a line longer than [`MAX_LINE`].
pub(super) fn needs_clipping(files: &CodespanFiles<'_>, diagnostic: &Diagnostic) -> bool {
    diagnostic.labels.iter().any(|label| {
        let Some(file) = source_file(files.sources, label.span.file) else {
            return false;
        };
        let range = clamp_range(&file.text, label.span);
        [range.start, range.end].into_iter().any(|offset| {
            files
                .line_of(label.span.file, offset)
                .is_some_and(|line| line.len() > MAX_LINE)
        })
    })
}

/// One line of the stand-in file.
struct Line {
    /// Zero-based line index in the original file.
    index: usize,
    /// Where it starts in the stand-in text.
    start: usize,
    /// `…` in front of the window, or nothing.
    prefix: usize,
    /// The original bytes shown.
    window: Range<usize>,
}

struct ClippedFile {
    original: FileId,
    text: String,
    lines: Vec<Line>,
}

/// The stand-in files of one diagnostic (codespan file ids are positions here).
pub(super) struct Clipped<'s> {
    files: &'s CodespanFiles<'s>,
    clipped: Vec<ClippedFile>,
}

/// A label's range on each line it touches: its start line and its end line.
fn pieces(
    files: &CodespanFiles<'_>,
    file: FileId,
    range: &Range<usize>,
) -> Vec<(usize, Range<usize>)> {
    let (Some(first), Some(last)) = (
        files.line_index_of(file, range.start),
        files.line_index_of(file, range.end),
    ) else {
        return Vec::new();
    };
    if first == last {
        return vec![(first, range.clone())];
    }
    let first_end = files
        .line_of(file, range.start)
        .map_or(range.start, |l| l.end);
    let last_start = files
        .line_of(file, range.end)
        .map_or(range.end, |l| l.start);
    vec![
        (first, range.start..first_end.max(range.start)),
        (last, last_start.min(range.end)..range.end),
    ]
}

/// `diagnostic` over stand-in files whose long lines are cut around its labels.
pub(super) fn clipped<'s>(
    files: &'s CodespanFiles<'s>,
    converted: codespan::Diagnostic<FileId>,
) -> (Clipped<'s>, codespan::Diagnostic<usize>) {
    // The ranges each touched line must show, by file.
    let mut wanted: Vec<(FileId, usize, Range<usize>)> = Vec::new();
    for label in &converted.labels {
        wanted.extend(
            pieces(files, label.file_id, &label.range)
                .into_iter()
                .map(|(line, range)| (label.file_id, line, range)),
        );
    }
    wanted.sort_by_key(|(file, line, range)| (file.0, *line, range.start));
    let mut clipped: Vec<ClippedFile> = Vec::new();
    for (file, line, range) in wanted {
        if clipped.last().is_none_or(|c| c.original != file) {
            clipped.push(ClippedFile {
                original: file,
                text: String::new(),
                lines: Vec::new(),
            });
        }
        let Some(target) = clipped.last_mut() else {
            continue;
        };
        match target.lines.last_mut() {
            Some(last) if last.index == line => {
                last.window.start = last.window.start.min(range.start);
                last.window.end = last.window.end.max(range.end);
            }
            _ => target.lines.push(Line {
                index: line,
                start: 0,
                prefix: 0,
                window: range,
            }),
        }
    }
    // Cut each line and lay out the text.
    for file in &mut clipped {
        let Some(source) = source_file(files.sources, file.original) else {
            continue;
        };
        let text = &source.text;
        for line in &mut file.lines {
            let whole = files
                .line_range_of(file.original, line.index)
                .unwrap_or(0..0);
            let content_end = if text[..whole.end].ends_with('\n') {
                whole.end - 1
            } else {
                whole.end
            };
            let content = whole.start..content_end.max(whole.start);
            let window = if content.len() <= MAX_LINE {
                content.clone()
            } else {
                let labels_end = line.window.end.min(line.window.start + MAX_LABEL);
                let start = line.window.start.saturating_sub(CONTEXT).max(content.start);
                let end = (labels_end + CONTEXT).min(content.end);
                clamp_to_char_boundary(text, start)..clamp_to_char_boundary(text, end)
            };
            line.start = file.text.len();
            if window.start > content.start {
                file.text.push_str(ELLIPSIS);
                line.prefix = ELLIPSIS.len();
            }
            file.text.push_str(&text[window.clone()]);
            if window.end < content.end {
                file.text.push_str(ELLIPSIS);
            }
            file.text.push('\n');
            line.window = window;
        }
    }
    let view = Clipped { files, clipped };
    let labels = converted
        .labels
        .iter()
        .filter_map(|label| {
            let index = view
                .clipped
                .iter()
                .position(|c| c.original == label.file_id)?;
            let start = view.map(index, label.range.start)?;
            let end = view.map(index, label.range.end)?.max(start);
            Some(codespan::Label {
                style: label.style,
                file_id: index,
                range: start..end,
                message: label.message.clone(),
            })
        })
        .collect();
    let rendered = codespan::Diagnostic {
        severity: converted.severity,
        code: converted.code,
        message: converted.message,
        labels,
        notes: converted.notes,
    };
    (view, rendered)
}

impl Clipped<'_> {
    /// An original offset's place in stand-in file `index` (offsets outside a window move
    /// to its nearer end).
    fn map(&self, index: usize, offset: usize) -> Option<usize> {
        let file = &self.clipped[index];
        let line_index = self.files.line_index_of(file.original, offset)?;
        let line = file.lines.iter().find(|l| l.index == line_index)?;
        let inside = offset.clamp(line.window.start, line.window.end) - line.window.start;
        Some(line.start + line.prefix + inside)
    }

    fn file(&self, id: usize) -> Result<&ClippedFile, files::Error> {
        self.clipped.get(id).ok_or(files::Error::FileMissing)
    }

    fn line(&self, id: usize, line_index: usize) -> Result<&Line, files::Error> {
        let file = self.file(id)?;
        file.lines
            .get(line_index)
            .ok_or(files::Error::LineTooLarge {
                given: line_index,
                max: file.lines.len().saturating_sub(1),
            })
    }
}

impl<'a> Files<'a> for Clipped<'_> {
    type FileId = usize;
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, id: usize) -> Result<&'a str, files::Error> {
        let original = self.file(id)?.original;
        Ok(&source_file(self.files.sources, original)
            .ok_or(files::Error::FileMissing)?
            .name)
    }

    fn source(&'a self, id: usize) -> Result<&'a str, files::Error> {
        Ok(&self.file(id)?.text)
    }

    fn line_index(&'a self, id: usize, byte_index: usize) -> Result<usize, files::Error> {
        let lines = &self.file(id)?.lines;
        Ok(lines
            .partition_point(|line| line.start <= byte_index)
            .saturating_sub(1))
    }

    fn line_number(&'a self, id: usize, line_index: usize) -> Result<usize, files::Error> {
        Ok(self.line(id, line_index)?.index + 1)
    }

    fn column_number(
        &'a self,
        id: usize,
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, files::Error> {
        let file = self.file(id)?;
        let line = self.line(id, line_index)?;
        let inside = byte_index
            .saturating_sub(line.start + line.prefix)
            .min(line.window.len());
        let original = line.window.start + inside;
        Ok(self
            .files
            .sources
            .line_col(file.original, original as u32)
            .1)
    }

    fn line_range(&'a self, id: usize, line_index: usize) -> Result<Range<usize>, files::Error> {
        let file = self.file(id)?;
        let start = self.line(id, line_index)?.start;
        let end = file
            .lines
            .get(line_index + 1)
            .map_or(file.text.len(), |next| next.start);
        Ok(start..end)
    }
}
