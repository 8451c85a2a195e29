//! `emtm lsp`: the language server, over standard input and output.
//!
//! The loop reads messages in order. Edits only record the new text and schedule a check;
//! checks run once no edit has arrived for [`DEBOUNCE`], on the latest text only, so a burst
//! of keystrokes costs one compile. Requests are answered at once from the current text.
//! Every handler runs under `catch_unwind`: a bug answers one request with an error, it does
//! not end the session. Files: `documents` (open texts, imports through them), `check`
//! (diagnostics from the pipeline), `handlers` (the requests), `uri` (paths and the stdlib).

mod check;
mod documents;
mod handlers;
mod uri;

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, GotoDefinition, HoverRequest, References, Request as _,
};
use lsp_types::{
    CompletionOptions, CompletionResponse, DocumentSymbolResponse, GotoDefinitionResponse,
    HoverProviderCapability, OneOf, PublishDiagnosticsParams, ServerCapabilities,
    TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};

use documents::Documents;
use handlers::Context;

/// How long the text must stay unchanged before it is checked.
const DEBOUNCE: Duration = Duration::from_millis(150);

pub fn run() -> Result<ExitCode> {
    let (connection, io_threads) = Connection::stdio();
    let capabilities = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".to_owned(), ":".to_owned(), "(".to_owned()]),
            ..CompletionOptions::default()
        }),
        ..ServerCapabilities::default()
    };
    let capabilities = serde_json::to_value(capabilities).context("server capabilities")?;
    let result = serde_json::json!({
        "capabilities": capabilities,
        "serverInfo": { "name": "emtm", "version": env!("CARGO_PKG_VERSION") },
    });
    let initialized = connection
        .initialize_start()
        .and_then(|(id, _params)| connection.initialize_finish(id, result));
    if let Err(e) = initialized {
        if e.channel_is_disconnected() {
            drop(connection);
            io_threads.join()?;
            return Ok(ExitCode::SUCCESS);
        }
        return Err(anyhow::anyhow!("{e}"));
    }
    let mut server = Server {
        connection: &connection,
        documents: Documents::default(),
        due: HashMap::new(),
    };
    let clean_exit = server.main_loop();
    drop(server);
    drop(connection);
    io_threads.join()?;
    Ok(if clean_exit {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

struct Server<'c> {
    connection: &'c Connection,
    documents: Documents,
    /// Documents to check, with when.
    due: HashMap<Uri, Instant>,
}

impl Server<'_> {
    /// Serve until `exit`; whether `shutdown` came first.
    fn main_loop(&mut self) -> bool {
        let mut shut_down = false;
        loop {
            let next = self.due.values().min().copied();
            let message = match next {
                None => match self.connection.receiver.recv() {
                    Ok(message) => Some(message),
                    Err(_) => return shut_down,
                },
                Some(when) => {
                    let wait = when.saturating_duration_since(Instant::now());
                    match self.connection.receiver.recv_timeout(wait) {
                        Ok(message) => Some(message),
                        Err(e) if e.is_timeout() => None,
                        Err(_) => return shut_down,
                    }
                }
            };
            match message {
                Some(Message::Request(request)) => {
                    if request.method == "shutdown" {
                        shut_down = true;
                        self.respond(Response::new_ok(request.id, serde_json::Value::Null));
                        continue;
                    }
                    let response = self.request(request);
                    self.respond(response);
                }
                Some(Message::Notification(notification)) => {
                    if notification.method == "exit" {
                        return shut_down;
                    }
                    self.notification(notification);
                }
                Some(Message::Response(_)) => {}
                None => {}
            }
            self.check_due();
        }
    }

    fn respond(&self, response: Response) {
        // The client is gone if this fails; the loop ends when the channel reports it.
        let _ = self.connection.sender.send(Message::Response(response));
    }

    fn request(&mut self, request: Request) -> Response {
        let id = request.id.clone();
        let method = request.method.clone();
        let documents = &self.documents;
        let answered = catch_unwind(AssertUnwindSafe(|| answer(documents, request)));
        match answered {
            Ok(Ok(response)) => response,
            Ok(Err(message)) => Response::new_err(id, ErrorCode::InvalidParams as i32, message),
            Err(_) => Response::new_err(
                id,
                ErrorCode::InternalError as i32,
                format!("internal error while answering {method}"),
            ),
        }
    }

    fn notification(&mut self, notification: Notification) {
        let method = notification.method.as_str();
        let params = notification.params;
        match method {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(params)
                {
                    let uri = p.text_document.uri;
                    self.documents
                        .open(uri.clone(), p.text_document.text, p.text_document.version);
                    self.schedule(&uri);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(params)
                {
                    let uri = p.text_document.uri;
                    let version = p.text_document.version;
                    let changes = p.content_changes;
                    let documents = &mut self.documents;
                    let applied = catch_unwind(AssertUnwindSafe(|| {
                        documents.change(&uri, version, changes)
                    }));
                    if applied.is_err() {
                        // A document we could not follow is dropped rather than kept wrong.
                        self.documents.close(&uri);
                        return;
                    }
                    self.schedule(&uri);
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(params)
                {
                    let uri = p.text_document.uri;
                    self.documents.close(&uri);
                    self.due.remove(&uri);
                    self.publish(uri, Vec::new(), None);
                }
            }
            _ => {}
        }
    }

    /// Check `uri` after the quiet period, and the other open documents too: they may import
    /// it.
    fn schedule(&mut self, uri: &Uri) {
        let when = Instant::now() + DEBOUNCE;
        for other in self.documents.uris() {
            self.due.insert(other, when);
        }
        self.due.insert(uri.clone(), when);
    }

    fn check_due(&mut self) {
        let now = Instant::now();
        let ready: Vec<Uri> = self
            .due
            .iter()
            .filter(|(_, when)| **when <= now)
            .map(|(uri, _)| uri.clone())
            .collect();
        for uri in ready {
            self.due.remove(&uri);
            let Some(document) = self.documents.get(&uri) else {
                continue;
            };
            let version = document.version;
            if uri::to_path(&uri).is_some_and(|p| uri::is_library_file(&p)) {
                // The library's own copy: it compiles with every model that uses it.
                self.publish(uri, Vec::new(), Some(version));
                continue;
            }
            let documents = &self.documents;
            let checked = catch_unwind(AssertUnwindSafe(|| {
                check::check(&uri, &document.text, documents)
            }));
            let diagnostics = checked.unwrap_or_else(|_| {
                vec![lsp_types::Diagnostic {
                    message: "internal error while checking this file".to_owned(),
                    source: Some("emtm".to_owned()),
                    ..lsp_types::Diagnostic::default()
                }]
            });
            self.publish(uri, diagnostics, Some(version));
        }
    }

    fn publish(&self, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        let notification = Notification::new(PublishDiagnostics::METHOD.to_owned(), params);
        let _ = self
            .connection
            .sender
            .send(Message::Notification(notification));
    }
}

/// The response to one request, or the reason its parameters are unusable.
fn answer(documents: &Documents, request: Request) -> Result<Response, String> {
    let id = request.id.clone();
    let ok = |value: serde_json::Value| Ok(Response::new_ok(id.clone(), value));
    let params = request.params;
    let context = |uri| context(documents, uri);
    let json = |value: Result<serde_json::Value, serde_json::Error>| value.unwrap_or_default();
    match request.method.as_str() {
        HoverRequest::METHOD => {
            let p: lsp_types::HoverParams = parse(params)?;
            let position = p.text_document_position_params;
            let result = context(&position.text_document.uri)
                .and_then(|cx| handlers::hover(&cx, position.position));
            ok(json(serde_json::to_value(result)))
        }
        GotoDefinition::METHOD => {
            let p: lsp_types::GotoDefinitionParams = parse(params)?;
            let position = p.text_document_position_params;
            let result = context(&position.text_document.uri)
                .and_then(|cx| handlers::definition(&cx, position.position))
                .map(GotoDefinitionResponse::Scalar);
            ok(json(serde_json::to_value(result)))
        }
        References::METHOD => {
            let p: lsp_types::ReferenceParams = parse(params)?;
            let position = p.text_document_position;
            let result = context(&position.text_document.uri).map(|cx| {
                handlers::references(&cx, position.position, p.context.include_declaration)
            });
            ok(json(serde_json::to_value(result)))
        }
        Completion::METHOD => {
            let p: lsp_types::CompletionParams = parse(params)?;
            let position = p.text_document_position;
            let result = context(&position.text_document.uri)
                .map(|cx| CompletionResponse::Array(handlers::completion(&cx, position.position)));
            ok(json(serde_json::to_value(result)))
        }
        DocumentSymbolRequest::METHOD => {
            let p: lsp_types::DocumentSymbolParams = parse(params)?;
            let result = context(&p.text_document.uri)
                .map(|cx| DocumentSymbolResponse::Nested(handlers::document_symbols(&cx)));
            ok(json(serde_json::to_value(result)))
        }
        _ => Ok(Response::new_err(
            id,
            ErrorCode::MethodNotFound as i32,
            format!("`{}` is not supported", request.method),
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

fn parse<T: serde::de::DeserializeOwned>(params: serde_json::Value) -> Result<T, String> {
    serde_json::from_value(params).map_err(|e| format!("invalid parameters: {e}"))
}
