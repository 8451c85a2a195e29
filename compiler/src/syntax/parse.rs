//! The pest parser and the two entry points built on it.
//!
//! A file is parsed in pieces: each top-level item, except that a model or a component is
//! parsed as its head and then one item at a time. pest keeps two tokens of 40 bytes for every
//! rule it matches until a parse ends, about a hundred times the text for expressions; pieces
//! bound that by the largest item instead of the file (a 48 MB model needed 10 GB in one
//! allocation as a single parse). Every piece starts where the last ended and the pieces'
//! rules together accept exactly what the `file` rule does, so on a valid file the tree and
//! the diagnostics are those of a whole-file parse, and the first syntax error is the one a
//! whole-file parse reports.
//!
//! Parsing never stops: a piece that fails is reported, skipped up to the synchronisation
//! point [`recover`](super::recover) finds, and parsing goes on from there. The tree holds
//! every item that parsed and the diagnostics every syntax error, each reported where pest
//! met it.

use pest::Parser;
use pest::iterators::Pair;
use pest_derive::Parser;

use super::brackets;
use super::build::Builder;
use super::errors;
use super::recover::{self, Context, Resume};
use crate::ast;
use crate::diag::{Code, Diagnostic, FileId, Span};

#[derive(Parser)]
#[grammar = "syntax/grammar.pest"]
pub(super) struct EmtmParser;

/// More nested brackets than this are rejected before pest sees the text: no real model comes
/// close, and it keeps parser recursion (and the stack it needs) bounded on hostile input.
pub(super) const MAX_BRACKET_NESTING: usize = 64;

pub(super) fn parse_file(file: FileId, source: &str) -> (ast::File, Vec<Diagnostic>) {
    if let Some(diagnostic) = nesting_diagnostic(file, source) {
        let whole = Span::new(file, 0, source.len());
        let empty = ast::File {
            items: Vec::new(),
            skipped: vec![whole],
        };
        return (empty, vec![diagnostic]);
    }
    let mut pieces = Pieces {
        source,
        offset: 0,
        builder: Builder::new(file, 0),
        items: Vec::new(),
        skipped: Vec::new(),
    };
    pieces.parse();
    let file = ast::File {
        items: pieces.items,
        skipped: pieces.skipped,
    };
    (file, pieces.builder.finish())
}

/// A pest error and the offset of the text it is about (boxed: pest's error is large).
type PieceError = Box<(usize, pest::error::Error<Rule>)>;

/// A file being parsed piece by piece.
struct Pieces<'s> {
    source: &'s str,
    /// Where the next piece starts.
    offset: usize,
    builder: Builder,
    /// The top-level items complete so far.
    items: Vec<ast::TopItem>,
    /// The text skipped after each syntax error.
    skipped: Vec<Span>,
}

impl<'s> Pieces<'s> {
    /// Parse up to the end, past every syntax error.
    fn parse(&mut self) {
        loop {
            let start = skip_trivia(self.source, self.offset);
            let rest = &self.source[start..];
            let item = if starts_with_word(rest, "model") {
                self.model()
            } else if starts_with_word(rest, "component") {
                self.component()
            } else {
                match self.piece(Rule::top_entry) {
                    Ok(entry) => {
                        let end = self.builder.base() + entry.as_span().end();
                        let Some(item) = only_child(entry).filter(|c| c.as_rule() != Rule::EOI)
                        else {
                            return;
                        };
                        self.offset = end;
                        Ok(self.builder.top_item(item))
                    }
                    Err(error) => Err(error),
                }
            };
            match item {
                Ok(item) => self.items.extend(item),
                Err(error) => {
                    self.recover(start, &error, Context::Top);
                }
            }
        }
    }

    /// Report a failed piece that starts at `start` and go on at the synchronisation point.
    fn recover(
        &mut self,
        start: usize,
        error: &(usize, pest::error::Error<Rule>),
        context: Context,
    ) -> Resume {
        let (base, error) = error;
        let at = base + errors::offset(error);
        let diagnostic = errors::from_pest_at(self.builder.file, self.source, *base, error);
        self.builder.diagnostics.push(diagnostic);
        let mut resume = recover::resume(self.source, start, at, context);
        // Every failed piece is skipped with at least its first character, so that parsing
        // always moves on.
        if resume.offset <= start && !resume.ends_block {
            let step = self.source[start..]
                .chars()
                .next()
                .map_or(0, char::len_utf8);
            resume.offset = (start + step).min(self.source.len());
        }
        let end = resume.offset.max(start);
        self.skipped.push(Span::new(self.builder.file, start, end));
        self.offset = end;
        resume
    }

    fn model(&mut self) -> Result<Option<ast::TopItem>, PieceError> {
        let head = self.piece(Rule::model_head)?;
        let (start, name) = self.builder.model_head(head.clone());
        self.offset = self.builder.base() + head.as_span().end();
        let (items, end) = self.block(true);
        let span = Span::new(self.builder.file, start, end);
        Ok(Some(ast::TopItem::Model(ast::Model { name, items, span })))
    }

    fn component(&mut self) -> Result<Option<ast::TopItem>, PieceError> {
        let head = self.piece(Rule::component_head)?;
        let (start, name, params) = self.builder.component_head(head.clone());
        self.offset = self.builder.base() + head.as_span().end();
        let (items, end) = self.block(params.is_some());
        let span = Span::new(self.builder.file, start, end);
        Ok(params.map(|params| {
            ast::TopItem::Component(ast::Component {
                name,
                params,
                items,
                span,
            })
        }))
    }

    /// The items of a block up to and including its `}`, built only if `build`, and where the
    /// block ends: after its `}`, or after its last text when the `}` is missing.
    fn block(&mut self, build: bool) -> (Vec<ast::Item>, usize) {
        let mut items = Vec::new();
        loop {
            let start = skip_trivia(self.source, self.offset);
            match self.piece(Rule::block_entry) {
                Ok(entry) => {
                    self.offset = self.builder.base() + entry.as_span().end();
                    match only_child(entry) {
                        Some(child) if child.as_rule() == Rule::item => {
                            if build {
                                items.extend(self.builder.block_item(child));
                            }
                        }
                        _ => return (items, self.offset),
                    }
                }
                Err(error) => {
                    if self.recover(start, &error, Context::Block).ends_block {
                        // A block left open runs to the end of the text, where an editor's
                        // cursor may be inside it, or up to the next top-level item.
                        let end = if self.offset == self.source.len() {
                            self.offset
                        } else {
                            self.source[..self.offset].trim_end().len()
                        };
                        return (items, end);
                    }
                }
            }
        }
    }

    /// Parse `rule` at the current offset; the builder is based there.
    fn piece(&mut self, rule: Rule) -> Result<Pair<'s, Rule>, PieceError> {
        let rest = &self.source[self.offset..];
        let mut pairs = match EmtmParser::parse(rule, rest) {
            Ok(pairs) => pairs,
            Err(error) => return Err(self.piece_error(rule, rest, error)),
        };
        self.builder.rebase(self.offset);
        match pairs.next() {
            Some(pair) => Ok(pair),
            None => panic!("invariant: a successful parse of {rule:?} yields its pair"),
        }
    }

    /// The error of a piece as the whole-file parse reports it. pest reports a rule that fails
    /// where it starts as itself rather than by what it tried inside; a piece's rule starts at
    /// the piece, the whole-file parse's enclosing rule further back. So when a piece fails at
    /// its very start, it is parsed again behind a space, which moves its start back by one.
    /// At the start of the file the whole-file parse's rule starts there too: no retry.
    fn piece_error(&self, rule: Rule, rest: &str, error: pest::error::Error<Rule>) -> PieceError {
        if errors::offset(&error) != 0 || self.offset == 0 {
            return Box::new((self.offset, error));
        }
        match EmtmParser::parse(rule, &format!(" {rest}")) {
            Err(shifted) if errors::offset(&shifted) >= 1 => Box::new((self.offset - 1, shifted)),
            _ => Box::new((self.offset, error)),
        }
    }
}

/// The one child of an entry rule's pair (`SOI` yields none).
fn only_child(pair: Pair<'_, Rule>) -> Option<Pair<'_, Rule>> {
    pair.into_inner().next()
}

/// Whether `text` starts with keyword `word` (not followed by a name character).
fn starts_with_word(text: &str, word: &str) -> bool {
    text.strip_prefix(word).is_some_and(|after| {
        !after
            .bytes()
            .next()
            .is_some_and(|b| b.is_ascii_alphanumeric() || b == b'_')
    })
}

/// The offset after the whitespace and comments at `offset`, by the grammar's `WHITESPACE` and
/// `COMMENT`; an unclosed `/*` is not skipped (it is an error the next piece reports).
fn skip_trivia(source: &str, mut offset: usize) -> usize {
    let bytes = source.as_bytes();
    loop {
        match bytes.get(offset..) {
            Some([b' ' | b'\t' | b'\r' | b'\n', ..]) => offset += 1,
            Some([b'/', b'/', ..]) => {
                offset = source[offset..]
                    .find('\n')
                    .map_or(source.len(), |i| offset + i);
            }
            Some([b'/', b'*', ..]) => match source[offset + 2..].find("*/") {
                Some(i) => offset += 2 + i + 2,
                None => return offset,
            },
            _ => return offset,
        }
    }
}

pub(super) fn parse_expression(file: FileId, source: &str) -> (Option<ast::Expr>, Vec<Diagnostic>) {
    if let Some(diagnostic) = nesting_diagnostic(file, source) {
        return (None, vec![diagnostic]);
    }
    match EmtmParser::parse(Rule::expression, source) {
        Ok(mut pairs) => {
            let mut builder = Builder::new(file, 0);
            let expr = pairs.next().and_then(|pair| builder.expression_entry(pair));
            (expr, builder.finish())
        }
        Err(error) => (None, vec![errors::from_pest(file, source, &error)]),
    }
}

pub(super) fn nesting_diagnostic(file: FileId, source: &str) -> Option<Diagnostic> {
    let offset = brackets::first_too_deep(source, MAX_BRACKET_NESTING)?;
    let end = offset + 1;
    Some(
        Diagnostic::new(
            Code::SyntaxError,
            format!("brackets are nested more than {MAX_BRACKET_NESTING} levels deep"),
        )
        .primary(Span::new(file, offset, end), "too deeply nested")
        .help("split the expression with `let` bindings"),
    )
}
