//! `emtm lsp` end to end: the built binary is started as a child process and spoken to in
//! JSON-RPC over its standard input and output, as an editor does.
//!
//! Nothing here depends on timing: after edits the test waits for the diagnostics of the
//! latest version, however long the server's quiet period is. A reader thread hands messages
//! over a channel whose generous timeout only keeps a broken server from hanging the suite.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use serde_json::{Value, json};

const PATIENCE: Duration = Duration::from_secs(120);

struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
    /// What the server answered to `initialize`.
    initialized: Value,
}

impl Client {
    fn start() -> Client {
        Client::start_with(json!({}))
    }

    /// A session whose `initialize` declares `capabilities`.
    fn start_with(capabilities: Value) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_emtm"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start emtm lsp");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (sender, messages) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            loop {
                let mut length = None;
                loop {
                    let mut line = String::new();
                    if reader.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(n) = line.strip_prefix("Content-Length: ") {
                        length = n.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; length.expect("a Content-Length header")];
                if reader.read_exact(&mut body).is_err() {
                    return;
                }
                let value: Value = serde_json::from_slice(&body).expect("JSON from the server");
                if sender.send(value).is_err() {
                    return;
                }
            }
        });
        let mut client = Client {
            child,
            stdin,
            messages,
            next_id: 0,
            initialized: Value::Null,
        };
        let result = client.request(
            "initialize",
            json!({ "processId": null, "rootUri": null, "capabilities": capabilities }),
        );
        assert!(
            result["capabilities"]["hoverProvider"]
                .as_bool()
                .unwrap_or(false),
            "{result}"
        );
        client.notify("initialized", json!({}));
        client.initialized = result;
        client
    }

    fn send(&mut self, message: Value) {
        let body = serde_json::to_vec(&message).expect("json");
        write!(self.stdin, "Content-Length: {}\r\n\r\n", body.len()).expect("write header");
        self.stdin.write_all(&body).expect("write body");
        self.stdin.flush().expect("flush");
    }

    /// Write `bytes` as they are: frames, broken frames, anything.
    fn send_raw(&mut self, bytes: &[u8]) {
        self.stdin.write_all(bytes).expect("write");
        self.stdin.flush().expect("flush");
    }

    /// A body in a correct frame.
    fn send_body(&mut self, body: &[u8]) {
        let mut frame = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
        frame.extend_from_slice(body);
        self.send_raw(&frame);
    }

    /// The next response (a message with an id and no method); notifications are dropped.
    fn response(&mut self) -> Value {
        loop {
            let message = self.messages.recv_timeout(PATIENCE).expect("a response");
            if message.get("method").is_none() && message.get("id").is_some() {
                return message;
            }
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Send a request and wait for its response (notifications in between are dropped).
    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let message = self.messages.recv_timeout(PATIENCE).expect("a response");
            if message["id"] == json!(id) {
                assert!(message.get("error").is_none(), "{method}: {message}");
                return message["result"].clone();
            }
        }
    }

    /// Wait for the diagnostics of `uri` at `version`.
    fn diagnostics(&mut self, uri: &str, version: i64) -> Vec<Value> {
        loop {
            let message = self.messages.recv_timeout(PATIENCE).expect("diagnostics");
            if message["method"] == "textDocument/publishDiagnostics"
                && message["params"]["uri"] == uri
                && message["params"]["version"] == json!(version)
            {
                return message["params"]["diagnostics"]
                    .as_array()
                    .cloned()
                    .unwrap_or_default();
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": uri, "languageId": "emtm", "version": 1, "text": text } }),
        );
    }

    fn change(&mut self, uri: &str, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": uri, "version": version }, "contentChanges": [{ "text": text }] }),
        );
    }

    fn at(&mut self, method: &str, uri: &str, line: u32, character: u32) -> Value {
        let mut params = json!({
            "textDocument": { "uri": uri },
            "position": { "line": line, "character": character },
        });
        if method == "textDocument/references" {
            params["context"] = json!({ "includeDeclaration": true });
        }
        self.request(method, params)
    }

    fn shut_down(mut self) {
        self.request("shutdown", Value::Null);
        self.notify("exit", Value::Null);
        let status = self.child.wait().expect("exit");
        assert!(status.success(), "the server exited with {status}");
    }
}

/// A test that fails mid-session leaves no server behind.
impl Drop for Client {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Line and UTF-16 column of the first `needle` in `text`, plus `shift` characters.
fn position(text: &str, needle: &str, shift: usize) -> (u32, u32) {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the text"));
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column: usize = before[line_start..].chars().map(char::len_utf16).sum();
    (line as u32, (column + shift) as u32)
}

const URI: &str = "file:///nonexistent/emtm-lsp-test/probe.emtm";

const BROKEN: &str = "use std.mechanics;\nmodel Probe {\n    param gap: µm = 40 µm; let w: kg = 2 m;\n    body boom { mass = 1 kg; com = [1, 0, 0] m; marker tip = [2, 0, 0] m; }\n    joint lift: revolute(world -> boom) { axis = [0, 1, 0]; }\n}\n";

const FIXED: &str = "use std.mechanics;\nmodel Probe {\n    /// The gap.\n    param gap: µm = 40 µm;\n    body boom { mass = 1 kg; com = [1, 0, 0] m; marker tip = [2, 0, 0] m; }\n    joint lift: revolute(world -> boom) { axis = [0, 1, 0]; init = 0 deg; }\n    instance d: RotaryDamper(q = lift, c = 1 N*m*s);\n    output reach: m = pos(boom.tip).x + gap;\n}\n";

#[test]
fn a_session_answers_every_request() {
    let mut client = Client::start();
    client.open(URI, BROKEN);
    let diagnostics = client.diagnostics(URI, 1);
    let mismatch = diagnostics
        .iter()
        .find(|d| d["code"] == "unit-mismatch")
        .unwrap_or_else(|| panic!("no unit mismatch in {diagnostics:?}"));
    // `µ` is one UTF-16 unit: the range is counted in those, not in bytes.
    let (line, column) = position(BROKEN, "2 m;", 0);
    assert_eq!(
        mismatch["range"]["start"],
        json!({ "line": line, "character": column }),
        "{mismatch}"
    );
    assert_eq!(mismatch["severity"], 1);
    assert!(
        mismatch["relatedInformation"]
            .as_array()
            .is_some_and(|r| !r.is_empty()),
        "{mismatch}"
    );

    client.change(URI, 2, "model Probe {");
    client.change(URI, 3, FIXED);
    let diagnostics = client.diagnostics(URI, 3);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");

    let (line, column) = position(FIXED, "gap;", 1);
    let hover = client.at("textDocument/hover", URI, line, column);
    let text = hover["contents"]["value"].as_str().unwrap_or("");
    assert!(
        text.contains("param gap: µm = 40 µm") && text.contains("The gap."),
        "{hover}"
    );

    let (line, column) = position(FIXED, "boom.tip", 6);
    let definition = client.at("textDocument/definition", URI, line, column);
    assert_eq!(definition["uri"], URI);
    let (tip_line, tip_column) = position(FIXED, "tip = [2", 0);
    assert_eq!(
        definition["range"]["start"],
        json!({ "line": tip_line, "character": tip_column })
    );

    let (line, column) = position(FIXED, "RotaryDamper", 3);
    let definition = client.at("textDocument/definition", URI, line, column);
    let target = definition["uri"].as_str().unwrap_or("");
    assert!(
        target.starts_with("file://") && target.ends_with("/mechanics.emtm"),
        "{definition}"
    );

    let (line, column) = position(FIXED, "boom.tip", 5);
    let completion = client.at("textDocument/completion", URI, line, column);
    let labels: Vec<&str> = completion
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|c| c["label"].as_str())
        .collect();
    assert_eq!(labels, ["tip"]);

    let references = client.at("textDocument/references", URI, line, column - 2);
    assert_eq!(references.as_array().map(Vec::len), Some(3), "{references}");

    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    let model = &symbols[0];
    assert_eq!(model["name"], "Probe");
    let children: Vec<&str> = model["children"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|c| c["name"].as_str())
        .collect();
    assert_eq!(children, ["gap", "boom", "lift", "d", "reach"]);

    client.shut_down();
}

/// A library file of a component and a model that imports and uses it.
const LIB_URI: &str = "file:///nonexistent/emtm-lsp-test/parts.emtm";
const MAIN_URI: &str = "file:///nonexistent/emtm-lsp-test/main.emtm";
const LIB: &str = "component Restrictor(a: node, b: node, r: Pa*s/m^3) {
    flow through(a -> b) = (a - b) / r;
}
";
const MAIN: &str = "use \"parts.emtm\";
model M {
    node tank { pressure = 0 bar; }
    node supply { volume = 1 L; bulk_modulus = 1.4 GPa; init = 0 bar; }
    instance leak: Restrictor(a = supply, b = tank, r = 1e11 Pa*s/m^3);
    flow back(supply -> tank) = leak.through;
}
";

/// A session with [`LIB`] and [`MAIN`] open, checked without a diagnostic.
fn open_library_and_importer() -> Client {
    let mut client = Client::start();
    client.open(LIB_URI, LIB);
    client.open(MAIN_URI, MAIN);
    let diagnostics = client.diagnostics(MAIN_URI, 1);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    client
}

/// A library file and a model that imports it, both open: the references of a component's
/// item, asked for in the library, include its use in the model.
#[test]
fn references_reach_the_open_documents_that_import_the_declaration() {
    let mut client = open_library_and_importer();
    let (line, column) = position(LIB, "through(a", 2);
    let references = client.at("textDocument/references", LIB_URI, line, column);
    let found: Vec<(String, Value)> = references
        .as_array()
        .into_iter()
        .flatten()
        .map(|l| {
            (
                l["uri"].as_str().unwrap_or("").to_owned(),
                l["range"]["start"].clone(),
            )
        })
        .collect();
    let (use_line, use_column) = position(MAIN, "leak.through", 5);
    assert_eq!(
        found,
        [
            (
                LIB_URI.to_owned(),
                json!({ "line": line, "character": column - 2 })
            ),
            (
                MAIN_URI.to_owned(),
                json!({ "line": use_line, "character": use_column })
            ),
        ],
        "{references}"
    );
    // The declaration's parameter is used in the library, and given in the model.
    let (line, column) = position(LIB, "r: Pa", 0);
    let references = client.at("textDocument/references", LIB_URI, line, column);
    let uris: Vec<&str> = references
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|l| l["uri"].as_str())
        .collect();
    assert_eq!(uris, [LIB_URI, LIB_URI, MAIN_URI], "{references}");
    client.shut_down();
}

#[test]
fn truncated_and_garbage_edits_never_end_the_session() {
    let example =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/crane.emtm"))
            .expect("example");
    let mut client = Client::start();
    client.open(URI, "");
    let mut version = 1;
    let boundaries: Vec<usize> = (0..=example.len())
        .filter(|&i| example.is_char_boundary(i))
        .collect();
    for &end in boundaries.iter().step_by(3) {
        version += 1;
        client.change(URI, version, &example[..end]);
    }
    // Random byte edits (a fixed xorshift sequence), each followed by a request.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut bytes = example.clone().into_bytes();
    for round in 0..300 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let at = (state as usize) % bytes.len().max(1);
        match round % 3 {
            0 => bytes[at] = (state >> 32) as u8,
            1 => {
                bytes.remove(at);
            }
            _ => bytes.insert(at, b"{}();.:\"/*"[(state >> 40) as usize % 10]),
        }
        let text = String::from_utf8_lossy(&bytes).into_owned();
        version += 1;
        client.change(URI, version, &text);
        let line = ((state >> 20) % 100) as u32;
        let character = ((state >> 30) % 80) as u32;
        let method = [
            "textDocument/hover",
            "textDocument/completion",
            "textDocument/definition",
            "textDocument/references",
        ][round % 4];
        client.at(method, URI, line, character);
    }
    client.change(URI, version + 1, &example);
    let diagnostics = client.diagnostics(URI, version + 1);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    client.shut_down();
}

/// The error code of the next response, and its id.
fn error_of(client: &mut Client) -> (Value, Option<i64>) {
    let response = client.response();
    (response["id"].clone(), response["error"]["code"].as_i64())
}

/// Every kind of malformed input in one session: bad JSON, JSON that is no message, bytes that
/// are not UTF-8, broken and hostile headers, a second `initialize`. Each is answered with the
/// error JSON-RPC prescribes or skipped, and afterwards a valid request is answered.
#[test]
fn malformed_messages_never_end_the_session() {
    let mut client = Client::start();
    client.open(URI, FIXED);
    let parse_error = Some(-32700);
    let invalid_request = Some(-32600);

    client.send_body(br#"{"jsonrpc": "2.0", "id": 1, "#);
    assert_eq!(error_of(&mut client), (Value::Null, parse_error));
    client.send_body(b"\xff\xfe{}");
    assert_eq!(error_of(&mut client), (Value::Null, parse_error));
    client.send_body(b"[]");
    assert_eq!(error_of(&mut client), (Value::Null, invalid_request));
    client.send_body(b"null");
    assert_eq!(error_of(&mut client), (Value::Null, invalid_request));
    client.send_body(br#"{"jsonrpc":"2.0","id":70,"method":5}"#);
    assert_eq!(error_of(&mut client), (json!(70), invalid_request));
    client.send_body(br#"{"jsonrpc":"2.0","id":71,"method":"textDocument/hover","params":3}"#);
    assert_eq!(error_of(&mut client), (json!(71), invalid_request));
    client.send_body(br#"{"jsonrpc":"2.0","id":72,"method":"textDocument/hover","params":{}}"#);
    assert_eq!(error_of(&mut client), (json!(72), Some(-32602)));

    // Frames that cannot be read are skipped, up to the next `Content-Length:`.
    client.send_raw(b"not a header\r\n\r\n{}");
    client.send_raw(b"Content-Length: 12abc\r\n\r\n{}");
    client.send_raw(b"Content-Type: application/json\r\n\r\n{}");
    client.send_raw(b"Content-Length: -5\r\n\r\n");
    client.send_raw(&[b'x'; 10_000]);
    // Past the limit: refused unread, not allocated.
    client.send_raw(b"Content-Length: 99999999999999\r\n\r\n{\"id\":");

    client.next_id += 1;
    let id = client.next_id;
    client.send(json!({
        "jsonrpc": "2.0", "id": id, "method": "initialize",
        "params": { "processId": null, "rootUri": null, "capabilities": {} },
    }));
    assert_eq!(error_of(&mut client), (json!(id), invalid_request));

    let (line, column) = position(FIXED, "gap;", 1);
    let hover = client.at("textDocument/hover", URI, line, column);
    let text = hover["contents"]["value"].as_str().unwrap_or("");
    assert!(text.contains("param gap: µm = 40 µm"), "{hover}");
    client.shut_down();
}

/// The check of a large model runs beside the request loop: a hover in another document is
/// answered before the large one's diagnostics arrive. The model's check takes seconds, the
/// hover milliseconds; a server that checked on its request loop would answer only after
/// publishing the large model's diagnostics.
#[test]
fn a_hover_is_answered_while_a_large_model_is_checked() {
    let big_uri = "file:///nonexistent/emtm-lsp-test/big.emtm";
    let mut big = String::from("model Big {\n");
    for i in 0..40_000 {
        big.push_str(&format!(
            "    param p{i}: kg = {i}.5 kg;\n    let x{i}: kg = p{i} * 2 + 1 kg;\n"
        ));
    }
    big.push_str("    state y = 0;\n    der(y) = 1 / 1 s;\n}\n");
    let mut client = Client::start_with(json!({ "window": { "workDoneProgress": true } }));
    client.open(big_uri, &big);
    // The large model's check has begun when the server says so.
    let begun = loop {
        let message = client
            .messages
            .recv_timeout(PATIENCE)
            .expect("the check's progress");
        if message["method"] == "$/progress" && message["params"]["value"]["kind"] == "begin" {
            break message;
        }
    };
    assert_eq!(
        begun["params"]["value"]["message"], "checking big.emtm",
        "{begun}"
    );
    client.open(URI, FIXED);
    let (line, column) = position(FIXED, "gap;", 1);
    client.next_id += 1;
    let id = client.next_id;
    client.send(json!({
        "jsonrpc": "2.0", "id": id, "method": "textDocument/hover",
        "params": { "textDocument": { "uri": URI }, "position": { "line": line, "character": column } },
    }));
    loop {
        let message = client.messages.recv_timeout(PATIENCE).expect("the hover");
        assert!(
            !(message["method"] == "textDocument/publishDiagnostics"
                && message["params"]["uri"] == big_uri),
            "the large model's diagnostics came before the hover"
        );
        if message["id"] == json!(id) {
            let text = message["result"]["contents"]["value"]
                .as_str()
                .unwrap_or("");
            assert!(text.contains("param gap"), "{message}");
            break;
        }
    }
    let diagnostics = client.diagnostics(big_uri, 1);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    client.shut_down();
}

/// `use` of a named pipe: a diagnostic at the import, at once. Opening a pipe for reading
/// waits for a writer, which never comes here; the test's patience ends a regression.
#[cfg(unix)]
#[test]
fn an_import_of_a_named_pipe_is_reported_not_waited_for() {
    let dir = std::env::temp_dir().join(format!("emtm-lsp-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let status = std::process::Command::new("mkfifo")
        .arg(dir.join("parts.emtm"))
        .status()
        .expect("mkfifo");
    assert!(status.success());
    let uri = format!("file://{}/model.emtm", dir.display());
    let text = "use \"parts.emtm\";\nmodel M { state x = 1; der(x) = -x / 1 s; }\n";
    let mut client = Client::start();
    client.open(&uri, text);
    let diagnostics = client.diagnostics(&uri, 1);
    let import = diagnostics
        .iter()
        .find(|d| d["code"] == "unreadable-import")
        .unwrap_or_else(|| panic!("no unreadable-import in {diagnostics:?}"));
    assert_eq!(
        import["range"]["start"],
        json!({ "line": 0, "character": 4 }),
        "{import}"
    );
    assert!(
        import["message"]
            .as_str()
            .is_some_and(|m| m.contains("named pipe")),
        "{import}"
    );
    // Hover reads the imports too.
    client.at("textDocument/hover", &uri, 1, 6);
    client.shut_down();
}

/// Resident memory of the server process, in bytes (Linux only).
#[cfg(target_os = "linux")]
fn resident_bytes(child: &Child) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id()))
        .expect("the server's /proc status");
    let kib: u64 = status
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .expect("VmRSS in /proc status");
    kib * 1024
}

/// Thousands of edits of a 60 kB document: the server keeps only the latest text, so its
/// memory after 3,000 edits is about what it was after 300. A server that kept one copy per
/// edit would grow by some 160 MB here.
#[cfg(target_os = "linux")]
#[test]
fn memory_stays_bounded_over_thousands_of_edits() {
    let example = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/crane_cycle.emtm"
    ))
    .expect("example");
    // The model with a long comment appended: a large document, every version different.
    let padding = "// ".to_string() + &"x".repeat(98) + "\n";
    let big = example.clone() + &padding.repeat(500);
    let mut client = Client::start();
    client.open(URI, &big);
    let mut version = 1;
    let mut edit = |client: &mut Client, n: usize| {
        for i in 0..n {
            version += 1;
            let text = format!("{big}// edit {i}\n");
            client.change(URI, version, &text);
        }
        // The diagnostics of the last version: every edit before it has been read.
        client.diagnostics(URI, version);
    };
    edit(&mut client, 300);
    let after_warm_up = resident_bytes(&client.child);
    edit(&mut client, 2700);
    let after_all = resident_bytes(&client.child);
    let growth = after_all.saturating_sub(after_warm_up);
    assert!(
        growth < 32 << 20,
        "resident memory grew by {growth} bytes over 2,700 edits ({after_warm_up} -> {after_all})"
    );
    client.shut_down();
}

#[test]
fn the_editor_files_parse_and_highlight_every_keyword() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/editors/vscode");
    for name in [
        "package.json",
        "language-configuration.json",
        "syntaxes/emtm.tmLanguage.json",
    ] {
        let text = std::fs::read_to_string(format!("{dir}/{name}")).expect("readable");
        serde_json::from_str::<Value>(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let grammar: Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{dir}/syntaxes/emtm.tmLanguage.json")).expect("grammar"),
    )
    .expect("json");
    let patterns = grammar["repository"]["keywords"]["patterns"]
        .as_array()
        .expect("keyword patterns");
    let highlighted: Vec<String> = patterns
        .iter()
        .filter_map(|p| p["match"].as_str())
        .flat_map(|m| {
            m.trim_start_matches("\\b(")
                .trim_end_matches(")\\b")
                .split('|')
                .map(str::to_owned)
                .collect::<Vec<_>>()
        })
        .collect();
    // The compiler's table of keywords, which its own tests check against `grammar.pest`.
    let keywords: Vec<&str> = emtm_compiler::lexicon::KEYWORDS
        .iter()
        .map(|k| k.word)
        .collect();
    assert!(keywords.len() > 40, "only {keywords:?} in the lexicon");
    let missing: Vec<&&str> = keywords
        .iter()
        .filter(|k| !highlighted.iter().any(|h| h == **k))
        .collect();
    assert!(missing.is_empty(), "not highlighted: {missing:?}");
}

/// Inlay hints: the unit lowering inferred for each declaration written without one, after
/// its name, from the latest check of the text open now. The expected units are derived by
/// hand: kg·m/s² is a newton, N·m the customary name of energy and torque, m/s² has no name.
#[test]
fn inlay_hints_show_the_units_lowering_inferred() {
    let uri = "file:///nonexistent/emtm-lsp-test/hints.emtm";
    let text = "model Hints {\n    param m: kg = 2 kg;\n    param g = 9.81 m/s^2;\n    let w = m * g;\n    let ratio = w / (1 N);\n    state x = 0 m;\n    der(x) = 1 m/s;\n    output work = w * x;\n}\n";
    let mut client = Client::start();
    client.open(uri, text);
    let diagnostics = client.diagnostics(uri, 1);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let whole =
        json!({ "start": { "line": 0, "character": 0 }, "end": { "line": 9, "character": 0 } });
    let hints = client.request(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": uri }, "range": whole }),
    );
    let found: Vec<(u32, u32, String)> = hints
        .as_array()
        .expect("an array of hints")
        .iter()
        .map(|h| {
            (
                h["position"]["line"].as_u64().unwrap_or(0) as u32,
                h["position"]["character"].as_u64().unwrap_or(0) as u32,
                h["label"].as_str().unwrap_or("").to_owned(),
            )
        })
        .collect();
    let at = |needle: &str, name: &str, label: &str| {
        let (line, column) = position(text, needle, name.len());
        (line, column, label.to_owned())
    };
    // `m` has its unit written and `ratio` is a pure number: neither gets a hint.
    assert_eq!(
        found,
        [
            at("g = 9.81", "g", ": m/s^2"),
            at("w = m * g", "w", ": N"),
            at("x = 0 m", "x", ": m"),
            at("work = w", "work", ": N*m"),
        ],
        "{hints}"
    );
    // Only the hints inside the range asked for.
    let line_three =
        json!({ "start": { "line": 3, "character": 0 }, "end": { "line": 3, "character": 40 } });
    let some = client.request(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": uri }, "range": line_three }),
    );
    assert_eq!(some.as_array().map(Vec::len), Some(1), "{some}");
    // An edit not yet checked has no hints (they would sit at the old places); its check
    // brings the new ones.
    let edited = text.replace("let w = m * g;", "let weight = m * g;\n    let w = weight;");
    client.change(uri, 2, &edited);
    let stale = client.request(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": uri }, "range": whole }),
    );
    let during = stale.as_array().map_or(0, Vec::len);
    let _ = client.diagnostics(uri, 2);
    let fresh = client.request(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": uri }, "range": whole }),
    );
    assert!(during == 0 || during == 5, "{stale}");
    assert_eq!(fresh.as_array().map(Vec::len), Some(5), "{fresh}");
    client.shut_down();
}

/// A check is work in progress for an editor that shows it: the server creates a token, begins
/// with the document's name before the diagnostics and ends after them; an editor that did not
/// say it shows progress gets none of it.
#[test]
fn a_check_is_shown_as_work_in_progress_where_the_editor_shows_it() {
    let mut client = Client::start_with(json!({ "window": { "workDoneProgress": true } }));
    client.open(URI, FIXED);
    let mut seen = Vec::new();
    loop {
        let message = client.messages.recv_timeout(PATIENCE).expect("progress");
        let method = message["method"].as_str().unwrap_or("").to_owned();
        match method.as_str() {
            "window/workDoneProgress/create" => {
                seen.push(format!("create {}", message["params"]["token"]));
            }
            "$/progress" => seen.push(format!(
                "{} {}",
                message["params"]["value"]["kind"].as_str().unwrap_or(""),
                message["params"]["token"]
            )),
            "textDocument/publishDiagnostics" => seen.push("diagnostics".to_owned()),
            _ => {}
        }
        if seen.last().is_some_and(|s| s.starts_with("end")) {
            break;
        }
    }
    let token = seen[0].trim_start_matches("create ").to_owned();
    assert_eq!(
        seen,
        [
            format!("create {token}"),
            format!("begin {token}"),
            format!("end {token}"),
        ],
        "the diagnostics follow the end"
    );
    let _ = client.diagnostics(URI, 1);
    client.shut_down();

    let mut quiet = Client::start();
    quiet.open(URI, FIXED);
    let _ = quiet.diagnostics(URI, 1);
    quiet.notify("exit", Value::Null);
    while let Ok(message) = quiet.messages.recv_timeout(Duration::from_secs(5)) {
        assert_ne!(message["method"], "$/progress", "{message}");
    }
}

/// Semantic tokens decoded from the protocol's relative encoding: absolute line, UTF-16
/// column, length, the token type's legend name and whether it is a declaration.
fn decoded_tokens(legend: &Value, data: &Value) -> Vec<(u32, u32, u32, String, bool)> {
    let types: Vec<&str> = legend["tokenTypes"]
        .as_array()
        .expect("token types")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let numbers: Vec<u32> = data
        .as_array()
        .expect("data")
        .iter()
        .map(|n| n.as_u64().expect("a number") as u32)
        .collect();
    let (mut line, mut column) = (0, 0);
    numbers
        .chunks(5)
        .map(|t| {
            line += t[0];
            column = if t[0] == 0 { column + t[1] } else { t[1] };
            (
                line,
                column,
                t[2],
                types[t[3] as usize].to_owned(),
                t[4] == 1,
            )
        })
        .collect()
}

#[test]
fn semantic_tokens_classify_names_from_the_check_and_units() {
    const TEXT: &str = "enum Valve { open, shut }
component Spring(b: body, k: N/m) {
    let f: N = k * 1 m;
}
model P {
    param kk: N/m = 2 N/µm;
    state x: m = 0 m;
    der(x) = 1 m/s * kk / (1 N/m);
    discrete v: Valve = open;
    body b { mass = 1 kg; }
    joint j: revolute(world -> b) { axis = [0, 1, 0]; init = 0 deg; }
    instance s: Spring(b = b, k = kk);
}
";
    let mut client = Client::start();
    client.open(URI, TEXT);
    let capabilities =
        client.initialized["capabilities"]["semanticTokensProvider"]["legend"].clone();
    let nowhere = client.request(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": "file:///nowhere.emtm" } }),
    );
    assert_eq!(nowhere, Value::Null, "no such document");
    let result = client.request(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": URI } }),
    );
    let tokens = decoded_tokens(&capabilities, &result["data"]);
    let expected: Vec<(u32, u32, u32, &str, bool)> = vec![
        (0, 13, 4, "enumMember", true),
        (0, 19, 4, "enumMember", true),
        (1, 10, 6, "class", true),
        (1, 17, 1, "body", true),
        (1, 26, 1, "parameter", true),
        (1, 29, 3, "unit", false),
        (2, 8, 1, "let", true),
        (2, 11, 1, "unit", false),
        (2, 15, 1, "parameter", false),
        (2, 21, 1, "unit", false),
        (5, 10, 2, "parameter", true),
        (5, 14, 3, "unit", false),
        // `µ` is one UTF-16 unit (two bytes).
        (5, 22, 4, "unit", false),
        (6, 10, 1, "state", true),
        (6, 13, 1, "unit", false),
        (6, 19, 1, "unit", false),
        (7, 8, 1, "state", false),
        (7, 15, 3, "unit", false),
        (7, 21, 2, "parameter", false),
        (7, 29, 3, "unit", false),
        (8, 13, 1, "state", true),
        (8, 24, 4, "enumMember", false),
        (9, 9, 1, "body", true),
        (9, 22, 2, "unit", false),
        (10, 10, 1, "joint", true),
        (10, 31, 1, "body", false),
        (10, 63, 3, "unit", false),
        (11, 16, 6, "class", false),
        (11, 23, 1, "body", false),
        (11, 27, 1, "body", false),
        (11, 30, 1, "parameter", false),
        (11, 34, 2, "parameter", false),
    ];
    let got: Vec<(u32, u32, u32, &str, bool)> = tokens
        .iter()
        .map(|(l, c, n, t, d)| (*l, *c, *n, t.as_str(), *d))
        .collect();
    assert_eq!(got, expected, "{result}");
    client.shut_down();
}

#[test]
fn quick_fixes_replace_a_misspelt_name_and_unit_with_the_suggestion() {
    const TEXT: &str = "model P {\n    param m: kgg = 1 kg;\n    param k: N/m = 2 N/m;\n    output f: N = kk * 1 m;\n}\n";
    let mut client = Client::start();
    client.open(URI, TEXT);
    let diagnostics = client.diagnostics(URI, 1);
    let mut fixed = Vec::new();
    for code in ["unknown-unit", "unknown-name"] {
        let diagnostic = diagnostics
            .iter()
            .find(|d| d["code"] == code)
            .unwrap_or_else(|| panic!("no {code} in {diagnostics:?}"));
        let actions = client.request(
            "textDocument/codeAction",
            json!({
                "textDocument": { "uri": URI },
                "range": diagnostic["range"],
                "context": { "diagnostics": [diagnostic] },
            }),
        );
        let actions = actions.as_array().expect("actions");
        assert_eq!(actions.len(), 1, "{code}: {actions:?}");
        assert_eq!(actions[0]["kind"], "quickfix");
        let edits = &actions[0]["edit"]["changes"][URI];
        fixed.push((actions[0]["title"].clone(), edits.clone()));
    }
    let (unit_line, unit_column) = position(TEXT, "kgg", 0);
    let (name_line, name_column) = position(TEXT, "kk *", 0);
    assert_eq!(
        fixed,
        [
            (
                json!("Replace `kgg` with `kg`"),
                json!([{ "range": {
                    "start": { "line": unit_line, "character": unit_column },
                    "end": { "line": unit_line, "character": unit_column + 3 } },
                    "newText": "kg" }])
            ),
            (
                json!("Replace `kk` with `k`"),
                json!([{ "range": {
                    "start": { "line": name_line, "character": name_column },
                    "end": { "line": name_line, "character": name_column + 2 } },
                    "newText": "k" }])
            ),
        ]
    );
    // Once the text has changed under it, a diagnostic offers nothing.
    let stale = diagnostics
        .iter()
        .find(|d| d["code"] == "unknown-name")
        .expect("unknown-name")
        .clone();
    client.change(URI, 2, &TEXT.replace("kk *", "k  *"));
    let actions = client.request(
        "textDocument/codeAction",
        json!({ "textDocument": { "uri": URI }, "range": stale["range"],
            "context": { "diagnostics": [stale] } }),
    );
    assert_eq!(actions, json!([]));
    client.shut_down();
}

/// A suggested unit that is another quantity (`5 kgf` is not `5 N`: 1 kgf = 9.80665 N; a
/// prefix of another case) or a compound unit after `/` (`N/kmh` is not `N/km/h`) is shown in
/// the message but never offered as a one-click edit.
#[test]
fn no_quick_fix_changes_what_a_number_means() {
    const TEXT: &str = "model P {
    param f: N = 5 kgf;
    param c: N*h/km = 2 N/kmh;
    param e: J = 1 mwh;
    state x = 0;
    der(x) = 1 / 1 s;
}
";
    let mut client = Client::start();
    client.open(URI, TEXT);
    let diagnostics = client.diagnostics(URI, 1);
    let units: Vec<&Value> = diagnostics
        .iter()
        .filter(|d| d["code"] == "unknown-unit")
        .collect();
    assert_eq!(units.len(), 3, "{diagnostics:?}");
    for diagnostic in units {
        assert!(diagnostic.get("data").is_none(), "{diagnostic}");
        let actions = client.request(
            "textDocument/codeAction",
            json!({ "textDocument": { "uri": URI }, "range": diagnostic["range"],
                "context": { "diagnostics": [diagnostic] } }),
        );
        assert_eq!(actions, json!([]), "{diagnostic}");
    }
    client.shut_down();
}

#[test]
fn rename_edits_every_reference_in_the_open_files_and_refuses_taken_names() {
    let mut client = open_library_and_importer();

    let (line, column) = position(MAIN, "supply, b", 1);
    let prepared = client.request(
        "textDocument/prepareRename",
        json!({ "textDocument": { "uri": MAIN_URI }, "position": { "line": line, "character": column } }),
    );
    assert_eq!(
        prepared,
        json!({ "start": { "line": line, "character": column - 1 },
            "end": { "line": line, "character": column + 5 } })
    );

    // The component parameter `r`, renamed from its use in the model: its declaration and
    // use in the library, and the argument's name in the model.
    let (line, column) = position(MAIN, "r = 1e11", 0);
    let edit = client.request(
        "textDocument/rename",
        json!({ "textDocument": { "uri": MAIN_URI },
            "position": { "line": line, "character": column }, "newName": "resistance" }),
    );
    let at = |text: &str, needle: &str, length: u32| {
        let (line, column) = position(text, needle, 0);
        json!({ "range": { "start": { "line": line, "character": column },
            "end": { "line": line, "character": column + length } }, "newText": "resistance" })
    };
    assert_eq!(
        edit,
        json!({ "changes": {
            LIB_URI: [at(LIB, "r: Pa", 1), at(LIB, "r;", 1)],
            MAIN_URI: [at(MAIN, "r = 1e11", 1)],
        } })
    );

    // Taken names and keywords are refused with an error, and nothing is edited.
    for (new_name, why) in [
        ("tank", "already declared"),
        ("model", "keyword"),
        ("2x", "not a name"),
    ] {
        let (line, column) = position(MAIN, "supply {", 0);
        client.next_id += 1;
        let id = client.next_id;
        client.send(
            json!({ "jsonrpc": "2.0", "id": id, "method": "textDocument/rename",
            "params": { "textDocument": { "uri": MAIN_URI },
                "position": { "line": line, "character": column }, "newName": new_name } }),
        );
        let answer = client.response();
        assert_eq!(answer["id"], json!(id));
        assert_eq!(answer["error"]["code"], -32803, "{new_name}: {answer}");
        let message = answer["error"]["message"].as_str().unwrap_or("");
        assert!(message.contains(why), "{new_name}: {message}");
    }
    client.shut_down();
}
