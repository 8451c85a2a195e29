//! `emtm lsp`: the language server, over standard input and output.
//!
//! Three threads besides the request loop. A reader frames standard input and decodes each
//! body (`framing`, `protocol`); a writer frames whatever any thread sends (`outbox`); a checker
//! compiles documents in the background (`checker`). The loop itself only keeps the open texts,
//! answers requests from them at once, and schedules checks: once no edit has arrived for
//! [`DEBOUNCE`], the latest text of a document is handed to the checker, so a burst of
//! keystrokes costs one compile and a large model being checked never delays an answer.
//!
//! Nothing the editor sends ends the session but `exit` or the end of the input. Bad framing is
//! logged and skipped, bad JSON answered with a parse error, a message that is not a request an
//! invalid-request error, a second `initialize` too; every handler runs under `catch_unwind`,
//! so a bug answers one request with an error. Files: `documents` (open texts, imports through
//! them), `check` (diagnostics from the pipeline), `handlers` and `requests` (the requests), `edits`
//! (semantic tokens, quick fixes, rename),
//! `uri` (paths and the stdlib).

mod check;
mod checker;
mod documents;
mod edits;
mod framing;
mod handlers;
mod outbox;
mod protocol;
mod requests;
mod uri;

#[cfg(test)]
mod agreement_tests;

use std::collections::HashMap;
use std::io::BufReader;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::ExitCode;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
};
use lsp_types::{
    CompletionOptions, HoverProviderCapability, OneOf, ServerCapabilities,
    TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};
use serde_json::Value;

use checker::{Checker, Job};
use documents::Documents;
use framing::{Frame, FrameReader};
use outbox::Outbox;
use protocol::{Incoming, code};

/// How long the text must stay unchanged before it is checked.
const DEBOUNCE: Duration = Duration::from_millis(150);

/// Decoded messages waiting for the loop. Few: a client that writes faster than the server
/// reads is held back by the pipe, not buffered here (a message may be up to 64 MiB).
const READ_AHEAD: usize = 4;

pub fn run() -> Result<ExitCode> {
    let initialize_result = initialize_result()?;
    let (outbox, writer) = outbox::start();
    let (events, incoming) = sync_channel(READ_AHEAD);
    std::thread::Builder::new()
        .name("emtm-lsp-read".to_owned())
        .spawn(move || read_all(&events))
        .context("cannot start the reader thread")?;
    let mut server = Server {
        outbox: outbox.clone(),
        documents: Documents::default(),
        due: HashMap::new(),
        checker: Checker::start(outbox.clone()),
        phase: Phase::Starting,
        initialize_result,
    };
    let code = server.serve(&incoming);
    // Stops the checker; a check still running is abandoned with the process.
    drop(server);
    writer.finish(&outbox);
    Ok(code)
}

/// What the reader hands the loop.
enum Event {
    Message(Incoming),
    Skipped(String),
    TooLarge(u64),
    /// The input ended, or could not be read (why).
    Ended(Option<String>),
}

fn read_all(events: &SyncSender<Event>) {
    let stdin = std::io::stdin();
    let mut reader = FrameReader::new(BufReader::with_capacity(1 << 16, stdin.lock()));
    loop {
        let event = match reader.next_frame() {
            Ok(Some(Frame::Body(body))) => Event::Message(protocol::classify(&body)),
            Ok(Some(Frame::Skipped(why))) => Event::Skipped(why),
            Ok(Some(Frame::TooLarge(length))) => Event::TooLarge(length),
            Ok(None) => Event::Ended(None),
            Err(e) => Event::Ended(Some(e.to_string())),
        };
        let ended = matches!(event, Event::Ended(_));
        if events.send(event).is_err() || ended {
            return;
        }
    }
}

fn initialize_result() -> Result<Value> {
    let capabilities = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        inlay_hint_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".to_owned(), ":".to_owned(), "(".to_owned()]),
            ..CompletionOptions::default()
        }),
        semantic_tokens_provider: Some(
            lsp_types::SemanticTokensServerCapabilities::SemanticTokensOptions(
                lsp_types::SemanticTokensOptions {
                    legend: edits::legend(),
                    full: Some(lsp_types::SemanticTokensFullOptions::Bool(true)),
                    range: None,
                    ..lsp_types::SemanticTokensOptions::default()
                },
            ),
        ),
        code_action_provider: Some(lsp_types::CodeActionProviderCapability::Options(
            lsp_types::CodeActionOptions {
                code_action_kinds: Some(vec![lsp_types::CodeActionKind::QUICKFIX]),
                ..lsp_types::CodeActionOptions::default()
            },
        )),
        rename_provider: Some(OneOf::Right(lsp_types::RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: lsp_types::WorkDoneProgressOptions::default(),
        })),
        ..ServerCapabilities::default()
    };
    let capabilities = serde_json::to_value(capabilities).context("server capabilities")?;
    Ok(serde_json::json!({
        "capabilities": capabilities,
        "serverInfo": { "name": "emtm", "version": env!("CARGO_PKG_VERSION") },
    }))
}

/// Where the session is in the protocol's lifecycle.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Before `initialize`.
    Starting,
    Running,
    /// After `shutdown`: only `exit` is expected.
    ShutDown,
}

struct Server {
    outbox: Outbox,
    documents: Documents,
    /// Documents to check, with when.
    due: HashMap<Uri, Instant>,
    checker: Checker,
    phase: Phase,
    initialize_result: Value,
}

impl Server {
    /// Serve until `exit` or the end of the input; the exit code.
    fn serve(&mut self, incoming: &Receiver<Event>) -> ExitCode {
        loop {
            let event = match self.due.values().min() {
                None => incoming.recv().unwrap_or(Event::Ended(None)),
                Some(&when) => {
                    match incoming.recv_timeout(when.saturating_duration_since(Instant::now())) {
                        Ok(event) => event,
                        Err(RecvTimeoutError::Timeout) => {
                            self.check_due();
                            continue;
                        }
                        Err(RecvTimeoutError::Disconnected) => Event::Ended(None),
                    }
                }
            };
            match event {
                Event::Message(Incoming::Request { id, method, params }) => {
                    self.request(id, &method, params);
                }
                Event::Message(Incoming::Notification { method, params }) => {
                    if method == "exit" {
                        return self.exit_code();
                    }
                    if self.phase == Phase::Running {
                        self.notification(&method, params);
                    }
                }
                Event::Message(Incoming::Response) => {}
                Event::Message(Incoming::Invalid { id, code, message }) => {
                    self.outbox
                        .log(&format!("answered a malformed message: {message}"));
                    self.outbox.send(protocol::error(id, code, message));
                }
                Event::Skipped(why) => {
                    self.outbox.log(&format!("skipped unreadable input: {why}"));
                }
                Event::TooLarge(length) => {
                    self.outbox.show(&format!(
                        "ignored a message of {length} bytes: messages are limited to {} MiB",
                        framing::MAX_BODY >> 20
                    ));
                }
                Event::Ended(error) => {
                    if let Some(error) = error {
                        eprintln!("emtm lsp: cannot read standard input: {error}");
                    }
                    // The editor has gone; before `initialize` it was only probing.
                    return match self.phase {
                        Phase::Starting => ExitCode::SUCCESS,
                        _ => self.exit_code(),
                    };
                }
            }
            self.check_due();
        }
    }

    /// 0 after `shutdown`, 1 otherwise, as the protocol asks.
    fn exit_code(&self) -> ExitCode {
        if self.phase == Phase::ShutDown {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        }
    }

    fn request(&mut self, id: Value, method: &str, params: Value) {
        let reply = match (self.phase, method) {
            (Phase::Starting, "initialize") => {
                self.phase = Phase::Running;
                let capabilities = &params["capabilities"];
                let refresh = &capabilities["workspace"]["inlayHint"]["refreshSupport"];
                let progress = &capabilities["window"]["workDoneProgress"];
                self.checker.set_client_support(
                    refresh == &Value::Bool(true),
                    progress == &Value::Bool(true),
                );
                Ok(self.initialize_result.clone())
            }
            (Phase::Starting, _) => Err((
                code::SERVER_NOT_INITIALIZED,
                format!("`{method}` before `initialize`"),
            )),
            (Phase::Running, "initialize") => Err((
                code::INVALID_REQUEST,
                "the server is already initialized".to_owned(),
            )),
            (Phase::Running, "shutdown") => {
                self.phase = Phase::ShutDown;
                Ok(Value::Null)
            }
            (Phase::Running, "textDocument/inlayHint") => self.inlay_hints(params),
            (Phase::Running, _) => {
                let documents = &self.documents;
                catch_unwind(AssertUnwindSafe(|| {
                    requests::answer(documents, method, params)
                }))
                .unwrap_or_else(|_| {
                    Err((
                        code::INTERNAL_ERROR,
                        format!("internal error while answering {method}"),
                    ))
                })
            }
            (Phase::ShutDown, _) => Err((
                code::INVALID_REQUEST,
                format!("`{method}` after `shutdown`: only `exit` is accepted"),
            )),
        };
        self.outbox.send(match reply {
            Ok(result) => protocol::result(id, result),
            Err((code, message)) => protocol::error(id, code, message),
        });
    }

    /// The unit hints of the latest check of the document, when it is of the text open now.
    fn inlay_hints(&self, params: Value) -> Result<Value, (i64, String)> {
        let params = serde_json::from_value::<lsp_types::InlayHintParams>(params)
            .map_err(|e| (code::INVALID_PARAMS, format!("textDocument/inlayHint: {e}")))?;
        let uri = params.text_document.uri;
        let Some(document) = self.documents.get(&uri) else {
            return Ok(Value::Array(Vec::new()));
        };
        let hints = self.checker.hints(&uri, document.version, params.range);
        Ok(serde_json::to_value(hints).unwrap_or_default())
    }

    fn notification(&mut self, method: &str, params: Value) {
        match method {
            DidOpenTextDocument::METHOD => {
                let Some(p) = self.params::<lsp_types::DidOpenTextDocumentParams>(method, params)
                else {
                    return;
                };
                let uri = p.text_document.uri;
                self.documents
                    .open(uri.clone(), p.text_document.text, p.text_document.version);
                self.checker.touch(&uri);
                // Opening shows what is on disk, which the files importing it read already.
                self.schedule(&uri, false);
            }
            DidChangeTextDocument::METHOD => {
                let Some(p) = self.params::<lsp_types::DidChangeTextDocumentParams>(method, params)
                else {
                    return;
                };
                let uri = p.text_document.uri;
                let version = p.text_document.version;
                let changes = p.content_changes;
                let documents = &mut self.documents;
                let applied = catch_unwind(AssertUnwindSafe(|| {
                    documents.change(&uri, version, changes)
                }));
                if applied.is_err() {
                    // A document we could not follow is dropped rather than kept wrong.
                    self.close(uri);
                    return;
                }
                self.checker.touch(&uri);
                self.schedule(&uri, true);
            }
            DidCloseTextDocument::METHOD => {
                let Some(p) = self.params::<lsp_types::DidCloseTextDocumentParams>(method, params)
                else {
                    return;
                };
                self.close(p.text_document.uri);
            }
            _ => {}
        }
    }

    /// The parameters of notification `method`, or `None` (logged) when they do not fit.
    fn params<T: serde::de::DeserializeOwned>(&self, method: &str, params: Value) -> Option<T> {
        serde_json::from_value(params)
            .map_err(|e| {
                self.outbox
                    .log(&format!("ignored `{method}`: invalid parameters: {e}"));
            })
            .ok()
    }

    fn close(&mut self, uri: Uri) {
        self.documents.close(&uri);
        self.due.remove(&uri);
        self.checker.forget(&uri);
        self.outbox.publish(uri, Vec::new(), None);
    }

    /// Check `uri` after the quiet period, and, with `importers`, the open documents that
    /// read it.
    fn schedule(&mut self, uri: &Uri, importers: bool) {
        let when = Instant::now() + DEBOUNCE;
        if importers {
            let name = check::source_name(uri);
            for other in self.documents.uris() {
                if &other != uri && self.checker.reads(&other, &name) {
                    self.due.insert(other, when);
                }
            }
        }
        self.due.insert(uri.clone(), when);
    }

    /// Hand the documents whose quiet period is over to the checker.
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
            if uri::to_path(&uri).is_some_and(|p| uri::is_library_file(&p)) {
                // The library's own copy: it compiles with every model that uses it.
                let version = document.version;
                self.outbox.publish(uri, Vec::new(), Some(version));
                continue;
            }
            let generation = self.checker.generation(&uri);
            self.checker.submit(Job {
                uri,
                generation,
                documents: self.documents.clone(),
            });
        }
    }
}
