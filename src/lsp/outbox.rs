//! Writing to the editor: every thread hands its messages to one writer thread, which frames
//! them on standard output in the order they were handed over.

use std::io::Write;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use lsp_types::notification::{Notification as _, PublishDiagnostics};
use lsp_types::{Diagnostic, PublishDiagnosticsParams, Uri};
use serde_json::Value;

use super::protocol;

enum Outgoing {
    Message(Value),
    /// Everything handed over before this is written; stop.
    Finish,
}

/// A handle for sending; cheap to clone.
#[derive(Clone)]
pub struct Outbox {
    sender: Sender<Outgoing>,
}

/// The thread that writes.
pub struct Writer {
    thread: JoinHandle<()>,
}

pub fn start() -> (Outbox, Writer) {
    let (sender, receiver) = channel();
    let thread = std::thread::spawn(move || write_all(&receiver));
    (Outbox { sender }, Writer { thread })
}

impl Writer {
    /// Write what was handed over so far, then stop.
    pub fn finish(self, outbox: &Outbox) {
        let _ = outbox.sender.send(Outgoing::Finish);
        let _ = self.thread.join();
    }
}

impl Outbox {
    /// Queue `message`. Once the editor has gone this does nothing: the request loop ends when
    /// standard input does.
    pub fn send(&self, message: Value) {
        let _ = self.sender.send(Outgoing::Message(message));
    }

    pub fn publish(&self, uri: Uri, diagnostics: Vec<Diagnostic>, version: Option<i32>) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        let params = serde_json::to_value(params).unwrap_or_default();
        self.send(protocol::notification(PublishDiagnostics::METHOD, params));
    }

    /// Ask the editor to request inlay hints again (`workspace/inlayHint/refresh`); its
    /// answer is ignored.
    pub fn refresh_inlay_hints(&self) {
        self.request("workspace/inlayHint/refresh", None);
    }

    /// Send a request to the editor under an id of its own (`emtm/N`), and return N. The
    /// request loop ignores the answers.
    pub fn request(&self, method: &str, params: Option<Value>) -> u64 {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut message = serde_json::json!({
            "jsonrpc": "2.0",
            "id": format!("emtm/{n}"),
            "method": method,
        });
        if let Some(params) = params {
            message["params"] = params;
        }
        self.send(message);
        n
    }

    /// Tell the editor's log (`window/logMessage`) and standard error.
    pub fn log(&self, message: &str) {
        eprintln!("emtm lsp: {message}");
        self.send(protocol::notification(
            "window/logMessage",
            serde_json::json!({ "type": 2, "message": format!("emtm: {message}") }),
        ));
    }

    /// Show `message` to the user (`window/showMessage`), as an error, and log it.
    pub fn show(&self, message: &str) {
        self.log(message);
        self.send(protocol::notification(
            "window/showMessage",
            serde_json::json!({ "type": 1, "message": format!("emtm: {message}") }),
        ));
    }
}

fn write_all(receiver: &Receiver<Outgoing>) {
    let mut stdout = std::io::stdout().lock();
    while let Ok(Outgoing::Message(message)) = receiver.recv() {
        let Ok(body) = serde_json::to_vec(&message) else {
            continue;
        };
        let written = write!(stdout, "Content-Length: {}\r\n\r\n", body.len())
            .and_then(|()| stdout.write_all(&body))
            .and_then(|()| stdout.flush());
        if written.is_err() {
            // The editor has gone.
            return;
        }
    }
}
