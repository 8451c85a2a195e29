//! Dispatching a request to its handler, by method.

use lsp_types::request::{
    CodeActionRequest, Completion, DocumentSymbolRequest, GotoDefinition, HoverRequest,
    PrepareRenameRequest, References, Rename, Request as _, SemanticTokensFullRequest,
};
use lsp_types::{CompletionResponse, DocumentSymbolResponse, GotoDefinitionResponse, Uri};
use serde_json::Value;

use super::documents::Documents;
use super::edits;
use super::handlers::{self, Context};
use super::protocol::code;

/// The result of one request, or an error code and message.
pub fn answer(documents: &Documents, method: &str, params: Value) -> Result<Value, (i64, String)> {
    let context = |uri| context(documents, uri);
    let json = |value: Result<Value, serde_json::Error>| Ok(value.unwrap_or_default());
    match method {
        HoverRequest::METHOD => {
            let p: lsp_types::HoverParams = parse(params)?;
            let position = p.text_document_position_params;
            let result = context(&position.text_document.uri)
                .and_then(|cx| handlers::hover(&cx, position.position));
            json(serde_json::to_value(result))
        }
        GotoDefinition::METHOD => {
            let p: lsp_types::GotoDefinitionParams = parse(params)?;
            let position = p.text_document_position_params;
            let result = context(&position.text_document.uri)
                .and_then(|cx| handlers::definition(&cx, position.position))
                .map(GotoDefinitionResponse::Scalar);
            json(serde_json::to_value(result))
        }
        References::METHOD => {
            let p: lsp_types::ReferenceParams = parse(params)?;
            let position = p.text_document_position;
            let result = context(&position.text_document.uri).map(|cx| {
                handlers::references(&cx, position.position, p.context.include_declaration)
            });
            json(serde_json::to_value(result))
        }
        Completion::METHOD => {
            let p: lsp_types::CompletionParams = parse(params)?;
            let position = p.text_document_position;
            let result = context(&position.text_document.uri)
                .map(|cx| CompletionResponse::Array(handlers::completion(&cx, position.position)));
            json(serde_json::to_value(result))
        }
        DocumentSymbolRequest::METHOD => {
            let p: lsp_types::DocumentSymbolParams = parse(params)?;
            let result = context(&p.text_document.uri)
                .map(|cx| DocumentSymbolResponse::Nested(handlers::document_symbols(&cx)));
            json(serde_json::to_value(result))
        }
        SemanticTokensFullRequest::METHOD => {
            let p: lsp_types::SemanticTokensParams = parse(params)?;
            let result = context(&p.text_document.uri).map(|cx| edits::semantic_tokens(&cx));
            json(serde_json::to_value(result))
        }
        CodeActionRequest::METHOD => {
            let p: lsp_types::CodeActionParams = parse(params)?;
            let result = context(&p.text_document.uri)
                .map(|cx| edits::code_actions(&cx, &p.context.diagnostics));
            json(serde_json::to_value(result))
        }
        PrepareRenameRequest::METHOD => {
            let p: lsp_types::TextDocumentPositionParams = parse(params)?;
            let Some(cx) = context(&p.text_document.uri) else {
                return Ok(Value::Null);
            };
            let result = edits::prepare_rename(&cx, p.position)
                .map_err(|why| (code::REQUEST_FAILED, why))?;
            json(serde_json::to_value(result))
        }
        Rename::METHOD => {
            let p: lsp_types::RenameParams = parse(params)?;
            let position = p.text_document_position;
            let Some(cx) = context(&position.text_document.uri) else {
                return Ok(Value::Null);
            };
            let result = edits::rename(&cx, position.position, &p.new_name)
                .map_err(|why| (code::REQUEST_FAILED, why))?;
            json(serde_json::to_value(result))
        }
        _ => Err((
            code::METHOD_NOT_FOUND,
            format!("`{method}` is not supported"),
        )),
    }
}

fn context<'a>(documents: &'a Documents, uri: &'a Uri) -> Option<Context<'a>> {
    let document = documents.get(uri)?;
    Some(Context {
        documents,
        uri,
        document,
    })
}

fn parse<T: serde::de::DeserializeOwned>(params: Value) -> Result<T, (i64, String)> {
    serde_json::from_value(params)
        .map_err(|e| (code::INVALID_PARAMS, format!("invalid parameters: {e}")))
}
