//! A cheap scan of bracket nesting that runs beside the grammar.
//!
//! It answers two questions pest cannot: is the text nested so deeply that parsing it would
//! need an unreasonable stack (checked before parsing), and which opening bracket is still
//! open when the file ends (used to point at it in the "expected `}`" diagnostic). Comments
//! and strings are skipped with the grammar's rules: `// ...` to the end of the line,
//! `/* ... */` unnested, `"..."` without escapes and within one line.

/// The byte offset of the first opening bracket that lies deeper than `max_depth`.
pub(super) fn first_too_deep(source: &str, max_depth: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut result = None;
    scan(source, |offset, byte| {
        if is_opener(byte) {
            depth += 1;
            if depth > max_depth {
                result = Some(offset);
                return false;
            }
        } else if is_closer(byte) {
            depth = depth.saturating_sub(1);
        }
        true
    });
    result
}

/// The innermost bracket that is still open at the end of `source`: its offset and character.
pub(super) fn innermost_unclosed(source: &str) -> Option<(usize, char)> {
    let mut open: Vec<(usize, u8)> = Vec::new();
    scan(source, |offset, byte| {
        if is_opener(byte) {
            open.push((offset, byte));
        } else if is_closer(byte)
            && let Some(&(_, opener)) = open.last()
            && closer_of(opener) == byte
        {
            open.pop();
        }
        true
    });
    open.last()
        .map(|&(offset, byte)| (offset, char::from(byte)))
}

fn is_opener(byte: u8) -> bool {
    matches!(byte, b'(' | b'[' | b'{')
}

fn is_closer(byte: u8) -> bool {
    matches!(byte, b')' | b']' | b'}')
}

fn closer_of(opener: u8) -> u8 {
    match opener {
        b'(' => b')',
        b'[' => b']',
        _ => b'}',
    }
}

/// Calls `visit(offset, byte)` for every bracket outside comments and strings, until `visit`
/// returns false. Brackets are ASCII, so scanning bytes is exact even in UTF-8 text.
fn scan(source: &str, mut visit: impl FnMut(usize, u8) -> bool) {
    let bytes = source.as_bytes();
    let mut index = 0;
    while index < bytes.len() {
        let byte = bytes[index];
        let next = bytes.get(index + 1).copied();
        if byte == b'/' && next == Some(b'/') {
            index = find_from(bytes, index + 2, b"\n").unwrap_or(bytes.len());
        } else if byte == b'/' && next == Some(b'*') {
            index = find_from(bytes, index + 2, b"*/").map_or(bytes.len(), |end| end + 2);
        } else if byte == b'"' {
            index = bytes[index + 1..]
                .iter()
                .position(|&b| b == b'"' || b == b'\n')
                .map_or(bytes.len(), |len| index + 1 + len + 1);
        } else {
            if (is_opener(byte) || is_closer(byte)) && !visit(index, byte) {
                return;
            }
            index += 1;
        }
    }
}

fn find_from(bytes: &[u8], start: usize, needle: &[u8]) -> Option<usize> {
    bytes
        .get(start..)?
        .windows(needle.len())
        .position(|window| window == needle)
        .map(|position| start + position)
}
