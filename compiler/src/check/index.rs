//! Every name occurrence of the loaded files by position: a declaration's own name and every
//! use bound to one, sorted per file so that the occurrence at an offset is a binary search.

use super::decls::DeclId;
use crate::diag::{FileId, Span};

/// A name in the text and the declaration it is or means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Occurrence {
    pub span: Span,
    pub decl: DeclId,
    /// The declaration's own name, not a use of it.
    pub definition: bool,
}

/// Occurrences by file and position.
#[derive(Clone, Debug, Default)]
pub struct Index {
    /// By file id: the file's occurrences ordered by start.
    files: Vec<Vec<Occurrence>>,
}

impl Index {
    pub(super) fn new(occurrences: impl IntoIterator<Item = Occurrence>) -> Index {
        let mut files: Vec<Vec<Occurrence>> = Vec::new();
        for o in occurrences {
            let file = o.span.file.0 as usize;
            if files.len() <= file {
                files.resize_with(file + 1, Vec::new);
            }
            files[file].push(o);
        }
        for list in &mut files {
            list.sort_by_key(|o| (o.span.start, o.span.end));
            list.dedup();
        }
        Index { files }
    }

    /// The occurrences of `file`, in order.
    pub fn in_file(&self, file: FileId) -> &[Occurrence] {
        self.files.get(file.0 as usize).map_or(&[], Vec::as_slice)
    }

    /// The occurrence whose name holds byte `offset` of `file`, or ends there (the cursor just
    /// behind a name); the one the offset is inside wins.
    pub fn at(&self, file: FileId, offset: u32) -> Option<Occurrence> {
        let list = self.in_file(file);
        let after = list.partition_point(|o| o.span.start <= offset);
        // Names do not overlap, so only the last few starting at or before `offset` can
        // hold it.
        let mut best: Option<Occurrence> = None;
        for o in list[..after].iter().rev().take(4) {
            if o.span.end < offset {
                continue;
            }
            let inside = offset < o.span.end;
            match best {
                Some(b) if b.span.end > offset || !inside => {}
                _ => best = Some(*o),
            }
        }
        best
    }
}
