//! Checks in the background: one worker thread compiles documents, one at a time, while the
//! request loop goes on answering.
//!
//! The loop hands over a [`Job`]: a document and a snapshot of every open text. Jobs wait in a
//! queue that holds at most one per document, so a newer version replaces a pending check of an
//! older one, and a burst of edits costs one compile. A check that is already running cannot be
//! stopped half way (the compiler has no such point), but its result is dropped when the
//! document has changed or closed meanwhile, or when a newer check of it is queued: diagnostics
//! of an outdated text never reach the editor.

use std::collections::{HashMap, VecDeque};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

use lsp_types::Uri;

use super::check;
use super::documents::Documents;
use super::outbox::Outbox;

/// A check to run.
pub struct Job {
    pub uri: Uri,
    /// The document's generation when the job was made (see [`Checker::touch`]).
    pub generation: u64,
    pub documents: Documents,
}

pub struct Checker {
    shared: Arc<Shared>,
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
}

#[derive(Default)]
struct State {
    queue: VecDeque<Job>,
    /// Bumped on every edit and on close: a result computed for an older generation is stale.
    generations: HashMap<Uri, u64>,
    /// The files each document's latest check read, by the names `check` gives them.
    reads: HashMap<Uri, Vec<String>>,
    /// Each document's unit hints from its latest check, with the version they are for.
    hints: HashMap<Uri, (i32, Vec<lsp_types::InlayHint>)>,
    /// Whether the editor asks for hints again when told they changed.
    refresh_hints: bool,
    /// Whether the editor shows work in progress (`$/progress`) for a check.
    report_progress: bool,
    stopped: bool,
}

impl Checker {
    /// Start the worker; it publishes through `outbox`.
    pub fn start(outbox: Outbox) -> Checker {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            wake: Condvar::new(),
        });
        let worker = Arc::clone(&shared);
        std::thread::Builder::new()
            .name("emtm-lsp-check".to_owned())
            .spawn(move || work(&worker, &outbox))
            .map(drop)
            .unwrap_or_else(|e| eprintln!("emtm lsp: cannot start the check thread: {e}"));
        Checker { shared }
    }

    /// Record that `uri` changed (or closed); its new generation.
    pub fn touch(&self, uri: &Uri) -> u64 {
        let mut state = self.lock();
        let generation = state.generations.entry(uri.clone()).or_default();
        *generation += 1;
        *generation
    }

    pub fn generation(&self, uri: &Uri) -> u64 {
        self.lock()
            .generations
            .get(uri)
            .copied()
            .unwrap_or_default()
    }

    /// Forget `uri`, which has closed.
    pub fn forget(&self, uri: &Uri) {
        let mut state = self.lock();
        state.queue.retain(|job| &job.uri != uri);
        state.reads.remove(uri);
        state.hints.remove(uri);
        if let Some(generation) = state.generations.get_mut(uri) {
            *generation += 1;
        }
    }

    /// Queue `job`, replacing a pending check of the same document.
    pub fn submit(&self, job: Job) {
        let mut state = self.lock();
        state.queue.retain(|queued| queued.uri != job.uri);
        state.queue.push_back(job);
        self.shared.wake.notify_one();
    }

    /// The unit hints of `uri` in `range`, if its latest check was of `version`: hints of an
    /// older text would sit at the wrong places (the editor asks again after the next check).
    pub fn hints(
        &self,
        uri: &Uri,
        version: i32,
        range: lsp_types::Range,
    ) -> Vec<lsp_types::InlayHint> {
        let state = self.lock();
        let Some((checked, hints)) = state.hints.get(uri) else {
            return Vec::new();
        };
        if *checked != version {
            return Vec::new();
        }
        let inside = |p: lsp_types::Position| {
            (p.line, p.character) >= (range.start.line, range.start.character)
                && (p.line, p.character) <= (range.end.line, range.end.character)
        };
        hints
            .iter()
            .filter(|h| inside(h.position))
            .cloned()
            .collect()
    }

    /// Whether the editor refreshes inlay hints when asked to, and whether it shows work in
    /// progress (its `initialize` says).
    pub fn set_client_support(&self, refresh_hints: bool, report_progress: bool) {
        let mut state = self.lock();
        state.refresh_hints = refresh_hints;
        state.report_progress = report_progress;
    }

    /// Whether `uri`'s latest check read the file named `name`; unknown (never checked) counts
    /// as yes.
    pub fn reads(&self, uri: &Uri, name: &str) -> bool {
        self.lock()
            .reads
            .get(uri)
            .is_none_or(|files| files.iter().any(|f| f == name))
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        lock(&self.shared)
    }
}

impl Drop for Checker {
    fn drop(&mut self) {
        self.lock().stopped = true;
        self.shared.wake.notify_one();
    }
}

/// A poisoned lock only means a panic elsewhere; the state is still consistent (every
/// update is a single insert or removal).
fn lock(shared: &Shared) -> MutexGuard<'_, State> {
    shared
        .state
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn work(shared: &Shared, outbox: &Outbox) {
    loop {
        let job = {
            let mut state = lock(shared);
            loop {
                if state.stopped {
                    return;
                }
                if let Some(job) = state.queue.pop_front() {
                    break job;
                }
                state = shared
                    .wake
                    .wait(state)
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
            }
        };
        let Some(document) = job.documents.get(&job.uri) else {
            continue;
        };
        let version = document.version;
        let progress = lock(shared)
            .report_progress
            .then(|| Progress::begin(outbox, &job.uri));
        let checked = catch_unwind(AssertUnwindSafe(|| {
            check::check(&job.uri, &document.text, &job.documents)
        }));
        if let Some(progress) = progress {
            progress.end(outbox);
        }
        let report = checked.unwrap_or_else(|_| {
            let internal = lsp_types::Diagnostic {
                message: "internal error while checking this file".to_owned(),
                source: Some("emtm".to_owned()),
                ..lsp_types::Diagnostic::default()
            };
            check::Report {
                diagnostics: vec![internal],
                reads: Vec::new(),
                hints: Vec::new(),
            }
        });
        let mut state = lock(shared);
        let current = state.generations.get(&job.uri).copied().unwrap_or_default();
        let queued_again = state.queue.iter().any(|queued| queued.uri == job.uri);
        if current != job.generation {
            continue;
        }
        state.reads.insert(job.uri.clone(), report.reads);
        let previous = state
            .hints
            .insert(job.uri.clone(), (version, report.hints.clone()));
        // Hints of an older version are withheld (see `hints`), so the editor is asked again
        // only when the version or the hints changed.
        let same = |a: &[lsp_types::InlayHint], b: &[lsp_types::InlayHint]| {
            serde_json::to_value(a).ok() == serde_json::to_value(b).ok()
        };
        let hints_changed = previous.is_none_or(|(v, h)| v != version || !same(&h, &report.hints));
        if !queued_again {
            // Under the lock: a `didClose` handled meanwhile publishes its empty list after
            // this one, never before.
            outbox.publish(job.uri, report.diagnostics, Some(version));
            if state.refresh_hints && hints_changed {
                outbox.refresh_inlay_hints();
            }
        }
    }
}

/// A check shown in the editor as work in progress: a token the server creates
/// (`window/workDoneProgress/create`, whose answer the request loop ignores), a `begin` naming
/// the document, and an `end` when its check is done.
struct Progress {
    token: String,
}

impl Progress {
    fn begin(outbox: &Outbox, uri: &Uri) -> Progress {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let token = format!("emtm/check/{n}");
        outbox.request(
            "window/workDoneProgress/create",
            Some(serde_json::json!({ "token": token })),
        );
        let name = check::source_name(uri);
        let name = name.rsplit('/').next().unwrap_or(&name).to_owned();
        outbox.send(super::protocol::notification(
            "$/progress",
            serde_json::json!({
                "token": token,
                "value": { "kind": "begin", "title": "emtm", "message": format!("checking {name}") },
            }),
        ));
        Progress { token }
    }

    fn end(self, outbox: &Outbox) {
        outbox.send(super::protocol::notification(
            "$/progress",
            serde_json::json!({ "token": self.token, "value": { "kind": "end" } }),
        ));
    }
}
