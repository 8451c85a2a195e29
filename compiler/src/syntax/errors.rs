//! Turning pest's errors into diagnostics a user can act on.
//!
//! pest reports the rules it tried at the furthest position it reached. Each rule is mapped to
//! readable text (a token in backticks, or a category such as "a name"), duplicates are
//! dropped and operators collapse into "an operator", giving messages such as
//! ``expected `;` or an operator``. The primary label says what was found there instead. A few
//! common situations get extra help: an unclosed block comment, an unclosed bracket at the end
//! of the file, a keyword used as a name, and a unit written with a space inside.

use pest::error::{Error, ErrorVariant, InputLocation};

use super::brackets;
use super::parse::Rule;
use crate::diag::{Code, Diagnostic, FileId, Span};
use crate::lexicon::{self, Role};

/// The byte offset pest stopped at.
pub(super) fn offset(error: &Error<Rule>) -> usize {
    match error.location {
        InputLocation::Pos(offset) => offset,
        InputLocation::Span((start, _)) => start,
    }
}

pub(super) fn from_pest(file: FileId, source: &str, error: &Error<Rule>) -> Diagnostic {
    from_pest_at(file, source, 0, error)
}

/// [`from_pest`] for an error of parsing `source[base..]`.
pub(super) fn from_pest_at(
    file: FileId,
    source: &str,
    base: usize,
    error: &Error<Rule>,
) -> Diagnostic {
    let offset = (base + offset(error)).min(source.len());
    let rest = source.get(offset..).unwrap_or_default();
    let found = Found::at(rest);
    let found_span = Span::new(file, offset, offset + found.len);

    if rest.starts_with("/*") {
        return Diagnostic::new(Code::SyntaxError, "unclosed block comment")
            .primary(
                Span::new(file, offset, offset + 2),
                "this comment is never closed",
            )
            .help("close it with `*/`");
    }

    let positives: &[Rule] = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => positives,
        ErrorVariant::CustomError { .. } => {
            // pest's own guards: the call budget or the native stack ran out.
            return Diagnostic::new(Code::SyntaxError, "the text is nested too deeply to parse")
                .primary(found_span, "parsing stopped here")
                .help("split the expression with `let` bindings");
        }
    };

    let expected = expected_list(positives);
    let message = if expected.is_empty() {
        format!("unexpected {}", found.description)
    } else {
        format!("expected {}", join_alternatives(&expected))
    };
    let expects_name = expected.contains(&"a name");
    let found_keyword = found.is_keyword && expects_name;
    let label = if found_keyword {
        format!(
            "{} is a keyword and cannot be used as a name",
            found.description
        )
    } else {
        format!("found {}", found.description)
    };
    let mut diagnostic = Diagnostic::new(Code::SyntaxError, message).primary(found_span, label);

    // At the end of the file, or at a top-level item inside a block, a bracket before is
    // still open.
    let word = rest.get(..found.len).unwrap_or_default();
    let unclosed_before = found.is_end || (found.is_word && lexicon::has_role(word, Role::TopItem));
    if unclosed_before
        && expected
            .iter()
            .any(|text| matches!(*text, "`}`" | "`)`" | "`]`"))
        && let Some((open_offset, open_char)) =
            brackets::innermost_unclosed(source.get(..offset).unwrap_or(source))
    {
        diagnostic = diagnostic.secondary(
            Span::new(file, open_offset, open_offset + 1),
            format!("this `{open_char}` is never closed"),
        );
    }
    // A missing `;` is found only at the next line's first token; point at where it belongs.
    if expected.contains(&"`;`")
        && let Some(end) = end_of_previous_line_token(source, offset)
    {
        let start = source[..end]
            .char_indices()
            .next_back()
            .map_or(end, |(index, _)| index);
        diagnostic = diagnostic.secondary(Span::new(file, start, end), "expected `;` after this");
    }
    let expects_operator = expected.contains(&OPERATOR);
    if found_keyword {
        diagnostic = diagnostic.help("choose another name; `spec/syntax.md` lists the keywords");
    } else if lexicon::has_role(word, Role::Item) && expected.contains(&"`model`") {
        diagnostic = diagnostic.help(format!(
            "`{word}` declares an item, which belongs inside a `model` or `component` block"
        ));
    } else if expects_operator
        && found.is_word
        && let Some(unit) = unit_before(source, offset)
    {
        diagnostic = diagnostic.help(format!(
            "a unit is written without spaces: `{unit}*{word}` or `{unit}/{word}`"
        ));
    } else if expects_operator && rest.starts_with("1/") && unit_before(source, offset).is_none() {
        diagnostic = diagnostic.help(
            "a unit after a number starts with a unit name: write `2 Hz`, `2 rad/s` or `2 / 1 s`",
        );
    } else if expects_operator && rest.starts_with('(') && is_after_dotted_path(source, offset) {
        diagnostic = diagnostic
            .help("only a plain name can be called; a dotted name such as `a.b` is a path");
    }
    diagnostic
}

/// The readable alternatives, without duplicates, tokens first and operators last.
fn expected_list(positives: &[Rule]) -> Vec<&'static str> {
    let mut entries: Vec<(Class, &'static str)> = Vec::new();
    for rule in positives {
        let Some(entry) = describe(*rule) else {
            continue;
        };
        if !entries.iter().any(|(_, text)| *text == entry.1) {
            entries.push(entry);
        }
    }
    // After a literal (where operators may follow too) a unit is always possible; saying so
    // every time would hide the useful alternatives.
    if entries.iter().any(|(class, _)| *class == Class::Operator) {
        entries.retain(|(_, text)| *text != UNIT);
    }
    entries.sort_by_key(|(class, _)| *class);
    entries.into_iter().map(|(_, text)| text).collect()
}

fn join_alternatives(alternatives: &[&str]) -> String {
    match alternatives {
        [] => String::new(),
        [only] => (*only).to_owned(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Token,
    Category,
    Operator,
    End,
}

const UNIT: &str = "a unit";
const OPERATOR: &str = "an operator";

/// How a rule reads in "expected ..."; `None` for rules pest never reports on their own.
fn describe(rule: Rule) -> Option<(Class, &'static str)> {
    use Class::{Category, End, Operator, Token};
    let entry = match rule {
        Rule::EOI => (End, "end of file"),
        Rule::ident | Rule::path | Rule::body_ref | Rule::callee => (Category, "a name"),
        Rule::number | Rule::number_lit => (Category, "a number"),
        Rule::string | Rule::string_text => (Category, "a file name in quotes"),
        Rule::unit | Rule::unit_factor | Rule::annot_unit | Rule::unit_one => (Category, UNIT),
        Rule::expr
        | Rule::if_expr
        | Rule::or_expr
        | Rule::and_expr
        | Rule::not_expr
        | Rule::cmp_expr
        | Rule::add_expr
        | Rule::mul_expr
        | Rule::unary_expr
        | Rule::pow_expr
        | Rule::postfix_expr
        | Rule::call
        | Rule::call_body
        | Rule::paren_expr
        | Rule::vector
        | Rule::vector_body
        | Rule::time
        | Rule::expression => (Category, "an expression"),
        Rule::item
        | Rule::param_item
        | Rule::let_item
        | Rule::state_item
        | Rule::output_item
        | Rule::der_item
        | Rule::gravity_item
        | Rule::world_item
        | Rule::body_item
        | Rule::joint_item
        | Rule::point_mass_item
        | Rule::spring_item
        | Rule::actuator_item
        | Rule::drive_item
        | Rule::table_item
        | Rule::instance_item
        | Rule::simulation_item => (Category, "an item"),
        Rule::use_item
        | Rule::component
        | Rule::model
        | Rule::file
        | Rule::leading_item
        | Rule::top_entry
        | Rule::model_head
        | Rule::component_head => (Category, "`use`, `component` or `model`"),
        Rule::block_entry | Rule::timeline_head | Rule::simulation_head | Rule::sampling_head => {
            (Category, "an item")
        }
        Rule::timeline_entry | Rule::event_start => (Token, "`event`"),
        Rule::action_entry => (Category, "an action"),
        Rule::property_entry => (Category, "a property"),
        Rule::sampling_piece => (Category, "a sampling entry"),
        Rule::component_param => (Category, "a parameter"),
        Rule::table_kind => (Token, "`table`"),
        Rule::argument => (Category, "an argument"),
        Rule::property => (Category, "a property"),
        Rule::marker => (Token, "`marker`"),
        Rule::op_or
        | Rule::op_and
        | Rule::op_cmp
        | Rule::op_add
        | Rule::op_mul
        | Rule::op_pow
        | Rule::unit_op => (Operator, OPERATOR),
        Rule::op_not => (Token, "`not`"),
        Rule::op_neg => (Token, "`-`"),
        Rule::semi => (Token, "`;`"),
        Rule::colon => (Token, "`:`"),
        Rule::comma => (Token, "`,`"),
        Rule::assign => (Token, "`=`"),
        Rule::arrow => (Token, "`->`"),
        Rule::lparen => (Token, "`(`"),
        Rule::rparen => (Token, "`)`"),
        Rule::lbrace => (Token, "`{`"),
        Rule::rbrace => (Token, "`}`"),
        Rule::lbracket => (Token, "`[`"),
        Rule::rbracket => (Token, "`]`"),
        Rule::kw_model => (Token, "`model`"),
        Rule::kw_component => (Token, "`component`"),
        Rule::kw_use => (Token, "`use`"),
        Rule::kw_param => (Token, "`param`"),
        Rule::kw_let => (Token, "`let`"),
        Rule::kw_state => (Token, "`state`"),
        Rule::kw_der => (Token, "`der`"),
        Rule::kw_gravity => (Token, "`gravity`"),
        Rule::kw_world => (Token, "`world`"),
        Rule::kw_body => (Token, "`body`"),
        Rule::kw_marker => (Token, "`marker`"),
        Rule::kw_joint => (Token, "`joint`"),
        Rule::kw_revolute => (Token, "`revolute`"),
        Rule::kw_prismatic => (Token, "`prismatic`"),
        Rule::kw_fixed => (Token, "`fixed`"),
        Rule::kw_point_mass => (Token, "`point_mass`"),
        Rule::kw_point => (Token, "`point`"),
        Rule::kw_on => (Token, "`on`"),
        Rule::kw_spring => (Token, "`spring`"),
        Rule::kw_actuator => (Token, "`actuator`"),
        Rule::kw_drive => (Token, "`drive`"),
        Rule::kw_table => (Token, "`table`"),
        Rule::kw_linear => (Token, "`linear`"),
        Rule::kw_cubic => (Token, "`cubic`"),
        Rule::kw_output => (Token, "`output`"),
        Rule::kw_instance => (Token, "`instance`"),
        Rule::kw_simulation => (Token, "`simulation`"),
        Rule::kw_if => (Token, "`if`"),
        Rule::kw_then => (Token, "`then`"),
        Rule::kw_else => (Token, "`else`"),
        Rule::kw_time => (Token, "`time`"),
        Rule::kw_enum => (Token, "`enum`"),
        Rule::kw_discrete => (Token, "`discrete`"),
        Rule::kw_timeline => (Token, "`timeline`"),
        Rule::kw_match => (Token, "`match`"),
        Rule::kw_true => (Token, "`true`"),
        Rule::kw_false => (Token, "`false`"),
        Rule::kw_event => (Token, "`event`"),
        Rule::kw_at => (Token, "`at`"),
        Rule::kw_after => (Token, "`after`"),
        Rule::kw_when => (Token, "`when`"),
        Rule::kw_crosses => (Token, "`crosses`"),
        Rule::kw_hysteresis => (Token, "`hysteresis`"),
        Rule::kw_reinit => (Token, "`reinit`"),
        Rule::kw_stop => (Token, "`stop`"),
        Rule::kw_log => (Token, "`log`"),
        Rule::kw_warn => (Token, "`warn`"),
        Rule::fat_arrow => (Token, "`=>`"),
        Rule::plus => (Token, "`+`"),
        Rule::wildcard => (Token, "`_`"),
        Rule::bool_lit => (Category, "`true` or `false`"),
        Rule::match_expr => (Category, "an expression"),
        Rule::match_arm => (Category, "a match arm"),
        Rule::pattern | Rule::signed_int | Rule::qualified_variant => (Category, "a pattern"),
        Rule::enum_item => (Category, "an item"),
        Rule::discrete_item
        | Rule::timeline_item
        | Rule::sampling_item
        | Rule::node_item
        | Rule::flow_item => (Category, "an item"),
        Rule::sampling_entry => (Category, "a sampling entry"),
        Rule::random_spec => (Category, "a distribution"),
        Rule::per_cycle => (Token, "`per cycle`"),
        Rule::correlation_entry => (Token, "`correlation`"),
        Rule::summary_entry => (Token, "`summary`"),
        Rule::rainflow_entry => (Token, "`rainflow`"),
        Rule::kw_sampling => (Token, "`sampling`"),
        Rule::kw_per => (Token, "`per`"),
        Rule::kw_cycle => (Token, "`cycle`"),
        Rule::kw_correlation => (Token, "`correlation`"),
        Rule::kw_summary => (Token, "`summary`"),
        Rule::kw_rainflow => (Token, "`rainflow`"),
        Rule::kw_node => (Token, "`node`"),
        Rule::kw_flow => (Token, "`flow`"),
        Rule::tilde => (Token, "`~`"),
        Rule::event => (Token, "`event`"),
        Rule::at_trigger | Rule::after_trigger | Rule::when_trigger => {
            (Category, "a trigger (`at`, `after` or `when`)")
        }
        Rule::crossing => (Category, "a condition"),
        Rule::reinit_action
        | Rule::reinit_target
        | Rule::stop_action
        | Rule::log_action
        | Rule::warn_action
        | Rule::assign_action => (Category, "an action"),
        // Silent rules and the keyword set: pest never reports these.
        Rule::keyword
        | Rule::WHITESPACE
        | Rule::COMMENT
        | Rule::ident_char
        | Rule::unit_gap
        | Rule::top_item
        | Rule::component_params
        | Rule::param_kind
        | Rule::item_block
        | Rule::unit_annotation
        | Rule::prop_block
        | Rule::joint_kind
        | Rule::table_method
        | Rule::arguments
        | Rule::call_args
        | Rule::path_head
        | Rule::enum_variants
        | Rule::trigger
        | Rule::action
        // A field may follow any call, which would clutter every message after one.
        | Rule::field => return None,
    };
    Some(entry)
}

/// What stands at the error position, for the primary label.
struct Found {
    description: String,
    /// Length in bytes of the token the label covers.
    len: usize,
    is_end: bool,
    is_word: bool,
    is_keyword: bool,
}

impl Found {
    fn at(rest: &str) -> Found {
        let Some(first) = rest.chars().next() else {
            return Found {
                description: "end of file".to_owned(),
                len: 0,
                is_end: true,
                is_word: false,
                is_keyword: false,
            };
        };
        let is_word_char = |c: char| c.is_ascii_alphanumeric() || c == '_';
        if is_word_char(first) {
            let len = rest.find(|c: char| !is_word_char(c)).unwrap_or(rest.len());
            let word = rest.get(..len).unwrap_or_default();
            let is_keyword = lexicon::is_reserved(word);
            return Found {
                description: if is_keyword {
                    format!("`{word}`")
                } else if first.is_ascii_digit() {
                    format!("number `{word}`")
                } else {
                    format!("`{word}`")
                },
                len,
                is_end: false,
                is_word: !first.is_ascii_digit(),
                is_keyword,
            };
        }
        let description = match first {
            '\n' | '\r' => "end of line".to_owned(),
            '"' => "`\"`".to_owned(),
            c if c.is_control() || c.is_whitespace() => format!("`{}`", c.escape_default()),
            c => format!("`{c}`"),
        };
        Found {
            description,
            len: first.len_utf8(),
            is_end: false,
            is_word: false,
            is_keyword: false,
        }
    }
}

/// The unit just before `offset`, when the text there reads like `2 kg ` or `[..] m/s ` and
/// the error follows it: then the user most likely wrote a space inside a unit.
/// The end of the last token before `offset` when it lies on an earlier line than `offset`
/// (past spaces, blank lines and a `//` comment ending that line), else `None`.
fn end_of_previous_line_token(source: &str, offset: usize) -> Option<usize> {
    let before = source.get(..offset)?;
    let trimmed = before.trim_end();
    if !before[trimmed.len()..].contains('\n') {
        return None;
    }
    let line_start = trimmed.rfind('\n').map_or(0, |index| index + 1);
    let line = &trimmed[line_start..];
    // A line comment is not code; a `//` inside a string is rare enough to ignore here.
    let code = match line.find("//") {
        Some(comment) => line[..comment].trim_end(),
        None => line,
    };
    (!code.is_empty()).then(|| line_start + code.len())
}

fn unit_before(source: &str, offset: usize) -> Option<&str> {
    let before = source.get(..offset)?;
    let trimmed = before.trim_end_matches([' ', '\t']);
    if trimmed.len() == before.len() {
        return None;
    }
    let is_unit_char =
        |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '*' | '/' | '^' | '-');
    let unit_start = trimmed
        .rfind(|c: char| !is_unit_char(c))
        .map_or(0, |index| index + 1);
    let chunk = trimmed.get(unit_start..)?;
    // `450kg`: the unit is what follows the leading number.
    let unit = chunk.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.');
    let unit_is_attached = unit.len() < chunk.len();
    if !unit.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        return None;
    }
    let in_front = trimmed.get(..unit_start)?.trim_end_matches([' ', '\t']);
    let follows_literal = unit_is_attached
        || in_front.ends_with(|c: char| c.is_ascii_digit() || c == ']' || c == ')');
    follows_literal.then_some(unit)
}

/// Whether the text before `offset` ends with a dotted name such as `a.b`.
fn is_after_dotted_path(source: &str, offset: usize) -> bool {
    let Some(before) = source.get(..offset) else {
        return false;
    };
    let before = before.trim_end_matches([' ', '\t']);
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
    let start = before
        .rfind(|c: char| !is_path_char(c))
        .map_or(0, |index| index + 1);
    let path = before.get(start..).unwrap_or_default();
    path.contains('.') && path.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
}
