//! The language server on a 1,000-line script, in process over `lsp-server`'s memory
//! connection: the time from a `didChange` (one number edited) to its
//! `publishDiagnostics` (sync, check of the whole file, index, conversion), and the time
//! of a completion request inside a pose (the joints of its skeleton).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;

use criterion::{Criterion, criterion_group, criterion_main};
use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{Value, json};

/// A script of `lines` lines: the humanoid-sized arm of scripts/arm.kin, then poses of
/// four lines each, a solve and an animation now and then.
fn script(lines: usize) -> String {
    let mut s = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/arm.kin"),
    )
    .unwrap();
    let mut i = 0;
    while s.lines().count() + 4 <= lines {
        let _ = write!(
            s,
            "pose p{i} on arm from rest {{\n  elbow = -{}deg\n  shoulder = rot(x, {}deg)\n}}\n",
            i % 150,
            i % 90
        );
        i += 1;
    }
    while s.lines().count() < lines {
        s.push_str("// padding\n");
    }
    s
}

struct Client {
    conn: Connection,
    next: i32,
}

impl Client {
    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = RequestId::from(self.next);
        let req = Request::new(id.clone(), method.to_owned(), params);
        self.conn.sender.send(Message::Request(req)).unwrap();
        loop {
            if let Message::Response(r) = self.conn.receiver.recv().unwrap()
                && r.id == id
            {
                return r.response_result.unwrap_or(Value::Null);
            }
        }
    }

    fn notify(&self, method: &str, params: Value) {
        let n = Notification::new(method.to_owned(), params);
        self.conn.sender.send(Message::Notification(n)).unwrap();
    }

    /// Waits for the diagnostics of document version `version`.
    fn diagnostics(&self, version: i32) -> Value {
        loop {
            if let Message::Notification(n) = self.conn.receiver.recv().unwrap()
                && n.method == "textDocument/publishDiagnostics"
                && n.params["version"] == version
            {
                return n.params;
            }
        }
    }
}

fn server() -> (Client, std::thread::JoinHandle<()>) {
    let (server, client) = Connection::memory();
    let handle = std::thread::spawn(move || {
        kinema::lsp::run(&server).unwrap();
    });
    let mut c = Client {
        conn: client,
        next: 0,
    };
    c.request("initialize", json!({ "capabilities": {} }));
    c.notify("initialized", json!({}));
    (c, handle)
}

fn bench(crit: &mut Criterion) {
    let text = script(1000);
    assert_eq!(text.lines().count(), 1000);
    let path = std::env::temp_dir().join("kinema-lsp-bench.kin");
    let uri = format!("file://{}", path.display());
    let (mut c, handle) = server();
    c.notify(
        "textDocument/didOpen",
        json!({ "textDocument": { "uri": uri, "languageId": "kinema", "version": 1, "text": text } }),
    );
    let first = c.diagnostics(1);
    assert_eq!(first["diagnostics"], json!([]), "the bench script is clean");
    // The last pose's elbow angle, edited back and forth (`-1` <-> `-2`).
    let last = text.rfind("elbow = -").unwrap();
    let line = text[..last].matches('\n').count();
    let col = last - text[..last].rfind('\n').map_or(0, |i| i + 1) + "elbow = -".len();
    let mut version = 1;
    crit.bench_function("lsp diagnostics after a change, 1,000-line script", |b| {
        b.iter(|| {
            version += 1;
            let digit = if version % 2 == 0 { "7" } else { "8" };
            c.notify(
                "textDocument/didChange",
                json!({ "textDocument": { "uri": uri, "version": version },
                        "contentChanges": [ { "range": {
                            "start": { "line": line, "character": col },
                            "end": { "line": line, "character": col + 1 } }, "text": digit } ] }),
            );
            std::hint::black_box(c.diagnostics(version))
        });
    });
    // Inside the last pose, at the start of a new line: the joints of `arm`.
    let pos =
        json!({ "textDocument": { "uri": uri }, "position": { "line": line + 1, "character": 2 } });
    let items = c.request("textDocument/completion", pos.clone());
    assert!(
        items
            .as_array()
            .is_some_and(|v| v.iter().any(|i| i["label"] == "elbow")),
        "{items}"
    );
    crit.bench_function("lsp completion in a pose, 1,000-line script", |b| {
        b.iter(|| std::hint::black_box(c.request("textDocument/completion", pos.clone())));
    });
    c.request("shutdown", Value::Null);
    c.notify("exit", Value::Null);
    handle.join().unwrap();
}

criterion_group!(benches, bench);
criterion_main!(benches);
