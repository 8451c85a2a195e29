//! Where parsing resumes after a syntax error.
//!
//! A piece that fails (a top-level item, one item of a model or a component, or one statement
//! of a `timeline`, an event, a `simulation` or a `sampling` block) is skipped up to a
//! synchronisation point, found by a scan of braces and words that skips comments and strings
//! as the grammar does. Parentheses and square brackets are not counted: a `;` or a `}` never
//! stands inside them, so one left open is the mistake, not a reason to read on.
//!
//! - the `;` that ends the piece, outside braces (at the top level only after a `use` or
//!   stray text: a model, a component or an enum ends with its `}`);
//! - the `}` that closes the piece's own block, unless more of the same statement follows on
//!   its line (`match v { .. } + 1;`);
//! - the `}` of the enclosing block, which is left for the block to close;
//! - a later line that starts an entry of the enclosing block or of a block around it: an
//!   event in a timeline, an item (an item keyword; one that may also begin an expression,
//!   `der`, only from the error on) in a model or a component, `model`, `component`, `enum`
//!   or `use` at the top level. The blocks inside the one that line belongs to end there,
//!   their `}` missing; at the end of the text every block ends.
//!
//! Every mistake thus costs its own statement or item and nothing else: a missing `;` loses
//! the line it belongs to, an unclosed `{` what it opens.

use crate::lexicon::{self, Role};

/// What a block holds: what the lines that start its entries begin with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Level {
    /// The top level: models, components, enums, `use`s.
    Top,
    /// A model's or a component's block: items.
    Items,
    /// A timeline: events.
    Events,
    /// An event, a `simulation` or a `sampling` block: statements, which begin with names or
    /// words of their own that are names elsewhere.
    Statements,
}

impl Level {
    /// Whether a line that starts with `word`, followed by the token `next`, starts an entry
    /// of this level; `before_error` says the line lies before the error.
    fn starts_entry(self, word: &str, next: Option<&str>, before_error: bool) -> bool {
        match self {
            Level::Top => lexicon::has_role(word, Role::TopItem),
            // Before the error the piece was still fine, so a word that may also begin an
            // expression or a path there (`der(x)`, `discrete(..)`, `world.a`) was one.
            Level::Items => {
                !(before_error && ALSO_IN_EXPRESSIONS.contains(&word)) && starts_item(word, next)
            }
            Level::Events => word == "event" && next.is_some_and(is_name),
            Level::Statements => false,
        }
    }
}

/// Where to go on after a failed piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Resume {
    /// The offset parsing resumes at.
    pub offset: usize,
    /// How many blocks end here without their `}`, innermost first: the text ran out, or an
    /// entry of an outer block begins.
    pub closes: usize,
}

/// The synchronisation point for a piece that starts at `start` (past trivia) and failed with
/// an error at `error`, inside blocks of `levels`, innermost first, the top level last.
pub(super) fn resume(source: &str, start: usize, error: usize, levels: &[Level]) -> Resume {
    let at_end = Resume {
        offset: source.len(),
        closes: levels.len().saturating_sub(1),
    };
    let innermost = levels.first().copied().unwrap_or(Level::Top);
    // The level of the first block (innermost first) whose entry a line starting with
    // `word` begins.
    let level_of = |word: &str, next: Option<&str>, before_error: bool| {
        levels
            .iter()
            .position(|level| level.starts_entry(word, next, before_error))
    };
    let mut tokens = Tokens::new(source, start);
    let Some(first) = tokens.next() else {
        return at_end;
    };
    let first_word = first.word(source);
    let mut tokens_after_first = tokens.clone();
    let after_first = tokens_after_first.next().and_then(|t| t.text(source));
    if let Some(word) = first_word
        && let Some(closes) = level_of(word, after_first, false).filter(|&k| k > 0)
    {
        // The piece begins an entry of an outer block: the blocks inside it end here.
        return Resume {
            offset: start,
            closes,
        };
    }
    // At the top level, a `;` ends only what a `;` can end: a `use`, or text that is no item.
    let semicolon_ends =
        innermost != Level::Top || !matches!(first_word, Some("model" | "component" | "enum"));
    let first_line_end = source[start..]
        .find('\n')
        .map_or(source.len(), |i| start + i);
    let mut depth = 0usize;
    let mut token = Some(first);
    while let Some(current) = token {
        let next = tokens.next();
        let at = current.start;
        if at > first_line_end
            && current.first_on_line
            && let Some(word) = current.word(source)
            && let Some(closes) = level_of(word, next.and_then(|n| n.text(source)), at < error)
        {
            return Resume { offset: at, closes };
        }
        match current.byte(source) {
            Some(b'{') => depth += 1,
            Some(b'}') if depth == 0 => {
                return if innermost != Level::Top && at > start {
                    // The enclosing block's `}`: the block closes itself.
                    Resume {
                        offset: at,
                        closes: 0,
                    }
                } else {
                    // A stray `}` is skipped with what came before it.
                    Resume {
                        offset: current.end,
                        closes: 0,
                    }
                };
            }
            Some(b'}') => {
                depth -= 1;
                let after_next = tokens.clone().next().and_then(|t| t.text(source));
                let statement_goes_on = next.is_some_and(|n| {
                    !n.first_on_line
                        && n.byte(source) != Some(b'}')
                        && n.word(source)
                            .is_none_or(|w| level_of(w, after_next, false).is_none())
                });
                if depth == 0 && !statement_goes_on {
                    return Resume {
                        offset: current.end,
                        closes: 0,
                    };
                }
            }
            Some(b';') if depth == 0 && semicolon_ends => {
                return Resume {
                    offset: current.end,
                    closes: 0,
                };
            }
            _ => {}
        }
        token = next;
    }
    at_end
}

fn is_name(text: &str) -> bool {
    text.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
}

/// Item keywords that also begin an expression or a path.
const ALSO_IN_EXPRESSIONS: &[&str] = &["der", "discrete", "world"];

/// Whether a line starting with `word`, followed by the token `next`, starts an item. The
/// contextual item keywords (`node`, `flow`) are also names (`flow = 2 L/min;`), so they count
/// only when a name follows (or when what follows is not known).
fn starts_item(word: &str, next: Option<&str>) -> bool {
    if !lexicon::has_role(word, Role::Item) {
        return false;
    }
    lexicon::is_reserved(word) || next.is_none_or(is_name)
}

/// A token of the scan: a word, or any other single character.
#[derive(Clone, Copy, Debug)]
struct Token {
    start: usize,
    end: usize,
    /// Nothing but whitespace (or block comments) stands before it on its line.
    first_on_line: bool,
}

impl Token {
    fn text(self, source: &str) -> Option<&str> {
        source.get(self.start..self.end)
    }

    fn word(self, source: &str) -> Option<&str> {
        self.text(source)
            .filter(|t| t.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
    }

    fn byte(self, source: &str) -> Option<u8> {
        source.as_bytes().get(self.start).copied()
    }
}

/// The tokens of `source` from an offset on, past comments and strings.
#[derive(Clone)]
struct Tokens<'s> {
    source: &'s str,
    offset: usize,
    line_start: bool,
}

impl<'s> Tokens<'s> {
    fn new(source: &'s str, offset: usize) -> Tokens<'s> {
        let line_start = source[..offset]
            .bytes()
            .rev()
            .find(|b| !matches!(b, b' ' | b'\t' | b'\r'))
            .is_none_or(|b| b == b'\n');
        Tokens {
            source,
            offset,
            line_start,
        }
    }
}

impl Iterator for Tokens<'_> {
    type Item = Token;

    fn next(&mut self) -> Option<Token> {
        let bytes = self.source.as_bytes();
        loop {
            let byte = *bytes.get(self.offset)?;
            let rest = &self.source[self.offset..];
            match byte {
                b'\n' => {
                    self.line_start = true;
                    self.offset += 1;
                }
                b' ' | b'\t' | b'\r' => self.offset += 1,
                b'/' if rest.starts_with("//") => {
                    self.offset += rest.find('\n').unwrap_or(rest.len());
                }
                b'/' if rest.starts_with("/*") => match rest[2..].find("*/") {
                    Some(i) => {
                        let comment = &rest[..i + 4];
                        if comment.contains('\n') {
                            self.line_start = false;
                        }
                        self.offset += i + 4;
                    }
                    // An unclosed comment runs to the end.
                    None => self.offset = self.source.len(),
                },
                _ => {
                    let start = self.offset;
                    let len = if byte == b'"' {
                        // A string ends at its quote or, unclosed, at the end of its line.
                        rest[1..].find(['"', '\n']).map_or(rest.len(), |i| {
                            1 + i + usize::from(rest.as_bytes()[1 + i] == b'"')
                        })
                    } else if byte.is_ascii_alphanumeric() || byte == b'_' {
                        rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                            .unwrap_or(rest.len())
                    } else {
                        rest.chars().next().map_or(1, char::len_utf8)
                    };
                    self.offset += len;
                    let first_on_line = self.line_start;
                    self.line_start = false;
                    return Some(Token {
                        start,
                        end: start + len,
                        first_on_line,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BLOCK: &[Level] = &[Level::Items, Level::Top];
    const TOP: &[Level] = &[Level::Top];
    const ACTIONS: &[Level] = &[Level::Statements, Level::Events, Level::Items, Level::Top];

    fn at(source: &str, needle: &str) -> usize {
        source.find(needle).expect("needle in the source")
    }

    #[test]
    fn a_statement_ends_at_its_semicolon() {
        let source = "param b = ;\n    param c = 2;\n}";
        let r = resume(source, 0, at(source, ";"), BLOCK);
        assert_eq!(r.offset, at(source, ";") + 1);
        assert_eq!(r.closes, 0);
    }

    #[test]
    fn a_missing_semicolon_resumes_at_the_next_item() {
        let source = "param b = a\n    param c = 2;\n}";
        let error = at(source, "param c");
        let r = resume(source, 0, error, BLOCK);
        assert_eq!(r.offset, error);
    }

    #[test]
    fn a_block_item_ends_at_its_brace() {
        let source = "body b {\n  mass = 1 kg\n  com = x;\n}\nparam c = 2;\n}";
        let r = resume(source, 0, at(source, "com"), BLOCK);
        assert_eq!(&source[r.offset..], "\nparam c = 2;\n}");
    }

    #[test]
    fn a_brace_inside_a_statement_does_not_end_it() {
        let source = "let f = match v { a => 1, b => } + 1;\nparam c = 2;";
        let r = resume(source, 0, at(source, "}"), BLOCK);
        assert_eq!(&source[r.offset..], "\nparam c = 2;");
    }

    #[test]
    fn the_enclosing_brace_is_left_to_its_block() {
        let source = "param b = 1 +\n}\nmodel N {}";
        let r = resume(source, 0, at(source, "}"), BLOCK);
        assert_eq!(r.offset, at(source, "}"));
        assert_eq!(r.closes, 0);
    }

    #[test]
    fn an_unclosed_block_ends_at_the_next_top_level_item_or_the_end() {
        let source = "body b {\n  mass = 1 kg;\n\nmodel N {}";
        let error = at(source, "model");
        let r = resume(source, 0, error, BLOCK);
        assert_eq!(
            r,
            Resume {
                offset: error,
                closes: 1
            }
        );
        let source = "body b {\n  mass = 1 kg;\n";
        let r = resume(source, 0, source.len(), BLOCK);
        assert_eq!(r.closes, 1);
        assert_eq!(r.offset, source.len());
    }

    #[test]
    fn an_item_line_inside_an_unclosed_block_resumes_there() {
        let source = "body b {\n  mass = 1 kg;\n  param c = 1;\n}";
        let error = at(source, "param");
        assert_eq!(resume(source, 0, error, BLOCK).offset, error);
        // `flow` is an item keyword only before a name.
        let source = "sampling {\n  x = ;\n  flow = 2;\n}\nflow f(a -> b) = 1;";
        let r = resume(source, 0, at(source, ";"), BLOCK);
        assert_eq!(&source[r.offset..], "\nflow f(a -> b) = 1;");
    }

    #[test]
    fn an_item_swallowed_by_the_statement_before_is_kept() {
        // `2 flow` reads as a number with a unit until `f`.
        let source = "param q = 2\n  flow f(a -> b) = q;\n}";
        let r = resume(source, 0, at(source, " f(") + 1, BLOCK);
        assert_eq!(r.offset, at(source, "flow"));
        // A line that goes on an expression is no item before the error.
        let source = "let v = 2 *\n  der(x) +\n  ;\nparam c = 1;";
        let r = resume(source, 0, at(source, ";"), BLOCK);
        assert_eq!(&source[r.offset..], "\nparam c = 1;");
    }

    #[test]
    fn an_unclosed_parenthesis_ends_with_its_statement() {
        let source = "state s = (1;\n}\nenum E { a }";
        let r = resume(source, 0, at(source, ";"), BLOCK);
        assert_eq!(&source[r.offset..], "\n}\nenum E { a }");
    }

    #[test]
    fn comments_and_strings_hide_brackets_and_keywords() {
        let source = "timeline { event e at 1 s { log \"}\"; x = ; } // } model\n}\nparam c = 1;";
        let r = resume(source, 0, at(source, "x = ;") + 4, BLOCK);
        assert_eq!(&source[r.offset..], "\nparam c = 1;");
    }

    #[test]
    fn at_the_top_level_a_model_ends_with_its_brace() {
        let source = "model M\n  param x = 1;\n}\nmodel N {}";
        let r = resume(source, 0, at(source, "param"), TOP);
        assert_eq!(&source[r.offset..], "\nmodel N {}");
        let source = "param x = 1;\nmodel N {}";
        let r = resume(source, 0, 0, TOP);
        assert_eq!(&source[r.offset..], "\nmodel N {}");
        let source = "}\nmodel N {}";
        assert_eq!(resume(source, 0, 0, TOP).offset, 1);
    }

    #[test]
    fn a_statement_resumes_at_the_next_one_or_ends_its_blocks() {
        // An action: the next action after its `;`.
        let source = "x = ;\n    stop;\n}";
        let r = resume(source, 0, at(source, ";"), ACTIONS);
        assert_eq!((&source[r.offset..], r.closes), ("\n    stop;\n}", 0));
        // An event whose `}` is missing ends at the next event, and the timeline goes on.
        let source = "x = 1 +\n  event f at 2 s { stop; }\n}";
        let r = resume(source, 0, at(source, "event"), ACTIONS);
        assert_eq!((r.offset, r.closes), (at(source, "event"), 1));
        // An item line ends the event and the timeline.
        let source = "x = 1 +\nparam p = 1;\n}";
        let r = resume(source, 0, at(source, "param"), ACTIONS);
        assert_eq!((r.offset, r.closes), (at(source, "param"), 2));
        // A piece that is an outer block's entry ends the blocks inside it at once.
        let source = "model N {}";
        assert_eq!(resume(source, 0, 0, ACTIONS).closes, 3);
        // At the end of the text every block ends.
        assert_eq!(resume("x = 1 +", 0, 7, ACTIONS).closes, 3);
    }

    #[test]
    fn an_event_after_a_broken_one_on_the_same_line_is_kept() {
        let source = "event e at 1 s { x = ; } event f at 2 s { stop; }\n}";
        let r = resume(source, 0, at(source, ";"), &ACTIONS[1..]);
        assert_eq!(&source[r.offset..], " event f at 2 s { stop; }\n}");
    }
}
