//! Where parsing resumes after a syntax error.
//!
//! A piece that fails (a top-level item, or one item of a model or a component) is skipped up
//! to a synchronisation point, found by a scan of braces and words that skips comments and
//! strings as the grammar does. Parentheses and square brackets are not counted: a `;` or a
//! `}` never stands inside them, so one left open is the mistake, not a reason to read on.
//!
//! - the `;` that ends the piece, outside braces (at the top level only after a `use` or
//!   stray text: a model, a component or an enum ends with its `}`);
//! - the `}` that closes the piece's own block, unless more of the same statement follows on
//!   its line (`match v { .. } + 1;`);
//! - the `}` of the enclosing block, which is left for the block to close;
//! - a later line that starts a new item: with an item keyword inside a block (one that may
//!   also begin an expression, `der`, only from the error on), or with `model`, `component`,
//!   `enum` or `use` anywhere. A top-level keyword inside a block means that the block's `}`
//!   is missing: the block ends there, and so does one at the end of the text.
//!
//! Every statement-level mistake thus costs its own item and nothing else: a missing `;` loses
//! the line it belongs to, an unclosed `{` the item it opens.

use crate::lexicon::{self, Role};

/// Whether the failed piece stood in a block or at the top level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Context {
    Top,
    Block,
}

/// Where to go on after a failed piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Resume {
    /// The offset parsing resumes at.
    pub offset: usize,
    /// The enclosing block ends here without its `}`: the text ran out, or a top-level item
    /// begins.
    pub ends_block: bool,
}

/// The synchronisation point for a piece that starts at `start` (past trivia) and failed with
/// an error at `error`.
pub(super) fn resume(source: &str, start: usize, error: usize, context: Context) -> Resume {
    let mut tokens = Tokens::new(source, start);
    let Some(first) = tokens.next() else {
        return Resume {
            offset: source.len(),
            ends_block: true,
        };
    };
    let first_word = first.word(source);
    if context == Context::Block && first_word.is_some_and(starts_top_item) {
        return Resume {
            offset: start,
            ends_block: true,
        };
    }
    // At the top level, a `;` ends only what a `;` can end: a `use`, or text that is no item.
    let semicolon_ends =
        context == Context::Block || !matches!(first_word, Some("model" | "component" | "enum"));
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
        {
            if starts_top_item(word) {
                return Resume {
                    offset: at,
                    ends_block: context == Context::Block,
                };
            }
            // Before the error the piece was still fine, so a word that may also begin an
            // expression or a path there (`der(x)`, `discrete(..)`, `world.a`) was one.
            let may_be_expression = ALSO_IN_EXPRESSIONS.contains(&word) && at < error;
            if context == Context::Block
                && !may_be_expression
                && starts_item(word, next.and_then(|n| n.text(source)))
            {
                return Resume {
                    offset: at,
                    ends_block: false,
                };
            }
        }
        match current.byte(source) {
            Some(b'{') => depth += 1,
            Some(b'}') if depth == 0 => {
                return match context {
                    // The enclosing block's `}`: the block closes itself.
                    Context::Block if at > start => Resume {
                        offset: at,
                        ends_block: false,
                    },
                    // A stray `}` is skipped with what came before it.
                    _ => Resume {
                        offset: current.end,
                        ends_block: false,
                    },
                };
            }
            Some(b'}') => {
                depth -= 1;
                let statement_goes_on = next.is_some_and(|n| {
                    !n.first_on_line
                        && n.byte(source) != Some(b'}')
                        && !n
                            .word(source)
                            .is_some_and(|w| starts_top_item(w) || starts_item(w, None))
                });
                if depth == 0 && !statement_goes_on {
                    return Resume {
                        offset: current.end,
                        ends_block: false,
                    };
                }
            }
            Some(b';') if depth == 0 && semicolon_ends => {
                return Resume {
                    offset: current.end,
                    ends_block: false,
                };
            }
            _ => {}
        }
        token = next;
    }
    Resume {
        offset: source.len(),
        ends_block: true,
    }
}

/// Item keywords that also begin an expression or a path.
const ALSO_IN_EXPRESSIONS: &[&str] = &["der", "discrete", "world"];

fn starts_top_item(word: &str) -> bool {
    lexicon::has_role(word, Role::TopItem)
}

/// Whether a line starting with `word`, followed by the token `next`, starts an item. The
/// contextual item keywords (`node`, `flow`) are also names (`flow = 2 L/min;`), so they count
/// only when a name follows (or when what follows is not known).
fn starts_item(word: &str, next: Option<&str>) -> bool {
    if !lexicon::has_role(word, Role::Item) {
        return false;
    }
    lexicon::is_reserved(word)
        || next.is_none_or(|n| n.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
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

    fn at(source: &str, needle: &str) -> usize {
        source.find(needle).expect("needle in the source")
    }

    #[test]
    fn a_statement_ends_at_its_semicolon() {
        let source = "param b = ;\n    param c = 2;\n}";
        let r = resume(source, 0, at(source, ";"), Context::Block);
        assert_eq!(r.offset, at(source, ";") + 1);
        assert!(!r.ends_block);
    }

    #[test]
    fn a_missing_semicolon_resumes_at_the_next_item() {
        let source = "param b = a\n    param c = 2;\n}";
        let error = at(source, "param c");
        let r = resume(source, 0, error, Context::Block);
        assert_eq!(r.offset, error);
    }

    #[test]
    fn a_block_item_ends_at_its_brace() {
        let source = "body b {\n  mass = 1 kg\n  com = x;\n}\nparam c = 2;\n}";
        let r = resume(source, 0, at(source, "com"), Context::Block);
        assert_eq!(&source[r.offset..], "\nparam c = 2;\n}");
    }

    #[test]
    fn a_brace_inside_a_statement_does_not_end_it() {
        let source = "let f = match v { a => 1, b => } + 1;\nparam c = 2;";
        let r = resume(source, 0, at(source, "}"), Context::Block);
        assert_eq!(&source[r.offset..], "\nparam c = 2;");
    }

    #[test]
    fn the_enclosing_brace_is_left_to_its_block() {
        let source = "param b = 1 +\n}\nmodel N {}";
        let r = resume(source, 0, at(source, "}"), Context::Block);
        assert_eq!(r.offset, at(source, "}"));
        assert!(!r.ends_block);
    }

    #[test]
    fn an_unclosed_block_ends_at_the_next_top_level_item_or_the_end() {
        let source = "body b {\n  mass = 1 kg;\n\nmodel N {}";
        let error = at(source, "model");
        let r = resume(source, 0, error, Context::Block);
        assert_eq!(
            r,
            Resume {
                offset: error,
                ends_block: true
            }
        );
        let source = "body b {\n  mass = 1 kg;\n";
        let r = resume(source, 0, source.len(), Context::Block);
        assert!(r.ends_block);
        assert_eq!(r.offset, source.len());
    }

    #[test]
    fn an_item_line_inside_an_unclosed_block_resumes_there() {
        let source = "body b {\n  mass = 1 kg;\n  param c = 1;\n}";
        let error = at(source, "param");
        assert_eq!(resume(source, 0, error, Context::Block).offset, error);
        // `flow` is an item keyword only before a name.
        let source = "sampling {\n  x = ;\n  flow = 2;\n}\nflow f(a -> b) = 1;";
        let r = resume(source, 0, at(source, ";"), Context::Block);
        assert_eq!(&source[r.offset..], "\nflow f(a -> b) = 1;");
    }

    #[test]
    fn an_item_swallowed_by_the_statement_before_is_kept() {
        // `2 flow` reads as a number with a unit until `f`.
        let source = "param q = 2\n  flow f(a -> b) = q;\n}";
        let r = resume(source, 0, at(source, " f(") + 1, Context::Block);
        assert_eq!(r.offset, at(source, "flow"));
        // A line that goes on an expression is no item before the error.
        let source = "let v = 2 *\n  der(x) +\n  ;\nparam c = 1;";
        let r = resume(source, 0, at(source, ";"), Context::Block);
        assert_eq!(&source[r.offset..], "\nparam c = 1;");
    }

    #[test]
    fn an_unclosed_parenthesis_ends_with_its_statement() {
        let source = "state s = (1;\n}\nenum E { a }";
        let r = resume(source, 0, at(source, ";"), Context::Block);
        assert_eq!(&source[r.offset..], "\n}\nenum E { a }");
    }

    #[test]
    fn comments_and_strings_hide_brackets_and_keywords() {
        let source = "timeline { event e at 1 s { log \"}\"; x = ; } // } model\n}\nparam c = 1;";
        let r = resume(source, 0, at(source, "x = ;") + 4, Context::Block);
        assert_eq!(&source[r.offset..], "\nparam c = 1;");
    }

    #[test]
    fn at_the_top_level_a_model_ends_with_its_brace() {
        let source = "model M\n  param x = 1;\n}\nmodel N {}";
        let r = resume(source, 0, at(source, "param"), Context::Top);
        assert_eq!(&source[r.offset..], "\nmodel N {}");
        let source = "param x = 1;\nmodel N {}";
        let r = resume(source, 0, 0, Context::Top);
        assert_eq!(&source[r.offset..], "\nmodel N {}");
        let source = "}\nmodel N {}";
        assert_eq!(resume(source, 0, 0, Context::Top).offset, 1);
    }
}
