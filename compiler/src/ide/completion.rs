//! Completion candidates: names in scope, members after `.`, component parameters inside an
//! instance's argument list, units after a number or `:`, enum variants, built-in functions
//! and item keywords.

use super::analysis::{Analysis, SymbolRef};
use super::names::{in_comment_or_string, is_ident_char, name_at};
use super::symbols::SymbolKind;
use crate::lexicon::{self, Role};
use crate::units::{CATALOGUE, COMMON_PREFIXED};

/// What a candidate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CompletionKind {
    Symbol(SymbolKind),
    Unit,
    Function,
    Constant,
    Keyword,
}

/// One completion candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Completion {
    pub label: String,
    pub kind: CompletionKind,
    pub detail: Option<String>,
    /// Text to insert instead of the label (`k = ` for a component parameter).
    pub insert: Option<String>,
}

/// The candidates at byte `offset` of the root file.
pub fn completions(analysis: &Analysis, offset: usize) -> Vec<Completion> {
    let source = &analysis.root().source;
    let offset = super::lines::floor_char_boundary(source, offset);
    if in_comment_or_string(source, offset) {
        return Vec::new();
    }
    let prefix_start = source[..offset]
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_ident_char(*c))
        .last()
        .map_or(offset, |(i, _)| i);
    let prefix = &source[prefix_start..offset];
    let before = &source[..prefix_start];
    let container = analysis.root().symbols.container_at(offset);

    if before.ends_with('.') {
        return members(analysis, container, prefix_start - 1);
    }
    if is_unit_position(before) {
        return unit_candidates(prefix);
    }
    let statement = statement_text(before);
    let words: Vec<&str> = statement
        .split(|c: char| c.is_whitespace() || c == ':')
        .filter(|w| !w.is_empty())
        .collect();
    let trimmed = before.trim_end();
    if trimmed.ends_with(':') {
        match words.first().copied() {
            Some("instance") if words.len() == 2 => return components(analysis),
            Some("discrete") if words.len() == 2 => return enums(analysis),
            Some("joint") if words.len() == 2 => {
                return keywords(lexicon::JOINT_KINDS.iter().copied());
            }
            Some("param" | "let" | "state" | "output") => return unit_candidates(prefix),
            Some("component") => {
                let mut list = unit_candidates(prefix);
                list.extend(keywords(lexicon::COMPONENT_PARAM_KINDS.iter().copied()));
                return list;
            }
            _ => {}
        }
    }
    if in_table_kind(statement, trimmed) {
        return unit_candidates(prefix);
    }
    if let Some(list) = instance_arguments(analysis, statement, trimmed) {
        return list;
    }
    if let Some(list) = flow_endpoints(analysis, container, statement, trimmed) {
        return list;
    }
    if trimmed.is_empty() || trimmed.ends_with([';', '{', '}']) {
        let mut list = if container.is_some() {
            keywords(lexicon::keywords(Role::Item))
        } else {
            keywords(lexicon::keywords(Role::TopItem))
        };
        if container.is_some() {
            list.extend(scope(analysis, container));
        }
        return list;
    }
    let mut list = scope(analysis, container);
    for (file, f) in analysis.files.iter().enumerate() {
        for (symbol, s) in f.symbols.symbols.iter().enumerate() {
            if s.kind == SymbolKind::Variant {
                list.push(candidate(analysis, SymbolRef { file, symbol }));
            }
        }
    }
    list.extend(lexicon::FUNCTIONS.iter().map(|f| Completion {
        label: f.name.to_owned(),
        kind: CompletionKind::Function,
        detail: Some(f.signature.to_owned()),
        insert: None,
    }));
    list.extend(lexicon::CONSTANTS.iter().map(|(name, meaning)| Completion {
        label: (*name).to_owned(),
        kind: CompletionKind::Constant,
        detail: Some((*meaning).to_owned()),
        insert: None,
    }));
    list.extend(keywords(lexicon::keywords(Role::Expression)));
    list
}

fn keywords<'w>(words: impl IntoIterator<Item = &'w str>) -> Vec<Completion> {
    words
        .into_iter()
        .map(|w| Completion {
            label: w.to_owned(),
            kind: CompletionKind::Keyword,
            detail: None,
            insert: None,
        })
        .collect()
}

fn candidate(analysis: &Analysis, r: SymbolRef) -> Completion {
    let s = analysis.symbol(r);
    let detail = match (&s.unit, &s.detail) {
        (Some(unit), _) => format!("{} · {unit}", s.kind.keyword()),
        (None, Some(detail)) => format!("{} · {detail}", s.kind.keyword()),
        (None, None) => s.kind.keyword().to_owned(),
    };
    Completion {
        label: s.name.clone(),
        kind: CompletionKind::Symbol(s.kind),
        detail: Some(detail),
        insert: None,
    }
}

fn scope(analysis: &Analysis, container: Option<usize>) -> Vec<Completion> {
    let Some(container) = container else {
        return Vec::new();
    };
    analysis
        .root()
        .symbols
        .scope(container)
        .map(|(symbol, _)| candidate(analysis, SymbolRef { file: 0, symbol }))
        .collect()
}

fn members(analysis: &Analysis, container: Option<usize>, dot: usize) -> Vec<Completion> {
    let source = &analysis.root().source;
    let Some(at) = name_at(source, dot) else {
        return Vec::new();
    };
    let names = at.names();
    let refs = if names.get(..=at.index) == Some(&["world"][..]) {
        container.map_or_else(Vec::new, |c| analysis.world_markers(0, c))
    } else {
        match analysis.resolve_path(0, container, &names, at.index) {
            Some(target) => analysis.members(target),
            None => Vec::new(),
        }
    };
    let mut list: Vec<Completion> = refs.into_iter().map(|r| candidate(analysis, r)).collect();
    // `expr.x` picks a vector component.
    if list.is_empty() || names.get(at.index).is_some_and(|_| false) {
        list.extend(keywords(["x", "y", "z"]));
    }
    list
}

/// Whether a unit is expected after `before`: after a number or a vector and a space, or
/// after `*` / `/` inside such a unit.
fn is_unit_position(before: &str) -> bool {
    let trimmed = before.trim_end_matches([' ', '\t']);
    if trimmed.len() < before.len() {
        return trimmed.ends_with(|c: char| c.is_ascii_digit() || c == ']');
    }
    if !before.ends_with(['*', '/']) {
        return false;
    }
    // Back over the unit written so far (`kN*`, `m/s^2/`).
    let token_start = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_ident_char(*c) || matches!(c, '*' | '/' | '^' | '-'))
        .last()
        .map_or(before.len(), |(i, _)| i);
    let token = &before[token_start..];
    if token.starts_with(|c: char| c.is_ascii_digit()) {
        return token
            .trim_start_matches(|c: char| c.is_ascii_digit() || c == '.')
            .starts_with(is_ident_char);
    }
    let ahead = &before[..token_start];
    let ahead_trimmed = ahead.trim_end_matches([' ', '\t']);
    (ahead_trimmed.len() < ahead.len()
        && ahead_trimmed.ends_with(|c: char| c.is_ascii_digit() || c == ']'))
        || ahead_trimmed.ends_with(':')
}

fn unit_candidates(prefix: &str) -> Vec<Completion> {
    let mut list = Vec::new();
    let mut push = |label: String, name: String, dim: String| {
        if label.starts_with(prefix) && !list.iter().any(|c: &Completion| c.label == label) {
            list.push(Completion {
                label,
                kind: CompletionKind::Unit,
                detail: Some(format!("{name} · {dim}")),
                insert: None,
            });
        }
    };
    for entry in &CATALOGUE {
        push(
            entry.symbol.to_owned(),
            entry.name.to_owned(),
            entry.dim.describe(),
        );
    }
    for entry in &CATALOGUE {
        for p in entry.prefixes {
            let label = format!("{}{}", p.symbol, entry.symbol);
            // Without a prefix typed, only the common prefixed forms are offered.
            if prefix.is_empty() && !COMMON_PREFIXED.contains(&label.as_str()) {
                continue;
            }
            push(
                label,
                format!("{}{}", p.name, entry.name),
                entry.dim.describe(),
            );
        }
    }
    list
}

fn components(analysis: &Analysis) -> Vec<Completion> {
    top_level(analysis, SymbolKind::Component)
}

fn enums(analysis: &Analysis) -> Vec<Completion> {
    let mut list = top_level(analysis, SymbolKind::Enum);
    list.extend(keywords(lexicon::DISCRETE_TYPES.iter().copied()));
    list
}

fn top_level(analysis: &Analysis, kind: SymbolKind) -> Vec<Completion> {
    let mut list = Vec::new();
    for (file, f) in analysis.files.iter().enumerate() {
        for (symbol, s) in f.symbols.children(None) {
            if s.kind == kind {
                list.push(candidate(analysis, SymbolRef { file, symbol }));
            }
        }
    }
    list
}

/// The text of the statement `before` ends in: after the last `;`, `{` or `}`.
fn statement_text(before: &str) -> &str {
    let start = before.rfind([';', '{', '}']).map_or(0, |i| i + 1);
    before[start..].trim_start()
}

/// At a unit of a component's `table(X -> Y)` parameter: after `table(` or its `->`.
fn in_table_kind(statement: &str, trimmed: &str) -> bool {
    if !statement.starts_with("component") {
        return false;
    }
    let Some(open) = statement.rfind("table(") else {
        return false;
    };
    let inside = &statement[open..];
    !inside.contains(')') && (trimmed.ends_with("table(") || trimmed.ends_with("->"))
}

/// At an endpoint of `flow name(A -> B)`: the nodes in scope, the `node` parameters, and the
/// instances whose nodes `inst.node` names.
fn flow_endpoints(
    analysis: &Analysis,
    container: Option<usize>,
    statement: &str,
    trimmed: &str,
) -> Option<Vec<Completion>> {
    let at_endpoint = trimmed.ends_with('(') || trimmed.ends_with("->");
    if !statement.starts_with("flow") || !at_endpoint || statement.contains(')') {
        return None;
    }
    let container = container?;
    let list = analysis
        .root()
        .symbols
        .scope(container)
        .filter(|(_, s)| match s.kind {
            SymbolKind::Node | SymbolKind::Instance => true,
            SymbolKind::ComponentParam => s.unit.as_deref() == Some("node"),
            _ => false,
        })
        .map(|(symbol, _)| candidate(analysis, SymbolRef { file: 0, symbol }))
        .collect();
    Some(list)
}

/// Inside `instance name: Component(` at an argument name: the component's parameters not
/// given yet.
fn instance_arguments(
    analysis: &Analysis,
    statement: &str,
    trimmed: &str,
) -> Option<Vec<Completion>> {
    if !statement.starts_with("instance") || !trimmed.ends_with(['(', ',']) {
        return None;
    }
    let open = statement.find('(')?;
    let component = statement[..open]
        .rsplit([':', ' '])
        .find(|w| !w.is_empty())?;
    let component = analysis.component(component.trim())?;
    let given: Vec<&str> = statement[open + 1..]
        .split(',')
        .filter_map(|arg| arg.split_once('=').map(|(name, _)| name.trim()))
        .collect();
    let list = analysis.files[component.file]
        .symbols
        .children(Some(component.symbol))
        .filter(|(_, s)| s.kind == SymbolKind::ComponentParam && !given.contains(&s.name.as_str()))
        .map(|(symbol, s)| Completion {
            insert: Some(format!("{} = ", s.name)),
            ..candidate(
                analysis,
                SymbolRef {
                    file: component.file,
                    symbol,
                },
            )
        })
        .collect();
    Some(list)
}
