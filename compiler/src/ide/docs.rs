//! Doc comments: the `///` or `//` comment lines directly above a declaration.

/// The comment lines directly above the line where `decl_start` is (no blank line between),
/// with their `///` or `//` and one following space removed; `None` when there are none.
/// A comment at the start of a file that is separated from the declaration by a blank line is
/// not its doc.
pub fn doc_comment(source: &str, decl_start: usize) -> Option<String> {
    let before = source.get(..decl_start.min(source.len()))?;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    // Only whitespace may precede the declaration on its line.
    if !before[line_start..].trim().is_empty() {
        return None;
    }
    let mut lines = Vec::new();
    let mut rest = &before[..line_start];
    while let Some(stripped) = rest.strip_suffix('\n') {
        let start = stripped.rfind('\n').map_or(0, |i| i + 1);
        let line = stripped[start..].trim();
        let Some(text) = line.strip_prefix("///").or_else(|| line.strip_prefix("//")) else {
            break;
        };
        lines.push(text.strip_prefix(' ').unwrap_or(text).trim_end());
        rest = &stripped[..start];
    }
    if lines.is_empty() {
        return None;
    }
    lines.reverse();
    Some(lines.join("\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comment_lines_above_are_the_doc() {
        let source = "// not this\n\n/// Mass of the cargo.\n// In kg.\n    param m = 1;";
        let start = source.find("param").unwrap_or(0);
        assert_eq!(
            doc_comment(source, start).as_deref(),
            Some("Mass of the cargo.\nIn kg.")
        );
    }

    #[test]
    fn code_or_a_blank_line_ends_the_doc() {
        let source = "let a = 1; // trailing\nlet b = 2;\n// far\n\nlet c = 3;";
        assert_eq!(doc_comment(source, source.find("let b").unwrap_or(0)), None);
        assert_eq!(doc_comment(source, source.find("let c").unwrap_or(0)), None);
        assert_eq!(doc_comment(source, 0), None);
    }
}
