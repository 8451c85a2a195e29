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
    pub fn analysis(&self) -> Analysis {
        let loader = OverlayLoader {
            documents: self.documents,
        };
        Analysis::new(&source_name(self.uri), &self.document.text, &loader)
    }

    pub fn offset(&self, position: Position) -> usize {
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

pub fn range(text: &str, index: &LineIndex, start: usize, end: usize) -> Range {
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

/// The editor's address of file `file` of an analysis whose root is `root_uri`.
fn file_uri(analysis: &Analysis, root_uri: &Uri, file: usize) -> Option<Uri> {
    let f = analysis.files.get(file)?;
    if file == 0 {
        Some(root_uri.clone())
    } else if let Some(module) = &f.library {
        uri::from_path(&uri::library_file(module, &f.source)?)
    } else {
        uri::from_path(std::path::Path::new(&f.name))
    }
}

/// A name's place as an editor location.
fn place_location(analysis: &Analysis, root_uri: &Uri, place: ide::Place) -> Option<Location> {
    let uri = file_uri(analysis, root_uri, place.file)?;
    let source = &analysis.files[place.file].source;
    let index = LineIndex::new(source);
    Some(Location::new(
        uri,
        range(source, &index, place.start, place.end),
    ))
}

/// Where a declaration is, as an editor location.
fn location(analysis: &Analysis, root_uri: &Uri, target: SymbolRef) -> Option<Location> {
    let span = analysis.symbol(target).name_span;
    let place = ide::Place {
        file: target.file,
        start: span.start as usize,
        end: span.end as usize,
    };
    place_location(analysis, root_uri, place)
}

pub fn definition(cx: &Context<'_>, position: Position) -> Option<Location> {
    let analysis = cx.analysis();
    let target = ide::definition(&analysis, cx.offset(position))?;
    location(&analysis, cx.uri, target)
}

/// The uses of the declaration at `position` in the document and the files it imports, and
/// in every other open document that imports the declaration's file; the declaration first
/// when `include_declaration` is set.
pub fn references(
    cx: &Context<'_>,
    position: Position,
    include_declaration: bool,
) -> Vec<Location> {
    let analysis = cx.analysis();
    let offset = cx.offset(position);
    let places = ide::references(&analysis, offset, include_declaration);
    let mut locations: Vec<Location> = places
        .into_iter()
        .filter_map(|place| place_location(&analysis, cx.uri, place))
        .collect();
    let Some(target) = ide::definition(&analysis, offset) else {
        return locations;
    };
    let file = &analysis.files[target.file].name;
    let start = analysis.symbol(target).name_span.start;
    for other_uri in cx.documents.uris() {
        if &other_uri == cx.uri {
            continue;
        }
        let Some(document) = cx.documents.get(&other_uri) else {
            continue;
        };
        let other = Context {
            documents: cx.documents,
            uri: &other_uri,
            document,
        };
        let analysis = other.analysis();
        let Some(decl) = ide::declaration_in(&analysis, file, start) else {
            continue;
        };
        for place in ide::references_to(&analysis, decl, false) {
            if let Some(location) = place_location(&analysis, &other_uri, place)
                && !locations.contains(&location)
            {
                locations.push(location);
            }
        }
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
