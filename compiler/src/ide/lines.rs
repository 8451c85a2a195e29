//! Byte offsets and editor positions.
//!
//! The compiler's spans are byte offsets; the Language Server Protocol counts lines from 0 and
//! columns in UTF-16 code units (`µ` is two bytes in UTF-8 but one unit in UTF-16, `𝛼` four
//! bytes and two units).

/// A zero-based line and UTF-16 column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    pub line: u32,
    pub character: u32,
}

/// The line starts of one text, for converting in both directions.
#[derive(Clone, Debug)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The position of byte `offset` (clamped into the text and back to a character start).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let offset = floor_char_boundary(text, offset.min(text.len()));
        let line = self.starts.partition_point(|&start| start <= offset) - 1;
        let line_start = self.starts[line];
        let character: usize = text[line_start..offset].chars().map(char::len_utf16).sum();
        Position {
            line: line as u32,
            character: character as u32,
        }
    }

    /// The byte offset of `position`; a column past the line's end is its end, a line past the
    /// text's end is the end of the text, a column inside a surrogate pair is the character's
    /// start.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let Some(&line_start) = self.starts.get(position.line as usize) else {
            return text.len();
        };
        let line_end = self
            .starts
            .get(position.line as usize + 1)
            .map_or(text.len(), |&next| next - 1);
        let mut units = 0;
        for (index, c) in text[line_start..line_end].char_indices() {
            if units + c.len_utf16() > position.character as usize {
                return line_start + index;
            }
            units += c.len_utf16();
        }
        line_end
    }
}

/// The largest character boundary at or before `offset`.
pub fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units() {
        let text = "a = 1 µm;\nb = 𝛼 + x";
        let index = LineIndex::new(text);
        let after_mu = text.find('m').unwrap_or(0);
        assert_eq!(
            index.position(text, after_mu),
            Position {
                line: 0,
                character: 7
            }
        );
        let x = text.rfind('x').unwrap_or(0);
        assert_eq!(
            index.position(text, x),
            Position {
                line: 1,
                character: 9
            }
        );
        assert_eq!(
            index.offset(
                text,
                Position {
                    line: 1,
                    character: 9
                }
            ),
            x
        );
        assert_eq!(
            index.offset(
                text,
                Position {
                    line: 0,
                    character: 7
                }
            ),
            after_mu
        );
    }

    #[test]
    fn out_of_range_positions_are_clamped() {
        let text = "ab\ncd";
        let index = LineIndex::new(text);
        assert_eq!(
            index.offset(
                text,
                Position {
                    line: 0,
                    character: 99
                }
            ),
            2
        );
        assert_eq!(
            index.offset(
                text,
                Position {
                    line: 9,
                    character: 0
                }
            ),
            5
        );
        assert_eq!(
            index.position(text, 99),
            Position {
                line: 1,
                character: 2
            }
        );
        let text = "µ";
        assert_eq!(
            LineIndex::new(text).position(text, 1),
            Position {
                line: 0,
                character: 0
            }
        );
    }
}
