//! The worker: one thread (with the language's big stack) that checks documents and
//! answers requests, in the order the protocol thread queued them, so that a request
//! sent after an edit sees that edit.
//!
//! A request is cancellable until the worker starts it: [`Ticket`] is the one place that
//! decides whether the worker runs it or the protocol thread answers
//! `RequestCancelled`, so each request gets exactly one answer. A panic in a handler is
//! caught, logged on stderr and answered as an `InternalError`; the worker goes on.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use crossbeam_channel::{Receiver, Sender};
use lsp_server::{ErrorCode, Message, Notification, RequestId, Response};
use lsp_types::Url;
use serde_json::Value;

use crate::lsp::analysis::Analysis;
use crate::lsp::documents::{Document, Documents};
use crate::lsp::position::Encoding;

const PENDING: u8 = 0;
const RUNNING: u8 = 1;
const CANCELLED: u8 = 2;

/// Who answers a request: the worker (if it starts it) or a cancellation (if first).
#[derive(Clone, Debug, Default)]
pub struct Ticket(Arc<AtomicU8>);

impl Ticket {
    /// Claims the request for the worker; false when it was cancelled first.
    #[must_use]
    pub fn start(&self) -> bool {
        self.0
            .compare_exchange(PENDING, RUNNING, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }

    /// Claims the request for a cancellation; false when the worker started it.
    #[must_use]
    pub fn cancel(&self) -> bool {
        self.0
            .compare_exchange(PENDING, CANCELLED, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }
}

/// Work for the worker.
pub enum Job {
    /// A request to answer.
    Request {
        /// Its id.
        id: RequestId,
        /// Its method.
        method: String,
        /// Its parameters.
        params: Value,
        /// Its cancellation state.
        ticket: Ticket,
    },
    /// A document was opened, changed or saved: check it and its importers, publish.
    Changed(Url),
    /// A document was closed: clear its diagnostics, check its importers again.
    Closed(Url, PathBuf),
}

/// What a handler answers.
pub type Answer = Result<Value, (ErrorCode, String)>;

/// The worker's state.
pub struct Worker {
    /// The open documents (shared with the protocol thread, which edits them).
    pub docs: Arc<Mutex<Documents>>,
    /// Columns are counted in this.
    pub enc: Encoding,
    /// Where answers and notifications go.
    pub out: Sender<Message>,
    /// Generators' cache, reads' scope.
    pub loader: crate::script::ScriptLoader,
    cache: HashMap<Url, Arc<Analysis>>,
    /// The URIs each document's diagnostics were last published for.
    published: HashMap<Url, Vec<Url>>,
}

impl Worker {
    /// A worker over `docs`.
    #[must_use]
    pub fn new(docs: Arc<Mutex<Documents>>, enc: Encoding, out: Sender<Message>) -> Self {
        Self {
            docs,
            enc,
            out,
            loader: crate::script::ScriptLoader::with_allowed(crate::files::allowed_folders(&[])),
            cache: HashMap::new(),
            published: HashMap::new(),
        }
    }

    /// Runs jobs until the queue closes.
    pub fn run(mut self, jobs: &Receiver<Job>) {
        for job in jobs {
            match job {
                Job::Request {
                    id,
                    method,
                    params,
                    ticket,
                } => {
                    if !ticket.start() {
                        continue; // Answered by the cancellation.
                    }
                    let resp = self.answer(id, &method, params);
                    let _ = self.out.send(Message::Response(resp));
                }
                Job::Changed(uri) => self.guard("diagnostics", |w| w.changed(&uri)),
                Job::Closed(uri, path) => self.guard("close", |w| w.closed(&uri, &path)),
            }
        }
    }

    /// Runs `f`; a panic is logged, and the worker goes on.
    fn guard(&mut self, what: &str, f: impl FnOnce(&mut Self)) {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(self)));
        if let Err(p) = r {
            eprintln!("kinema lsp: {what} panicked: {}", panic_text(&p));
        }
    }

    fn answer(&mut self, id: RequestId, method: &str, params: Value) -> Response {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            crate::lsp::handlers::dispatch(self, method, params)
        }));
        match r {
            Ok(Ok(v)) => Response::new_ok(id, v),
            Ok(Err((code, msg))) => Response::new_err(id, code as i32, msg),
            Err(p) => {
                let text = panic_text(&p);
                eprintln!("kinema lsp: {method} panicked: {text}");
                Response::new_err(
                    id,
                    ErrorCode::InternalError as i32,
                    format!("{method} failed inside the server: {text}"),
                )
            }
        }
    }

    /// The current document at `uri`.
    #[must_use]
    pub fn doc(&self, uri: &Url) -> Option<Arc<Document>> {
        self.docs
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get(uri)
    }

    /// The analysis of the current version of `uri` (made now when the cached one is
    /// older).
    pub fn analysis(&mut self, uri: &Url) -> Option<Arc<Analysis>> {
        let doc = self.doc(uri)?;
        if let Some(a) = self.cache.get(uri)
            && a.doc.version == doc.version
            && Arc::ptr_eq(&a.doc.text, &doc.text)
        {
            return Some(a.clone());
        }
        let open: HashMap<PathBuf, Arc<str>> = {
            let docs = self.docs.lock().unwrap_or_else(PoisonError::into_inner);
            docs.all()
                .map(|d| (d.path.clone(), d.text.clone()))
                .collect()
        };
        let a = Arc::new(Analysis::new(doc, &open, &self.loader));
        self.cache.insert(uri.clone(), a.clone());
        Some(a)
    }

    fn changed(&mut self, uri: &Url) {
        let Some(doc) = self.doc(uri) else { return };
        // Importers read this document: their analyses are stale.
        let importers: Vec<Url> = self
            .cache
            .iter()
            .filter(|(u, a)| *u != uri && a.reads(&doc.path))
            .map(|(u, _)| u.clone())
            .collect();
        for u in &importers {
            self.cache.remove(u);
        }
        self.publish(uri);
        for u in importers {
            self.publish(&u);
        }
    }

    fn closed(&mut self, uri: &Url, path: &std::path::Path) {
        self.cache.remove(uri);
        for u in self.published.remove(uri).unwrap_or_default() {
            self.notify_diagnostics(u, Vec::new(), None);
        }
        let importers: Vec<Url> = self
            .cache
            .iter()
            .filter(|(_, a)| a.reads(path))
            .map(|(u, _)| u.clone())
            .collect();
        for u in importers {
            self.cache.remove(&u);
            self.publish(&u);
        }
    }

    /// Checks `uri` and publishes its diagnostics: the document's, and those of each file
    /// it imports that is not open itself (an open one publishes its own).
    fn publish(&mut self, uri: &Url) {
        let Some(a) = self.analysis(uri) else { return };
        let open: Vec<PathBuf> = {
            let docs = self.docs.lock().unwrap_or_else(PoisonError::into_inner);
            docs.all().map(|d| d.path.clone()).collect()
        };
        let mut sent = Vec::new();
        for (i, (path, diags)) in crate::lsp::diagnostics::by_file(&a, self.enc)
            .into_iter()
            .enumerate()
        {
            let target = if i == 0 {
                Some(uri.clone())
            } else if open.contains(&path) {
                None
            } else {
                crate::lsp::diagnostics::url_of(&path)
            };
            if let Some(t) = target {
                let version = (i == 0).then_some(a.doc.version);
                self.notify_diagnostics(t.clone(), diags, version);
                sent.push(t);
            }
        }
        let before = self.published.insert(uri.clone(), sent.clone());
        for u in before.unwrap_or_default() {
            if !sent.contains(&u) {
                self.notify_diagnostics(u, Vec::new(), None);
            }
        }
    }

    fn notify_diagnostics(
        &self,
        uri: Url,
        diagnostics: Vec<lsp_types::Diagnostic>,
        version: Option<i32>,
    ) {
        let params = lsp_types::PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        let n = Notification::new("textDocument/publishDiagnostics".to_owned(), params);
        let _ = self.out.send(Message::Notification(n));
    }
}

/// The message of a caught panic.
fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_owned())
}
