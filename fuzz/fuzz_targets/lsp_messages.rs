//! The language server's session without its threads: a sequence of editor messages (open,
//! change whole or by range, close, hover, definition, references, completion, document
//! symbols, formatting, diagnostics), with arbitrary texts and positions, framed as an editor
//! frames them, interleaved with raw bytes, read back through the server's own framing and
//! message classification, and answered by the server's own request handlers
//! (`src/lsp/requests.rs`) on its own document store.
//!
//! The input: the bytes before the first 0xFF are the text first opened (so every model file
//! is a seed), the rest are decoded into messages. The server's files are compiled in here
//! through `#[path]`, as the binary compiles them; only the request loop and its threads
//! (`src/lsp/mod.rs`, `checker.rs`, `outbox.rs`) are replaced, by [`Session`].

#![no_main]

#[allow(
    dead_code,
    reason = "the server's loading code; only the file reads are used here"
)]
#[path = "../../src/load.rs"]
mod load;

#[path = "../../src/lsp/check.rs"]
mod check;
#[allow(dead_code, reason = "the document store as the server compiles it")]
#[path = "../../src/lsp/documents.rs"]
mod documents;
#[path = "../../src/lsp/edits.rs"]
mod edits;
#[allow(dead_code, reason = "the framing as the server compiles it")]
#[path = "../../src/lsp/framing.rs"]
mod framing;
#[path = "../../src/lsp/handlers.rs"]
mod handlers;
#[allow(dead_code, reason = "the messages as the server compiles them")]
#[path = "../../src/lsp/protocol.rs"]
mod protocol;
#[path = "../../src/lsp/requests.rs"]
mod requests;
#[allow(dead_code, reason = "the URIs as the server compiles them")]
#[path = "../../src/lsp/uri.rs"]
mod uri;

use std::io::BufReader;
use std::str::FromStr;

use arbitrary::{Arbitrary, Unstructured};
use emtm_compiler::format::{FormatError, format_source};
use emtm_compiler::ide::lines::LineIndex;
use libfuzzer_sys::fuzz_target;
use lsp_types::Uri;
use serde_json::{Value, json};

use documents::Documents;
use framing::{Frame, FrameReader};
use protocol::Incoming;

/// Documents larger than this are not analysed: every request re-parses the document, so one
/// execution would take too long.
const MAX_TEXT: usize = 32 * 1024;

/// At most this many messages per input.
const MAX_MESSAGES: usize = 48;

/// The documents the editor works on: two files (one can `use "b.emtm"` the other, through
/// the open text) and an unsaved buffer, which has no path.
const URIS: [&str; 3] = [
    "file:///fuzz/a.emtm",
    "file:///fuzz/b.emtm",
    "untitled:Untitled-1",
];

/// Pieces of text that edits insert, so that edits make models rather than noise.
const SNIPPETS: &[&str] = &[
    "model M { param m: kg = 1 kg; state x: m = 0 m; der(x) = 1 m/s; }\n",
    "component C(k: N/m = 1 N/m) { param c: N*s/m = 2 N*s/m; }\n",
    "use std.mechanics;\n",
    "use \"b.emtm\";\n",
    "instance s: std.mechanics.Spring(k = 10 N/m);\n",
    "body b { mass = 2 kg; com = [0 m, 0 m, -1 m]; marker tip = [0, 0, 1] m; }\n",
    "joint q: revolute(world -> b) { axis = [0, 1, 0]; init = 10 deg; }\n",
    "output y: mm = pos(b.com).x;\n",
    "enum Gear { first, second }\ndiscrete g: Gear = first;\n",
    "timeline { event e at 1 s { reinit x = 0 m; log \"e\"; } }\n",
    "table t(linear) { x = [0, 1] s; y = [1, 2] N; }\n",
    "let v = sin(time * 1 rad/s) * 2 m;\n",
    "b.",
    "std.",
    "x",
    "µ",
    "𝛼",
    "\r\n",
    "// comment\n",
    "\"",
    "{",
    "}",
    ";",
];

#[derive(Arbitrary, Debug)]
enum Text {
    Snippet(u8),
    Any(String),
}

impl Text {
    fn text(&self) -> String {
        match self {
            Text::Snippet(i) => SNIPPETS[*i as usize % SNIPPETS.len()].to_owned(),
            Text::Any(s) => s.clone(),
        }
    }
}

/// A position as the editor sends it: near the text most of the time (from a byte offset of
/// the current text, which may fall inside a character), else any line and column.
#[derive(Arbitrary, Debug)]
enum Place {
    Offset(u16),
    Small { line: u8, character: u8 },
    Any { line: u32, character: u32 },
}

#[derive(Arbitrary, Debug)]
enum Message {
    Open {
        doc: u8,
        text: Text,
        version: i32,
    },
    ChangeAll {
        doc: u8,
        text: Text,
        version: i32,
    },
    ChangeRange {
        doc: u8,
        start: Place,
        end: Place,
        text: Text,
        version: i32,
    },
    Close {
        doc: u8,
    },
    Hover {
        doc: u8,
        at: Place,
    },
    Definition {
        doc: u8,
        at: Place,
    },
    References {
        doc: u8,
        at: Place,
        include_declaration: bool,
    },
    Completion {
        doc: u8,
        at: Place,
    },
    DocumentSymbol {
        doc: u8,
    },
    Formatting {
        doc: u8,
    },
    /// The diagnostics the background checker would publish.
    Check {
        doc: u8,
    },
    /// A request the server does not know, or known with parameters of the wrong shape.
    Other {
        method: String,
        params: String,
    },
    /// Bytes that are not a frame, which the reader must skip.
    Raw(Vec<u8>),
}

fn uri(doc: u8) -> Uri {
    Uri::from_str(URIS[doc as usize % URIS.len()]).expect("a valid URI")
}

/// The session: the documents the editor opened, as the server keeps them.
struct Session {
    documents: Documents,
    next_id: i64,
}

impl Session {
    fn text(&self, doc: u8) -> String {
        self.documents
            .get(&uri(doc))
            .map(|d| d.text.clone())
            .unwrap_or_default()
    }

    fn position(&self, doc: u8, place: &Place) -> Value {
        let (line, character) = match *place {
            Place::Offset(offset) => {
                let text = self.text(doc);
                let p = LineIndex::new(&text).position(&text, offset as usize);
                (p.line, p.character)
            }
            Place::Small { line, character } => (line.into(), character.into()),
            Place::Any { line, character } => (line, character),
        };
        json!({ "line": line, "character": character })
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        json!({ "jsonrpc": "2.0", "id": self.next_id, "method": method, "params": params })
    }

    /// The body the editor sends for `message`, or raw bytes.
    fn encode(&mut self, message: &Message) -> Result<Value, Vec<u8>> {
        let document = |doc: u8| json!({ "uri": uri(doc).as_str() });
        let at = |this: &Self, doc: u8, place: &Place| json!({ "textDocument": document(doc), "position": this.position(doc, place) });
        let notification = |method: &str, params: Value| json!({ "jsonrpc": "2.0", "method": method, "params": params });
        Ok(match message {
            Message::Open { doc, text, version } => notification(
                "textDocument/didOpen",
                json!({ "textDocument": {
                    "uri": uri(*doc).as_str(), "languageId": "emtm",
                    "version": version, "text": text.text(),
                } }),
            ),
            Message::ChangeAll { doc, text, version } => notification(
                "textDocument/didChange",
                json!({
                    "textDocument": { "uri": uri(*doc).as_str(), "version": version },
                    "contentChanges": [{ "text": text.text() }],
                }),
            ),
            Message::ChangeRange { doc, start, end, text, version } => notification(
                "textDocument/didChange",
                json!({
                    "textDocument": { "uri": uri(*doc).as_str(), "version": version },
                    "contentChanges": [{
                        "range": { "start": self.position(*doc, start), "end": self.position(*doc, end) },
                        "text": text.text(),
                    }],
                }),
            ),
            Message::Close { doc } => notification(
                "textDocument/didClose",
                json!({ "textDocument": document(*doc) }),
            ),
            Message::Hover { doc, at: place } => {
                let params = at(self, *doc, place);
                self.request("textDocument/hover", params)
            }
            Message::Definition { doc, at: place } => {
                let params = at(self, *doc, place);
                self.request("textDocument/definition", params)
            }
            Message::References { doc, at: place, include_declaration } => {
                let mut params = at(self, *doc, place);
                params["context"] = json!({ "includeDeclaration": include_declaration });
                self.request("textDocument/references", params)
            }
            Message::Completion { doc, at: place } => {
                let params = at(self, *doc, place);
                self.request("textDocument/completion", params)
            }
            Message::DocumentSymbol { doc } => {
                self.request("textDocument/documentSymbol", json!({ "textDocument": document(*doc) }))
            }
            Message::Formatting { doc } => self.request(
                "textDocument/formatting",
                json!({ "textDocument": document(*doc), "options": { "tabSize": 4, "insertSpaces": true } }),
            ),
            Message::Check { doc } => notification("$/fuzz/check", json!({ "textDocument": document(*doc) })),
            Message::Other { method, params } => {
                let params = serde_json::from_str(params).unwrap_or(Value::String(params.clone()));
                self.request(method, params)
            }
            Message::Raw(bytes) => return Err(bytes.clone()),
        })
    }

    /// What the server's loop does with one decoded body (`src/lsp/mod.rs`), without the
    /// `catch_unwind` it puts around handlers: here a panic is the finding.
    fn handle(&mut self, incoming: Incoming) {
        match incoming {
            Incoming::Request { id, method, params } => {
                if method == "textDocument/formatting" {
                    self.format(&params);
                }
                let reply = match requests::answer(&self.documents, &method, params) {
                    Ok(result) => protocol::result(id, result),
                    Err((code, message)) => protocol::error(id, code, message),
                };
                let _text = serde_json::to_string(&reply).expect("replies serialize");
            }
            Incoming::Notification { method, params } => self.notification(&method, params),
            Incoming::Response | Incoming::Invalid { .. } => {}
        }
    }

    fn notification(&mut self, method: &str, params: Value) {
        match method {
            "textDocument/didOpen" => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(params)
                    && p.text_document.text.len() <= MAX_TEXT
                {
                    let d = p.text_document;
                    self.documents.open(d.uri, d.text, d.version);
                }
            }
            "textDocument/didChange" => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(params)
                {
                    let uri = p.text_document.uri;
                    self.documents
                        .change(&uri, p.text_document.version, p.content_changes);
                    if self
                        .documents
                        .get(&uri)
                        .is_some_and(|d| d.text.len() > MAX_TEXT)
                    {
                        self.documents.close(&uri);
                    }
                }
            }
            "textDocument/didClose" => {
                if let Ok(p) =
                    serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(params)
                {
                    self.documents.close(&p.text_document.uri);
                }
            }
            "$/fuzz/check" => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DocumentSymbolParams>(params)
                    && let Some(document) = self.documents.get(&p.text_document.uri)
                {
                    let text = document.text.clone();
                    let report = check::check(&p.text_document.uri, &text, &self.documents);
                    let _text =
                        serde_json::to_string(&report.diagnostics).expect("diagnostics serialize");
                    let _hints = serde_json::to_string(&report.hints).expect("hints serialize");
                    let _reads = report.reads.len();
                }
            }
            _ => {}
        }
    }

    /// The server advertises no formatting; editors format through `emtm fmt`, which is
    /// what this runs on the document, with the formatter's own promise checked.
    fn format(&self, params: &Value) {
        let Some(uri) = params["textDocument"]["uri"]
            .as_str()
            .and_then(|u| Uri::from_str(u).ok())
        else {
            return;
        };
        let Some(document) = self.documents.get(&uri) else {
            return;
        };
        match format_source(&document.text) {
            Ok(once) => {
                let twice = format_source(&once).expect("formatted text formats");
                assert_eq!(once, twice, "formatting is not idempotent");
            }
            Err(FormatError::Syntax(_)) => {}
            Err(FormatError::Unsafe(why)) => panic!("the formatter refused its own output: {why}"),
        }
    }
}

fn frame(body: &[u8], out: &mut Vec<u8>) {
    out.extend_from_slice(format!("Content-Length: {}\r\n\r\n", body.len()).as_bytes());
    out.extend_from_slice(body);
}

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0xff).unwrap_or(data.len());
    let (text, rest) = data.split_at(split);
    if text.len() > MAX_TEXT {
        return;
    }
    let mut input = Unstructured::new(rest.get(1..).unwrap_or_default());
    let buffer_size = 1 + input.arbitrary::<u8>().unwrap_or(255) as usize;
    let mut messages = vec![Message::Open {
        doc: 0,
        text: Text::Any(String::from_utf8_lossy(text).into_owned()),
        version: 1,
    }];
    while messages.len() < MAX_MESSAGES
        && let Ok(message) = input.arbitrary::<Message>()
    {
        messages.push(message);
    }

    // The messages are encoded against the documents as the server will hold them when it
    // reads each, so positions are near their texts: each is applied as soon as it is framed.
    let mut session = Session {
        documents: Documents::default(),
        next_id: 0,
    };
    let mut stream = Vec::new();
    let mut sent = 0;
    let mut has_raw = false;
    for message in &messages {
        match session.encode(message) {
            Ok(body) => {
                let body = serde_json::to_vec(&body).expect("messages serialize");
                frame(&body, &mut stream);
                sent += 1;
                session.handle(protocol::classify(&body));
            }
            Err(bytes) => {
                stream.extend_from_slice(&bytes);
                has_raw = true;
            }
        }
    }

    // The same stream through the server's reader, in small pieces: every frame comes back
    // when no raw bytes were mixed in, and a fresh session fed from it must not fail either.
    let mut reader = FrameReader::new(BufReader::with_capacity(buffer_size, stream.as_slice()));
    let mut replay = Session {
        documents: Documents::default(),
        next_id: 0,
    };
    let mut bodies = 0;
    while let Some(frame) = reader.next_frame().expect("in-memory reads do not fail") {
        if let Frame::Body(body) = frame {
            bodies += 1;
            if has_raw {
                replay.handle(protocol::classify(&body));
            }
        }
    }
    if !has_raw {
        assert_eq!(bodies, sent, "frames lost without any bad input");
    }
});
