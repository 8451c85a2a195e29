//! The requests that answer with highlighting or edits: semantic tokens, quick fixes from the
//! diagnostics' suggestions, and rename. The classification and the checks of a new name are
//! `emtm_compiler::ide`'s (`tokens`, `rename`); here they become the protocol's shapes.

use std::collections::HashMap;

use emtm_compiler::ide::lines::LineIndex;
use emtm_compiler::ide::rename;
use emtm_compiler::ide::tokens::{self, TokenKind};
use lsp_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, Diagnostic, Position, PrepareRenameResponse,
    SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokens, SemanticTokensLegend,
    TextEdit, Uri, WorkspaceEdit,
};
use serde_json::{Value, json};

use super::handlers::{self, Context};

/// The legend the server announces: token types in [`TokenKind::ALL`]'s order, and the one
/// modifier, `declaration`.
pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: TokenKind::ALL
            .iter()
            .map(|k| SemanticTokenType::new(k.legend_name()))
            .collect(),
        token_modifiers: vec![SemanticTokenModifier::DECLARATION],
    }
}

/// The document's tokens, encoded relative to each other in UTF-16 as the protocol asks.
pub fn semantic_tokens(cx: &Context<'_>) -> SemanticTokens {
    let analysis = cx.analysis();
    let text = &analysis.root().source;
    let index = LineIndex::new(text);
    let mut data = Vec::new();
    let (mut line, mut character) = (0, 0);
    for token in tokens::tokens(&analysis) {
        let start = index.position(text, token.start);
        let end = index.position(text, token.end);
        // Tokens are names and units, which never span lines.
        if end.line != start.line {
            continue;
        }
        let delta_line = start.line - line;
        let delta_start = if delta_line == 0 {
            start.character - character
        } else {
            start.character
        };
        data.push(SemanticToken {
            delta_line,
            delta_start,
            length: end.character - start.character,
            token_type: TokenKind::ALL
                .iter()
                .position(|k| *k == token.kind)
                .unwrap_or_default() as u32,
            token_modifiers_bitset: u32::from(token.declaration),
        });
        (line, character) = (start.line, start.character);
    }
    SemanticTokens {
        result_id: None,
        data,
    }
}

/// What a diagnostic's `did you mean `X`?` help suggests, kept in the diagnostic's `data` as
/// `{"replace": WRITTEN, "with": X}` when its range holds just the word it suggests to replace.
pub fn suggestion_data(help: &str, written: &str, before: &str) -> Option<Value> {
    let suggested = help.strip_prefix("did you mean `")?.strip_suffix("`?")?;
    let word = |s: &str| !s.is_empty() && !s.contains(char::is_whitespace);
    // After a `/`, a compound replacement would change what divides what (`N/kmh` is not
    // `N/km/h`, and units have no parentheses): no edit is offered there.
    if suggested.contains(['*', '/']) && before.trim_end().ends_with('/') {
        return None;
    }
    (word(written) && word(suggested) && written != suggested)
        .then(|| json!({ "replace": written, "with": suggested }))
}

/// Quick fixes for the diagnostics the editor sends back: each suggestion whose word is still
/// where the diagnostic says becomes an edit replacing it.
pub fn code_actions(cx: &Context<'_>, diagnostics: &[Diagnostic]) -> Vec<CodeActionOrCommand> {
    let text = &cx.document.text;
    let index = LineIndex::new(text);
    let offset = |p: Position| {
        index.offset(
            text,
            emtm_compiler::ide::lines::Position {
                line: p.line,
                character: p.character,
            },
        )
    };
    let mut actions = Vec::new();
    for d in diagnostics {
        let Some(data) = &d.data else { continue };
        let (Some(written), Some(with)) = (data["replace"].as_str(), data["with"].as_str()) else {
            continue;
        };
        let (start, end) = (offset(d.range.start), offset(d.range.end));
        if text.get(start..end) != Some(written) {
            continue;
        }
        let edit = TextEdit::new(d.range, with.to_owned());
        actions.push(CodeActionOrCommand::CodeAction(CodeAction {
            title: format!("Replace `{written}` with `{with}`"),
            kind: Some(CodeActionKind::QUICKFIX),
            diagnostics: Some(vec![d.clone()]),
            edit: Some(WorkspaceEdit {
                changes: Some(HashMap::from([(cx.uri.clone(), vec![edit])])),
                ..WorkspaceEdit::default()
            }),
            is_preferred: Some(true),
            ..CodeAction::default()
        }));
    }
    actions
}

/// The range of the name a rename at `position` would change, or why there is none.
pub fn prepare_rename(
    cx: &Context<'_>,
    position: Position,
) -> Result<PrepareRenameResponse, String> {
    let analysis = cx.analysis();
    let found = rename::prepare(&analysis, cx.offset(position))?;
    let text = &analysis.root().source;
    let index = LineIndex::new(text);
    Ok(PrepareRenameResponse::Range(handlers::range(
        text,
        &index,
        found.start,
        found.end,
    )))
}

/// The edits renaming the declaration at `position` to `new_name` in every file the document
/// loads and every open document that imports it, or why it cannot be renamed so.
pub fn rename(
    cx: &Context<'_>,
    position: Position,
    new_name: &str,
) -> Result<WorkspaceEdit, String> {
    let analysis = cx.analysis();
    let found = rename::prepare(&analysis, cx.offset(position))?;
    if let Some(why) = rename::refusal(&analysis, found.decl, new_name) {
        return Err(why);
    }
    #[allow(
        clippy::mutable_key_type,
        reason = "the protocol's edit map is keyed by `Uri`, whose cached parts never change a hash"
    )]
    let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
    for location in handlers::references(cx, position, true) {
        let edits = changes.entry(location.uri).or_default();
        if !edits.iter().any(|e: &TextEdit| e.range == location.range) {
            edits.push(TextEdit::new(location.range, new_name.to_owned()));
        }
    }
    for edits in changes.values_mut() {
        edits.sort_by_key(|e| (e.range.start.line, e.range.start.character));
    }
    Ok(WorkspaceEdit {
        changes: Some(changes),
        ..WorkspaceEdit::default()
    })
}
