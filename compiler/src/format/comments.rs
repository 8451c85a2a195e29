//! Finding the comments of a source text.
//!
//! The grammar treats comments as trivia, so the syntax tree has none; the formatter scans the
//! text for them itself and puts each back next to the code it was written beside. The scan
//! follows the grammar's lexical rules: `//` runs to the end of the line, `/* ... */` does not
//! nest, and neither starts inside a string literal (which cannot span lines).

/// One comment, with its byte range in the source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Comment {
    pub start: usize,
    pub end: usize,
}

impl Comment {
    /// The comment's text, `//` or `/*` included.
    pub fn text<'s>(&self, source: &'s str) -> &'s str {
        source.get(self.start..self.end).unwrap_or("")
    }
}

/// Every comment of `source`, in order. An unterminated block comment runs to the end.
pub fn scan(source: &str) -> Vec<Comment> {
    let bytes = source.as_bytes();
    let mut comments = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += 1;
                }
                i += 1;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                let start = i;
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                // Trailing blanks and carriage returns belong to the line break, not the
                // comment: the formatter ends lines with `\n` alone, so a `\r` it kept would
                // become part of the next run's line break (`// a\r\r` would format to
                // `// a\r\n`, and that to `// a\n`), and one behind a trailing blank would
                // be bared when the blank is trimmed (`// a\r ` to `// a\r\n`).
                let mut end = i;
                while end > start && matches!(bytes[end - 1], b'\r' | b' ' | b'\t') {
                    end -= 1;
                }
                comments.push(Comment { start, end });
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                let start = i;
                i += 2;
                while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/')) {
                    i += 1;
                }
                i = (i + 2).min(bytes.len());
                comments.push(Comment { start, end: i });
            }
            _ => i += 1,
        }
    }
    comments
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(source: &str) -> Vec<&str> {
        scan(source).iter().map(|c| c.text(source)).collect()
    }

    #[test]
    fn line_and_block_comments_are_found() {
        let source = "a // one\n/* two\n */ b /* three */ // four";
        assert_eq!(
            texts(source),
            ["// one", "/* two\n */", "/* three */", "// four"]
        );
    }

    #[test]
    fn slashes_in_strings_are_not_comments() {
        assert_eq!(texts("use \"a//b.emtm\"; // real"), ["// real"]);
        assert_eq!(texts("log \"/* no */\";"), Vec::<&str>::new());
    }

    #[test]
    fn unterminated_comments_end_with_the_text() {
        assert_eq!(texts("x /* open"), ["/* open"]);
        assert_eq!(texts("x // a\r\n"), ["// a"]);
        assert_eq!(texts("x // a\r\r\n// b\r\r"), ["// a", "// b"]);
        assert_eq!(texts("// a\r\r' \r\t\r  "), ["// a\r\r'"]);
    }
}
