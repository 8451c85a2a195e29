//! Parsing for editors: a file being typed rarely parses, but its outline, hover and
//! completion should still work.
//!
//! The parser stops at the first syntax error and returns only the top-level items before it.
//! Here the statement around the error is blanked out (replaced by spaces, so every offset
//! stays valid) and the text parsed again, a few times; an unfinished file gets the closing
//! braces it lacks. What comes back is the tree of everything that could be kept.

use crate::ast;
use crate::diag::{Code, Diagnostic, FileId};
use crate::syntax;

/// How many times a statement is blanked before giving up on a file.
const MAX_ATTEMPTS: usize = 12;

/// The syntax tree of `source`, with statements around syntax errors left out.
pub fn parse_tolerant(file: FileId, source: &str) -> ast::File {
    let (parsed, diagnostics) = syntax::parse(file, source);
    let Some(mut error) = syntax_error_offset(&diagnostics) else {
        return parsed;
    };
    let mut best = parsed;
    let mut text = source.to_owned();
    for _ in 0..MAX_ATTEMPTS {
        if error >= text.trim_end().len() {
            let depth = open_braces(&text);
            if depth == 0 {
                break;
            }
            text.push_str(&"\n}".repeat(depth));
        } else {
            blank_statement(&mut text, error);
        }
        let (parsed, diagnostics) = syntax::parse(file, &text);
        if parsed.items.len() >= best.items.len() {
            best = parsed;
        }
        match syntax_error_offset(&diagnostics) {
            Some(next) => error = next,
            None => break,
        }
    }
    best
}

fn syntax_error_offset(diagnostics: &[Diagnostic]) -> Option<usize> {
    diagnostics
        .iter()
        .filter(|d| d.code == Code::SyntaxError)
        .filter_map(|d| d.labels.iter().find(|l| l.primary))
        .map(|label| label.span.start as usize)
        .min()
}

/// Blank from the start of the statement holding `offset` (just after the `;`, `{` or `}`
/// before it) to the end of `offset`'s line, keeping a closing brace on that line so that
/// blocks stay balanced.
fn blank_statement(text: &mut String, offset: usize) {
    let offset = super::lines::floor_char_boundary(text, offset);
    let bytes = text.as_bytes();
    let code = code_mask(text);
    let mut start = offset;
    while start > 0 && !(code[start - 1] && matches!(bytes[start - 1], b';' | b'{' | b'}')) {
        start -= 1;
    }
    let mut end = offset;
    while end < bytes.len() && bytes[end] != b'\n' && !(code[end] && bytes[end] == b'}') {
        end += 1;
    }
    if start >= end {
        // Nothing in front of the error: blank its line up to a closing brace.
        start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
        end = offset;
        while end < bytes.len() && bytes[end] != b'\n' && bytes[end] != b'}' {
            end += 1;
        }
        if start >= end {
            return;
        }
    }
    // Both ends lie next to ASCII bytes (or at the ends of the text), so they are character
    // boundaries, and blanking byte by byte keeps every offset.
    let blanked: String = text[start..end]
        .bytes()
        .map(|b| if b == b'\n' { '\n' } else { ' ' })
        .collect();
    text.replace_range(start..end, &blanked);
}

/// For each byte, whether it is code (not inside a comment or a string).
fn code_mask(text: &str) -> Vec<bool> {
    let mut mask = vec![true; text.len()];
    for comment in crate::format::comments::scan(text) {
        for flag in &mut mask[comment.start..comment.end.min(text.len())] {
            *flag = false;
        }
    }
    mask
}

/// Braces opened and not closed, outside comments.
fn open_braces(text: &str) -> usize {
    let code = code_mask(text);
    let mut depth: usize = 0;
    for (i, b) in text.bytes().enumerate() {
        if !code[i] {
            continue;
        }
        match b {
            b'{' => depth += 1,
            b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    depth
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(file: &ast::File) -> Vec<String> {
        let mut names = Vec::new();
        for item in &file.items {
            if let ast::TopItem::Model(m) = item {
                for item in &m.items {
                    if let ast::Item::Param(p) = item {
                        names.push(p.name.name.clone());
                    }
                }
            }
        }
        names
    }

    #[test]
    fn a_broken_statement_is_left_out() {
        let source = "model M {\n    param a = 1;\n    param b = ;\n    param c = 2;\n}\n";
        assert_eq!(names(&parse_tolerant(FileId(0), source)), ["a", "c"]);
    }

    #[test]
    fn an_unfinished_file_is_closed() {
        let source = "model M {\n    param a = 1;\n    body b {\n        mass = 1 kg;\n";
        assert_eq!(names(&parse_tolerant(FileId(0), source)), ["a"]);
    }

    #[test]
    fn a_missing_semicolon_costs_two_lines_at_most() {
        let source =
            "model M {\n    param a = 1;\n    param b = a\n    param c = 2;\n    param d = 3;\n}\n";
        assert_eq!(names(&parse_tolerant(FileId(0), source)), ["a", "d"]);
    }
}
