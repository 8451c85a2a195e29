//! The pest parser and the two entry points built on it.
//!
//! A file is parsed in pieces: each top-level item, except that a model or a component is
//! parsed as its head and then one item at a time, and a `timeline`, an event, a
//! `simulation` or a `sampling` block as its head and then one statement at a time. pest keeps two tokens of 40 bytes for every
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
use super::recover::{self, Level, Resume};
use crate::ast;
use crate::diag::{Code, Diagnostic, FileId, Span};

#[derive(Parser)]
#[grammar = "syntax/grammar.pest"]
pub(super) struct EmtmParser;

/// Parsing stops at this many syntax errors: more would not be read, and each costs pest a
/// scan of the text after it (to find the line of the error), which for a file of nothing but
/// errors would grow with the square of its length.
pub(super) const MAX_SYNTAX_ERRORS: usize = 100;

/// Parsing also stops once the failed pieces have handed pest this much text in all: in a
/// large file, after the first few errors.
const MAX_ERROR_TEXT: usize = 256 << 20;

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
        error_text: 0,
    };
    pieces.parse();
    let file = ast::File {
        items: pieces.items,
        skipped: pieces.skipped,
    };
    (file, pieces.builder.finish())
}

/// The items parsed a statement at a time.
#[derive(Clone, Copy)]
enum Statements {
    Timeline,
    Simulation,
    Sampling,
}

/// The blocks around a timeline's events, innermost first.
const TIMELINE: &[Level] = &[Level::Events, Level::Items, Level::Top];

/// How a block ended.
#[derive(Clone, Copy, Debug)]
struct BlockEnd {
    /// After its `}`, or after its text when the `}` is missing.
    end: usize,
    /// How many of the blocks around it end with it, their `}` missing too.
    outer: usize,
}

impl BlockEnd {
    fn closed(end: usize) -> BlockEnd {
        BlockEnd { end, outer: 0 }
    }

    /// How the enclosing block ends when this one ends it too.
    fn enclosing(self) -> Option<BlockEnd> {
        (self.outer > 0).then(|| BlockEnd {
            end: self.end,
            outer: self.outer - 1,
        })
    }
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
    /// The bytes of text handed to pest by the pieces that failed so far.
    error_text: usize,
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
                    self.recover(start, &error, &[Level::Top]);
                }
            }
        }
    }

    /// Report a failed piece that starts at `start`, in blocks of `levels` (innermost first),
    /// and go on at the synchronisation point.
    fn recover(
        &mut self,
        start: usize,
        error: &(usize, pest::error::Error<Rule>),
        levels: &[Level],
    ) -> Resume {
        let (base, error) = error;
        let at = base + errors::offset(error);
        let mut diagnostic = errors::from_pest_at(self.builder.file, self.source, *base, error);
        self.error_text += self.source.len() - self.offset;
        let enough =
            self.skipped.len() + 1 >= MAX_SYNTAX_ERRORS || self.error_text > MAX_ERROR_TEXT;
        let mut resume = if enough {
            diagnostic = diagnostic.note(format!(
                "parsing stopped here after {} syntax errors",
                self.skipped.len() + 1
            ));
            Resume {
                offset: self.source.len(),
                closes: levels.len() - 1,
            }
        } else {
            recover::resume(self.source, start, at, levels)
        };
        self.builder.diagnostics.push(diagnostic);
        // Every failed piece is skipped with at least its first character, so that parsing
        // always moves on.
        if resume.offset <= start && resume.closes == 0 {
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
        let (items, end) = self.items(true);
        let span = Span::new(self.builder.file, start, end.end);
        Ok(Some(ast::TopItem::Model(ast::Model { name, items, span })))
    }

    fn component(&mut self) -> Result<Option<ast::TopItem>, PieceError> {
        let head = self.piece(Rule::component_head)?;
        let (start, name, params) = self.builder.component_head(head.clone());
        self.offset = self.builder.base() + head.as_span().end();
        let (items, end) = self.items(params.is_some());
        let span = Span::new(self.builder.file, start, end.end);
        Ok(params.map(|params| {
            ast::TopItem::Component(ast::Component {
                name,
                params,
                items,
                span,
            })
        }))
    }

    /// The items of a model's or a component's block up to and including its `}`, built only
    /// if `build`. The items that hold statements are parsed a statement at a time.
    fn items(&mut self, build: bool) -> (Vec<ast::Item>, BlockEnd) {
        const LEVELS: &[Level] = &[Level::Items, Level::Top];
        let mut items = Vec::new();
        loop {
            let start = skip_trivia(self.source, self.offset);
            let rest = &self.source[start..];
            let statements = [
                ("timeline", Statements::Timeline),
                ("simulation", Statements::Simulation),
                ("sampling", Statements::Sampling),
            ]
            .into_iter()
            .find(|(word, _)| starts_with_word(rest, word));
            let parsed = match statements {
                Some((_, kind)) => self.statement_item(kind, build),
                None => self.piece(Rule::block_entry).map(|entry| {
                    self.offset = self.builder.base() + entry.as_span().end();
                    match only_child(entry) {
                        Some(child) if child.as_rule() == Rule::item => {
                            let item = if build {
                                self.builder.block_item(child)
                            } else {
                                None
                            };
                            (item, None)
                        }
                        _ => (None, Some(BlockEnd::closed(self.offset))),
                    }
                }),
            };
            match parsed {
                Ok((item, end)) => {
                    items.extend(item);
                    if let Some(end) = end {
                        return (items, end);
                    }
                }
                Err(error) => {
                    let resume = self.recover(start, &error, LEVELS);
                    if resume.closes > 0 {
                        return (items, self.open_end(resume.closes));
                    }
                }
            }
        }
    }

    /// A `timeline`, `simulation` or `sampling` item: its head, then its statements one piece
    /// at a time. Built only if `build`; as in a whole-file parse, a statement that cannot be
    /// built drops the item and the statements after it are not built. The end is `Some` when
    /// the model's block ends with the item, its `}` missing.
    fn statement_item(
        &mut self,
        kind: Statements,
        build: bool,
    ) -> Result<(Option<ast::Item>, Option<BlockEnd>), PieceError> {
        const STATEMENTS: &[Level] = &[Level::Statements, Level::Items, Level::Top];
        let head_rule = match kind {
            Statements::Timeline => Rule::timeline_head,
            Statements::Simulation => Rule::simulation_head,
            Statements::Sampling => Rule::sampling_head,
        };
        let head = self.piece(head_rule)?;
        let start = self.builder.head_start(head.clone());
        self.offset = self.builder.base() + head.as_span().end();
        let mut complete = true;
        let (item, end) = match kind {
            Statements::Timeline => {
                let mut events = Vec::new();
                let end = self.entries(Rule::timeline_entry, TIMELINE, |pieces, child| {
                    let building = build && complete;
                    let (event, end) = pieces.event(child, building);
                    match event {
                        Some(event) => events.push(event),
                        None => complete = false,
                    }
                    Some(end)
                });
                let span = Span::new(self.builder.file, start, end.end);
                (ast::Item::Timeline(ast::Timeline { events, span }), end)
            }
            Statements::Simulation => {
                let mut props = Vec::new();
                let end = self.entries(Rule::property_entry, STATEMENTS, |pieces, child| {
                    if build && complete {
                        match pieces.builder.property(child) {
                            Some(property) => props.push(property),
                            None => complete = false,
                        }
                    }
                    None
                });
                let span = Span::new(self.builder.file, start, end.end);
                (ast::Item::Simulation(ast::Simulation { props, span }), end)
            }
            Statements::Sampling => {
                let mut entries = Vec::new();
                let end = self.entries(Rule::sampling_piece, STATEMENTS, |pieces, child| {
                    if build && complete {
                        match pieces.builder.sampling_entry(child) {
                            Some(entry) => entries.push(entry),
                            None => complete = false,
                        }
                    }
                    None
                });
                let span = Span::new(self.builder.file, start, end.end);
                (ast::Item::Sampling(ast::Sampling { entries, span }), end)
            }
        };
        let item = (build && complete).then_some(item);
        Ok((item, end.enclosing()))
    }

    /// An event of a timeline from its head `child`, then its actions one piece at a time;
    /// `None` when it is not built or cannot be.
    fn event(&mut self, child: Pair<'s, Rule>, build: bool) -> (Option<ast::Event>, BlockEnd) {
        const ACTIONS: &[Level] = &[Level::Statements, Level::Events, Level::Items, Level::Top];
        let (start, name, trigger) = if build {
            let (start, name, trigger) = self.builder.event_start(child);
            (start, Some(name), trigger)
        } else {
            (0, None, None)
        };
        let mut actions = Vec::new();
        let mut complete = trigger.is_some();
        let end = self.entries(Rule::action_entry, ACTIONS, |pieces, child| {
            if build && complete {
                match pieces.builder.action(child) {
                    Some(action) => actions.push(action),
                    None => complete = false,
                }
            }
            None
        });
        let event = match (name, trigger) {
            (Some(name), Some(trigger)) if complete => Some(ast::Event {
                name,
                trigger,
                actions,
                span: Span::new(self.builder.file, start, end.end),
            }),
            _ => None,
        };
        (event, end)
    }

    /// The entries of a block of `levels[0]`, one piece of `rule` each, up to its `}`. `each`
    /// takes an entry's child (not the `}`); for an entry that is a block itself it returns
    /// how that block ended, and when that block's end ends this one too, so does the loop.
    fn entries(
        &mut self,
        rule: Rule,
        levels: &[Level],
        mut each: impl FnMut(&mut Pieces<'s>, Pair<'s, Rule>) -> Option<BlockEnd>,
    ) -> BlockEnd {
        loop {
            let start = skip_trivia(self.source, self.offset);
            match self.piece(rule) {
                Ok(entry) => {
                    self.offset = self.builder.base() + entry.as_span().end();
                    match only_child(entry) {
                        Some(child) if child.as_rule() != Rule::rbrace => {
                            if let Some(inner) = each(self, child).and_then(BlockEnd::enclosing) {
                                return inner;
                            }
                        }
                        _ => return BlockEnd::closed(self.offset),
                    }
                }
                Err(error) => {
                    let resume = self.recover(start, &error, levels);
                    if resume.closes > 0 {
                        return self.open_end(resume.closes);
                    }
                }
            }
        }
    }

    /// The end of a block whose `}` is missing, where `closes` blocks end (it the first of
    /// them). A block left open runs to the end of the text, where an editor's cursor may be
    /// inside it, or up to the item that follows it.
    fn open_end(&self, closes: usize) -> BlockEnd {
        let end = if self.offset == self.source.len() {
            self.offset
        } else {
            self.source[..self.offset].trim_end().len()
        };
        BlockEnd {
            end,
            outer: closes - 1,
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
