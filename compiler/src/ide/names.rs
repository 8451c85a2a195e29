//! Finding the name under the cursor: the identifier, and the dotted path it is part of.

use crate::format::comments;

/// A dotted name in the text (`jib.tip`), with the segment the cursor is on.
#[derive(Clone, Debug, PartialEq)]
pub struct NameAt {
    /// Each segment with its byte range.
    pub segments: Vec<(String, usize, usize)>,
    /// The segment under the cursor.
    pub index: usize,
}

impl NameAt {
    pub fn names(&self) -> Vec<&str> {
        self.segments.iter().map(|(s, _, _)| s.as_str()).collect()
    }
}

pub(super) fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == 'µ' || c == 'μ'
}

/// Whether `offset` lies inside a comment or a string literal.
pub fn in_comment_or_string(source: &str, offset: usize) -> bool {
    if comments::scan(source).iter().any(|c| {
        c.start < offset
            && offset <= c.end
            && !(offset == c.end && c.text(source).starts_with("/*"))
    }) {
        return true;
    }
    // Inside a string: an odd number of quotes before `offset` on its line, outside comments.
    let before = source.get(..offset).unwrap_or("");
    let line = &before[before.rfind('\n').map_or(0, |i| i + 1)..];
    line.matches('"').count() % 2 == 1
}

/// The identifier at or just before `offset`: its byte range.
pub fn word_at(source: &str, offset: usize) -> Option<(usize, usize)> {
    let offset = super::lines::floor_char_boundary(source, offset);
    let after = source[offset..].chars().next().is_some_and(is_ident_char);
    let before = source[..offset]
        .chars()
        .next_back()
        .is_some_and(is_ident_char);
    if !after && !before {
        return None;
    }
    let start = source[..offset]
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_ident_char(*c))
        .last()
        .map_or(offset, |(i, _)| i);
    let end = source[offset..]
        .char_indices()
        .find(|(_, c)| !is_ident_char(*c))
        .map_or(source.len(), |(i, _)| offset + i);
    (start < end).then_some((start, end))
}

/// The dotted name around `offset`, if the cursor is on a name (not a number, a comment or a
/// string).
pub fn name_at(source: &str, offset: usize) -> Option<NameAt> {
    if in_comment_or_string(source, offset) {
        return None;
    }
    let (start, end) = word_at(source, offset)?;
    let first = source[start..end].chars().next()?;
    if first.is_ascii_digit() {
        return None;
    }
    let mut segments = vec![(source[start..end].to_owned(), start, end)];
    let mut index = 0;
    // Segments before: `name.` directly in front.
    let mut left = start;
    while left > 0 && source.as_bytes()[left - 1] == b'.' {
        let Some((s, e)) = word_at(source, left - 1) else {
            break;
        };
        if e != left - 1 || source[s..e].starts_with(|c: char| c.is_ascii_digit()) {
            break;
        }
        segments.insert(0, (source[s..e].to_owned(), s, e));
        index += 1;
        left = s;
    }
    // Segments after: `.name` directly behind.
    let mut right = end;
    while source.as_bytes().get(right) == Some(&b'.') {
        let Some((s, e)) = word_at(source, right + 1) else {
            break;
        };
        if s != right + 1 {
            break;
        }
        segments.push((source[s..e].to_owned(), s, e));
        right = e;
    }
    Some(NameAt { segments, index })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_names_are_split_at_the_cursor() {
        let source = "x = pos(jib.tip).x;";
        let at = name_at(source, source.find("tip").unwrap_or(0) + 1);
        let at = at.expect("a name");
        assert_eq!(at.names(), ["jib", "tip"]);
        assert_eq!(at.index, 1);
        assert!(name_at(source, 0).is_some());
        assert_eq!(name_at("a = 12 kg;", 5), None);
    }

    #[test]
    fn comments_and_strings_hold_no_names() {
        let source = "log \"text\"; // note";
        assert_eq!(name_at(source, 6), None);
        assert_eq!(name_at(source, 16), None);
    }
}
