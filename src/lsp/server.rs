//! The protocol thread: the handshake (capabilities, the position encoding), then every
//! message from the client. Edits are applied here, at once and in order; checking and
//! answering requests is the worker's ([`crate::lsp::worker`]).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::Notification as _;
use lsp_types::{
    CancelParams, DidChangeTextDocumentParams, DidCloseTextDocumentParams,
    DidOpenTextDocumentParams, DidSaveTextDocumentParams, InitializeParams, NumberOrString,
    PositionEncodingKind,
};

use crate::lsp::documents::{Document, Documents};
use crate::lsp::position::Encoding;
use crate::lsp::worker::{Job, Ticket, Worker};

/// Runs the server on `conn` until the client says `exit` or goes away.
///
/// # Errors
/// A protocol error (a broken handshake, a closed connection mid-message).
pub fn run(conn: &Connection) -> Result<(), String> {
    let (id, params) = conn.initialize_start().map_err(|e| e.to_string())?;
    let params: InitializeParams = serde_json::from_value(params).map_err(|e| e.to_string())?;
    let enc = negotiate(&params);
    let result = serde_json::json!({
        "capabilities": crate::lsp::capabilities::server(enc),
        "serverInfo": { "name": "kinema", "version": env!("CARGO_PKG_VERSION") },
    });
    conn.initialize_finish(id, result)
        .map_err(|e| e.to_string())?;

    let docs = Arc::new(Mutex::new(Documents::default()));
    let (jobs, queue) = crossbeam_channel::unbounded::<Job>();
    let worker = Worker::new(docs.clone(), enc, conn.sender.clone());
    let handle = std::thread::Builder::new()
        .name("kinema-lsp-worker".into())
        .stack_size(crate::lang::syntax::limits::STACK_BYTES)
        .spawn(move || worker.run(&queue))
        .map_err(|e| format!("cannot start the worker thread: {e}"))?;
    let mut server = Server {
        conn,
        docs,
        enc,
        jobs,
        tickets: HashMap::new(),
    };
    let outcome = server.main_loop();
    drop(server);
    let _ = handle.join();
    outcome
}

/// `utf-8` when the client offers it (no conversion), else UTF-16, the default.
fn negotiate(params: &InitializeParams) -> Encoding {
    let offered = params
        .capabilities
        .general
        .as_ref()
        .and_then(|g| g.position_encodings.as_ref());
    if offered.is_some_and(|v| v.contains(&PositionEncodingKind::UTF8)) {
        Encoding::Utf8
    } else {
        Encoding::Utf16
    }
}

struct Server<'c> {
    conn: &'c Connection,
    docs: Arc<Mutex<Documents>>,
    enc: Encoding,
    jobs: crossbeam_channel::Sender<Job>,
    /// Requests sent to the worker, by id, until answered or cancelled.
    tickets: HashMap<RequestId, Ticket>,
}

impl Server<'_> {
    fn main_loop(&mut self) -> Result<(), String> {
        for msg in &self.conn.receiver {
            match msg {
                Message::Request(req) => {
                    if self.conn.handle_shutdown(&req).map_err(|e| e.to_string())? {
                        return Ok(());
                    }
                    self.request(req);
                }
                Message::Notification(n) => {
                    if n.method == lsp_types::notification::Exit::METHOD {
                        return Ok(());
                    }
                    self.notification(n);
                }
                Message::Response(_) => {}
            }
        }
        Ok(())
    }

    fn request(&mut self, req: Request) {
        // Forget tickets the worker has long answered: at most a few hundred are kept.
        if self.tickets.len() > 256 {
            self.tickets.clear();
        }
        let ticket = Ticket::default();
        self.tickets.insert(req.id.clone(), ticket.clone());
        let job = Job::Request {
            id: req.id,
            method: req.method,
            params: req.params,
            ticket,
        };
        let _ = self.jobs.send(job);
    }

    fn notification(&mut self, n: Notification) {
        use lsp_types::notification::{
            Cancel, DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument,
            DidSaveTextDocument,
        };
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    let uri = d.uri.clone();
                    self.with_docs(|docs| docs.open(Document::new(d.uri, d.version, d.text)));
                    let _ = self.jobs.send(Job::Changed(uri));
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(n.params) {
                    let uri = p.text_document.uri;
                    let enc = self.enc;
                    let done = self.with_docs(|docs| {
                        let next = docs.get(&uri)?.changed(
                            p.text_document.version,
                            p.content_changes,
                            enc,
                        );
                        docs.open(next);
                        Some(())
                    });
                    if done.is_some() {
                        let _ = self.jobs.send(Job::Changed(uri));
                    }
                }
            }
            DidSaveTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidSaveTextDocumentParams>(n.params) {
                    let _ = self.jobs.send(Job::Changed(p.text_document.uri));
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(n.params) {
                    let uri = p.text_document.uri;
                    let path = crate::lsp::documents::path_of(&uri);
                    self.with_docs(|docs| docs.close(&uri));
                    let _ = self.jobs.send(Job::Closed(uri, path));
                }
            }
            Cancel::METHOD => {
                if let Ok(p) = serde_json::from_value::<CancelParams>(n.params) {
                    self.cancel(p.id);
                }
            }
            _ => {}
        }
    }

    /// Answers `RequestCancelled` for a request the worker has not started.
    fn cancel(&mut self, id: NumberOrString) {
        let id: RequestId = match id {
            NumberOrString::Number(n) => n.into(),
            NumberOrString::String(s) => s.into(),
        };
        if let Some(t) = self.tickets.remove(&id)
            && t.cancel()
        {
            let resp = Response::new_err(
                id,
                ErrorCode::RequestCanceled as i32,
                "cancelled by the client".to_owned(),
            );
            let _ = self.conn.sender.send(Message::Response(resp));
        }
    }

    fn with_docs<T>(&self, f: impl FnOnce(&mut Documents) -> T) -> T {
        let mut docs = self.docs.lock().unwrap_or_else(PoisonError::into_inner);
        f(&mut docs)
    }
}
