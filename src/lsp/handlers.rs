//! The requests: hover, go to definition, find references, completion, document symbols.
//! Each builds an [`Analysis`] of the document's current text and asks `emtm_compiler::ide`.

use emtm_compiler::ide::lines::LineIndex;
use emtm_compiler::ide::symbols::{self, FileSymbols};
use emtm_compiler::ide::{self, Analysis, CompletionKind, SymbolRef};
use lsp_types::{
    CompletionItem, CompletionItemKind, DocumentSymbol, Hover, HoverContents, Location,
    MarkupContent, MarkupKind, Position, Range, SymbolKind, Uri,
};

use super::check::source_name;
use super::documents::{Document, Documents, OverlayLoader};
use super::uri;

pub struct Context<'a> {
    pub documents: &'a Documents,
    pub uri: &'a Uri,
    pub document: &'a Document,
}

impl Context<'_> {
    fn analysis(&self) -> Analysis {
        let loader = OverlayLoader {
            documents: self.documents,
        };
        Analysis::new(&source_name(self.uri), &self.document.text, &loader)
    }

    fn offset(&self, position: Position) -> usize {
        let text = &self.document.text;
        LineIndex::new(text).offset(
            text,
            ide::lines::Position {
                line: position.line,
                character: position.character,
            },
        )
    }
}

fn range(text: &str, index: &LineIndex, start: usize, end: usize) -> Range {
    let p = |o: usize| {
        let p = index.position(text, o);
        Position::new(p.line, p.character)
    };
    Range::new(p(start), p(end.max(start)))
}

pub fn hover(cx: &Context<'_>, position: Position) -> Option<Hover> {
    let analysis = cx.analysis();
    let text = ide::hover(&analysis, cx.offset(position))?;
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: text,
        }),
        range: None,
    })
}

/// Where a declaration is, as an editor location.
fn location(analysis: &Analysis, root_uri: &Uri, target: SymbolRef) -> Option<Location> {
    let file = &analysis.files[target.file];
    let uri = if target.file == 0 {
        root_uri.clone()
    } else if let Some(module) = &file.library {
        uri::from_path(&uri::library_file(module, &file.source)?)?
    } else {
        uri::from_path(std::path::Path::new(&file.name))?
    };
    let span = analysis.symbol(target).name_span;
    let index = LineIndex::new(&file.source);
    Some(Location::new(
        uri,
        range(&file.source, &index, span.start as usize, span.end as usize),
    ))
}

pub fn definition(cx: &Context<'_>, position: Position) -> Option<Location> {
    let analysis = cx.analysis();
    let target = ide::definition(&analysis, cx.offset(position))?;
    location(&analysis, cx.uri, target)
}

pub fn references(
    cx: &Context<'_>,
    position: Position,
    include_declaration: bool,
) -> Vec<Location> {
    let analysis = cx.analysis();
    let offset = cx.offset(position);
    let text = &cx.document.text;
    let index = LineIndex::new(text);
    let mut locations: Vec<Location> = ide::references(&analysis, offset, include_declaration)
        .into_iter()
        .map(|(start, end)| Location::new(cx.uri.clone(), range(text, &index, start, end)))
        .collect();
    // A declaration in another file is not among the root file's names.
    if include_declaration
        && let Some(target) = ide::definition(&analysis, offset)
        && target.file != 0
        && let Some(declaration) = location(&analysis, cx.uri, target)
    {
        locations.insert(0, declaration);
    }
    locations
}

pub fn completion(cx: &Context<'_>, position: Position) -> Vec<CompletionItem> {
    let analysis = cx.analysis();
    ide::completions(&analysis, cx.offset(position))
        .into_iter()
        .map(|c| CompletionItem {
            kind: Some(completion_kind(c.kind)),
            detail: c.detail,
            insert_text: c.insert,
            label: c.label,
            ..CompletionItem::default()
        })
        .collect()
}

fn completion_kind(kind: CompletionKind) -> CompletionItemKind {
    match kind {
        CompletionKind::Unit => CompletionItemKind::UNIT,
        CompletionKind::Function => CompletionItemKind::FUNCTION,
        CompletionKind::Constant => CompletionItemKind::CONSTANT,
        CompletionKind::Keyword => CompletionItemKind::KEYWORD,
        CompletionKind::Symbol(kind) => match kind {
            symbols::SymbolKind::Model | symbols::SymbolKind::Component => {
                CompletionItemKind::CLASS
            }
            symbols::SymbolKind::Enum => CompletionItemKind::ENUM,
            symbols::SymbolKind::Variant => CompletionItemKind::ENUM_MEMBER,
            symbols::SymbolKind::Param | symbols::SymbolKind::ComponentParam => {
                CompletionItemKind::CONSTANT
            }
            symbols::SymbolKind::Marker => CompletionItemKind::FIELD,
            symbols::SymbolKind::Event => CompletionItemKind::EVENT,
            symbols::SymbolKind::Body | symbols::SymbolKind::Instance => CompletionItemKind::STRUCT,
            symbols::SymbolKind::Table => CompletionItemKind::FUNCTION,
            _ => CompletionItemKind::VARIABLE,
        },
    }
}

pub fn document_symbols(cx: &Context<'_>) -> Vec<DocumentSymbol> {
    let analysis = cx.analysis();
    let root = analysis.root();
    let index = LineIndex::new(&root.source);
    nested(&root.symbols, None, &root.source, &index)
}

fn nested(
    symbols: &FileSymbols,
    parent: Option<usize>,
    text: &str,
    index: &LineIndex,
) -> Vec<DocumentSymbol> {
    symbols
        .children(parent)
        .map(|(i, s)| {
            let children = nested(symbols, Some(i), text, index);
            let full = range(text, index, s.span.start as usize, s.span.end as usize);
            let selection = range(
                text,
                index,
                s.name_span.start as usize,
                s.name_span.end as usize,
            );
            #[allow(deprecated, reason = "the field must be written; `tags` replaces it")]
            DocumentSymbol {
                name: s.name.clone(),
                detail: s.unit.clone().or_else(|| s.detail.clone()),
                kind: symbol_kind(s.kind),
                tags: None,
                deprecated: None,
                range: full,
                selection_range: selection,
                children: (!children.is_empty()).then_some(children),
            }
        })
        .collect()
}

fn symbol_kind(kind: symbols::SymbolKind) -> SymbolKind {
    use symbols::SymbolKind as K;
    match kind {
        K::Model => SymbolKind::CLASS,
        K::Component => SymbolKind::MODULE,
        K::Enum => SymbolKind::ENUM,
        K::Variant => SymbolKind::ENUM_MEMBER,
        K::ComponentParam => SymbolKind::TYPE_PARAMETER,
        K::Param => SymbolKind::CONSTANT,
        K::Let | K::State | K::Discrete | K::Node => SymbolKind::VARIABLE,
        K::Output => SymbolKind::PROPERTY,
        K::Body | K::PointMass => SymbolKind::STRUCT,
        K::Marker => SymbolKind::FIELD,
        K::World | K::Timeline => SymbolKind::NAMESPACE,
        K::Joint => SymbolKind::INTERFACE,
        K::Spring | K::Actuator | K::Drive | K::Flow => SymbolKind::FUNCTION,
        K::Table => SymbolKind::ARRAY,
        K::Instance => SymbolKind::OBJECT,
        K::Event => SymbolKind::EVENT,
    }
}
