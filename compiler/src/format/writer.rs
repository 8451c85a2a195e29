//! The output buffer of the formatter and the placing of comments.
//!
//! Code is written in source order, so the comments are consumed in order too: before a piece
//! of code is written, the comments in front of it go on lines of their own
//! ([`Writer::comments_before`]); after it, a comment that stood on the same line follows it
//! ([`Writer::trailing`]). A comment between two pieces of an item's header (`model /* c */
//! M`, `component B() /* c */ {`) is written between the same two pieces
//! ([`Writer::header_comments`]), so that a second formatting finds it where the first put it.
//! A comment that sits where no such position exists (inside an expression that is written on
//! one line) would have to move; instead the smallest enclosing item is copied from the source
//! unchanged ([`Writer::guarded`]), so no comment is ever lost or moved into a different
//! construct.

use super::comments::Comment;

/// The widest line the formatter aims for.
pub(super) const MAX_WIDTH: usize = 100;
const INDENT: &str = "    ";

pub(super) struct Writer<'s> {
    pub(super) src: &'s str,
    comments: Vec<Comment>,
    /// The first comment not written yet.
    next: usize,
    pub(super) out: String,
    indent: usize,
    at_line_start: bool,
    /// Where the code written last ends in the source: comments before it cannot be placed.
    last_end: usize,
    /// Where the code or comment written last ends, for finding blank lines.
    gap_from: usize,
    /// No blank line goes before the first line of a block.
    first_in_block: bool,
    /// A comment could not be placed where it was: the enclosing item is copied instead.
    misplaced: bool,
    /// Lists never break (measuring how wide a piece is on one line).
    pub(super) inline_only: bool,
}

impl<'s> Writer<'s> {
    pub(super) fn new(src: &'s str, comments: Vec<Comment>) -> Writer<'s> {
        Writer {
            src,
            comments,
            next: 0,
            out: String::new(),
            indent: 0,
            at_line_start: true,
            last_end: 0,
            gap_from: 0,
            first_in_block: true,
            misplaced: false,
            inline_only: false,
        }
    }

    /// A writer that lays everything on one line and knows no comments.
    pub(super) fn scratch(src: &'s str) -> Writer<'s> {
        Writer {
            inline_only: true,
            ..Writer::new(src, Vec::new())
        }
    }

    pub(super) fn write(&mut self, text: &str) {
        if text.is_empty() {
            return;
        }
        if self.at_line_start {
            for _ in 0..self.indent {
                self.out.push_str(INDENT);
            }
            self.at_line_start = false;
        }
        self.out.push_str(text);
        self.first_in_block = false;
    }

    /// One space, unless the line is empty so far or already ends in one (after a comment in
    /// a header).
    pub(super) fn space(&mut self) {
        if !self.at_line_start && !self.out.ends_with(' ') {
            self.write(" ");
        }
    }

    pub(super) fn newline(&mut self) {
        // Trailing spaces never end a line.
        while self.out.ends_with(' ') {
            self.out.pop();
        }
        self.out.push('\n');
        self.at_line_start = true;
    }

    pub(super) fn indent(&mut self) {
        self.indent += 1;
    }

    pub(super) fn dedent(&mut self) {
        self.indent = self.indent.saturating_sub(1);
    }

    /// The column the next character goes to, counted in characters.
    pub(super) fn column(&self) -> usize {
        if self.at_line_start {
            return self.indent * INDENT.len();
        }
        let line_start = self.out.rfind('\n').map_or(0, |i| i + 1);
        self.out[line_start..].chars().count()
    }

    /// The start of a block: no blank line before its first line.
    pub(super) fn open_block(&mut self) {
        self.first_in_block = true;
    }

    /// Record that the code up to `end` (a source offset) has been written.
    pub(super) fn code_written(&mut self, end: usize) {
        self.last_end = self.last_end.max(end);
        self.gap_from = self.gap_from.max(end);
    }

    /// Whether a comment starts inside `start..end` and is still to be written.
    pub(super) fn has_comment_in(&self, start: usize, end: usize) -> bool {
        self.comments[self.next..]
            .iter()
            .take_while(|c| c.start < end)
            .any(|c| c.start >= start)
    }

    /// One blank line before what starts at `start`, if the source has one there.
    pub(super) fn blank_line_before(&mut self, start: usize) {
        if self.first_in_block || self.inline_only {
            return;
        }
        let gap = self.src.get(self.gap_from.min(start)..start).unwrap_or("");
        if gap.matches('\n').count() >= 2 {
            if !self.at_line_start {
                self.newline();
            }
            self.out.push('\n');
        }
    }

    /// Write the comments that start before `pos` on lines of their own.
    pub(super) fn comments_before(&mut self, pos: usize) {
        while let Some(&comment) = self.comments.get(self.next) {
            if comment.start >= pos {
                break;
            }
            if comment.start < self.last_end {
                self.misplaced = true;
            }
            if !self.at_line_start {
                self.newline();
            }
            self.blank_line_before(comment.start);
            self.write(comment.text(self.src));
            self.newline();
            self.next += 1;
            self.gap_from = self.gap_from.max(comment.end);
        }
    }

    /// Write the comments that follow `end` on its source line (after an optional `,`), on
    /// the current line, one space after the code. A comment that was aligned (two or more
    /// spaces in front) keeps its source column when that still leaves a space, so aligned
    /// trailing comments stay aligned.
    pub(super) fn trailing(&mut self, end: usize) {
        let mut from = end;
        while let Some(&comment) = self.comments.get(self.next) {
            let Some(between) = self.src.get(from..comment.start) else {
                break;
            };
            let between = between.trim_start_matches([' ', '\t']);
            let between = if from == end {
                between.strip_prefix(',').unwrap_or(between)
            } else {
                between
            };
            if !between.trim_matches([' ', '\t']).is_empty() {
                break;
            }
            let source_column = self.source_column(comment.start);
            let column = self.column();
            // Two spaces or more in front mean the comment is aligned with others.
            let aligned = self.src[..comment.start].ends_with("  ")
                || self.src[..comment.start].ends_with('\t');
            let target = if aligned && source_column > column && source_column <= MAX_WIDTH {
                source_column
            } else {
                column + 1
            };
            let padding = " ".repeat(target.saturating_sub(column));
            self.write(&padding);
            self.write(comment.text(self.src));
            self.next += 1;
            from = comment.end;
            self.gap_from = self.gap_from.max(comment.end);
            self.last_end = self.last_end.max(comment.end);
        }
    }

    /// Write the comments that start before `pos` between two pieces of an item's header
    /// (`model /* c */ M`, `component B() /* c */ {`), where more of the header follows: a
    /// block comment stays on the line with a space on either side, a line comment ends the
    /// line and the header goes on at the start of the next. Returns whether it wrote any.
    ///
    /// A comment that starts inside code already written (inside an expression of the header)
    /// cannot be placed this way, and makes the enclosing item be copied as written.
    pub(super) fn header_comments(&mut self, pos: usize) -> bool {
        let mut wrote = false;
        while let Some(&comment) = self.comments.get(self.next) {
            if comment.start >= pos {
                break;
            }
            if comment.start < self.last_end {
                self.misplaced = true;
            }
            if !self.out.ends_with('(') {
                self.space();
            }
            let text = comment.text(self.src);
            self.write(text);
            if text.starts_with("//") {
                self.newline();
            } else {
                self.write(" ");
            }
            self.next += 1;
            self.gap_from = self.gap_from.max(comment.end);
            self.last_end = self.last_end.max(comment.end);
            wrote = true;
        }
        wrote
    }

    /// A piece of an item's header, `text`, written for the source `start..end`, after the
    /// comments in front of it; returns `end`. `text` may start with the space that separates
    /// it from what comes before (` on `, ` -> `); a comment written in front takes that
    /// space's place.
    pub(super) fn header_piece(&mut self, start: usize, end: usize, text: &str) -> usize {
        let text = if self.header_comments(start) {
            let text = text.trim_start();
            // `(x /* c */)`, `1 /* c */;`: closing punctuation follows a comment directly.
            if text.starts_with([')', ';']) && !self.at_line_start && self.out.ends_with(' ') {
                self.out.pop();
            }
            text
        } else {
            text
        };
        self.write(text);
        self.code_written(end);
        end
    }

    /// The header piece `text` whose source token is the next one at or after `pos` (a keyword
    /// or punctuation, which is `text` without its surrounding spaces); returns where that
    /// token ends.
    pub(super) fn header_token(&mut self, pos: usize, text: &str) -> usize {
        let start = self.next_token(pos);
        self.header_piece(start, start + text.trim().len(), text)
    }

    fn source_column(&self, offset: usize) -> usize {
        let before = self.src.get(..offset).unwrap_or("");
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        before[line_start..].chars().count()
    }

    /// Run `write` for the item spanning `start..end`; if it could not place every comment
    /// inside the item, copy the item from the source instead.
    pub(super) fn guarded(&mut self, start: usize, end: usize, write: impl FnOnce(&mut Self)) {
        let saved_len = self.out.len();
        let saved = (
            self.next,
            self.at_line_start,
            self.last_end,
            self.gap_from,
            self.first_in_block,
            self.misplaced,
            self.indent,
        );
        self.misplaced = false;
        write(self);
        let left_behind = self.comments.get(self.next).is_some_and(|c| c.start < end);
        if self.misplaced || left_behind {
            self.out.truncate(saved_len);
            (
                self.next,
                self.at_line_start,
                self.last_end,
                self.gap_from,
                self.first_in_block,
                _,
                self.indent,
            ) = saved;
            self.verbatim(start, end);
        }
        self.misplaced = saved.5;
    }

    /// The source text `start..end` as it is; its first line goes at the current position.
    fn verbatim(&mut self, start: usize, end: usize) {
        let text = self.src.get(start..end).unwrap_or("");
        let mut lines = text.split('\n');
        if let Some(first) = lines.next() {
            self.write(first.trim_end_matches('\r'));
        }
        for line in lines {
            self.out.push('\n');
            self.out.push_str(line.trim_end_matches('\r'));
            self.at_line_start = false;
        }
        while self.comments.get(self.next).is_some_and(|c| c.start < end) {
            self.next += 1;
        }
        self.code_written(end);
    }

    /// The offset of the next character at or after `pos` that is neither whitespace nor part
    /// of a comment.
    pub(super) fn next_token(&self, pos: usize) -> usize {
        let bytes = self.src.as_bytes();
        let mut i = pos;
        while i < bytes.len() {
            match bytes[i] {
                b' ' | b'\t' | b'\r' | b'\n' => i += 1,
                b'/' if bytes.get(i + 1) == Some(&b'/') => {
                    while i < bytes.len() && bytes[i] != b'\n' {
                        i += 1;
                    }
                }
                b'/' if bytes.get(i + 1) == Some(&b'*') => {
                    i += 2;
                    while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/'))
                    {
                        i += 1;
                    }
                    i = (i + 2).min(bytes.len());
                }
                _ => return i,
            }
        }
        bytes.len()
    }

    /// The offset of the first `wanted` byte at or after `pos` outside comments and strings.
    pub(super) fn find_byte(&self, pos: usize, wanted: u8) -> usize {
        let bytes = self.src.as_bytes();
        let mut i = pos;
        loop {
            i = self.next_token(i);
            match bytes.get(i) {
                None => return bytes.len(),
                Some(&b) if b == wanted => return i,
                Some(b'"') => {
                    i += 1;
                    while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                        i += 1;
                    }
                    i += 1;
                }
                Some(_) => i += 1,
            }
        }
    }

    /// Whether the source has a line break between `start` and `end`.
    pub(super) fn breaks_between(&self, start: usize, end: usize) -> bool {
        self.src
            .get(start.min(end)..end)
            .is_some_and(|text| text.contains('\n'))
    }
}
