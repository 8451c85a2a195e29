//! Completion candidates: names in scope, members after `.`, component parameters inside an
//! instance's argument list, units after a number or `:`, enum variants, built-in functions
//! and item keywords.

use super::analysis::{Analysis, SymbolRef};
use super::names::{in_comment_or_string, is_ident_char, name_at};
use super::symbols::SymbolKind;
use crate::ast;
use crate::check::{DeclId, Port};
use crate::diag::{FileId, Span};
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
    let container = analysis.container_at(offset);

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
    list.extend(
        declarations(analysis, |d| d.kind == SymbolKind::Variant).map(|r| candidate(analysis, r)),
    );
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

/// The declarations of every file, by file and in source order, that `keep` accepts.
fn declarations<'a>(
    analysis: &'a Analysis,
    keep: impl Fn(&crate::check::Decl) -> bool + 'a,
) -> impl Iterator<Item = SymbolRef> + 'a {
    let checked = &analysis.checked;
    (0..analysis.files.len())
        .flat_map(move |file| checked.file_decls(FileId(file as u32)).map(DeclId))
        .filter(move |&d| keep(checked.decl(d)))
        .filter_map(|d| analysis.symbol_of(d))
}

fn scope(analysis: &Analysis, container: Option<DeclId>) -> Vec<Completion> {
    let Some(container) = container else {
        return Vec::new();
    };
    analysis
        .scope(container)
        .into_iter()
        .map(|r| candidate(analysis, r))
        .collect()
}

/// After `NAME.`: what the name, bound as the check binds a name written there, has as
/// members.
fn members(analysis: &Analysis, container: Option<DeclId>, dot: usize) -> Vec<Completion> {
    let source = &analysis.root().source;
    let Some(at) = name_at(source, dot) else {
        return Vec::new();
    };
    let refs = match container {
        Some(c) if at.index == 0 && at.segments[0].0 == "world" => analysis.world_markers(c),
        Some(c) => {
            // The text being typed may not have parsed: the name is read from the text.
            let segments: Vec<ast::Ident> = at.segments[..=at.index]
                .iter()
                .map(|(name, start, end)| ast::Ident {
                    name: name.clone(),
                    span: Span::new(FileId(0), *start, *end),
                })
                .collect();
            let path = ast::Path {
                span: segments[0].span.to(segments[at.index].span),
                segments,
            };
            let bound = analysis.checked.resolve(c, &path);
            match bound.last() {
                Some((_, decl)) if bound.len() == at.index + 1 => analysis.members(*decl),
                _ => Vec::new(),
            }
        }
        None => Vec::new(),
    };
    let mut list: Vec<Completion> = refs.into_iter().map(|r| candidate(analysis, r)).collect();
    // `expr.x` picks a vector component.
    if list.is_empty() {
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
    declarations(analysis, |d| d.kind == kind && d.parent.is_none())
        .map(|r| candidate(analysis, r))
        .collect()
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
    container: Option<DeclId>,
    statement: &str,
    trimmed: &str,
) -> Option<Vec<Completion>> {
    let at_endpoint = trimmed.ends_with('(') || trimmed.ends_with("->");
    if !statement.starts_with("flow") || !at_endpoint || statement.contains(')') {
        return None;
    }
    let container = container?;
    let list = analysis
        .scope(container)
        .into_iter()
        .filter(|&r| {
            let decl = analysis.checked.decl(analysis.decl_of(r));
            match decl.kind {
                SymbolKind::Node | SymbolKind::Instance => true,
                SymbolKind::ComponentParam => decl.port == Some(Port::Node),
                _ => false,
            }
        })
        .map(|r| candidate(analysis, r))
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
    let checked = &analysis.checked;
    let component = checked.component(component.trim())?;
    let given: Vec<&str> = statement[open + 1..]
        .split(',')
        .filter_map(|arg| arg.split_once('=').map(|(name, _)| name.trim()))
        .collect();
    let list = checked
        .children(component)
        .filter(|&d| {
            let decl = checked.decl(d);
            decl.kind == SymbolKind::ComponentParam && !given.contains(&decl.name.as_str())
        })
        .filter_map(|d| analysis.symbol_of(d))
        .map(|r| Completion {
            insert: Some(format!("{} = ", analysis.symbol(r).name)),
            ..candidate(analysis, r)
        })
        .collect();
    Some(list)
}
