//! The preview server: one thread accepts connections on a loopback address (or the one
//! `--host` names), one thread per connection answers it, and the caller's thread rebuilds
//! the script on every change and publishes the result.
//!
//! Routes (anything else is 404; only `GET` and `HEAD`):
//! - the embedded page and vendored three.js ([`super::assets::ASSETS`]);
//! - `/model.glb`: the last good model, the bytes `run -o x.glb` writes (503 before any);
//! - `/api/state`: `{"version", "ok", "file", "build_ms", "diagnostics", "export_error",
//!   "model_version", "scene"}` (see [`super::scene`], [`super::diag_json`]);
//! - `/events`: server-sent events, one `data: VERSION` per rebuild.
//!
//! Every request's `Host` header must name an address the server listens on (`127.0.0.1:P`
//! or `localhost:P`, or `--host`'s `H:P`): a page on another site that rebinds its DNS name to
//! 127.0.0.1 sends its own name and is refused with 403.

use std::io::{self, Write};
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

use serde_json::{Value, json};

use super::assets::asset;
use super::build::{Build, build};
use super::diag_json::diagnostics_json;
use super::http::{COMMON_HEADERS, Deadline, Request, read_request, timed_out, write_response};
use super::scene::scene_json;
use super::watch::Watcher;
use crate::export::ExportOptions;

/// Connections served at once; more are answered 503 and closed.
pub const MAX_CONNECTIONS: usize = 64;
/// How long a client may take to send its whole request head (one deadline, not per read).
const READ_TIMEOUT: Duration = Duration::from_secs(5);
/// How often an idle event stream gets a comment line (so a dead client is noticed).
const KEEPALIVE: Duration = Duration::from_secs(15);

/// What `kinema preview` was asked for.
#[derive(Debug, Clone)]
pub struct PreviewOptions {
    /// The `.kin` script.
    pub script: PathBuf,
    /// The address to listen on; `None`: 127.0.0.1.
    pub host: Option<IpAddr>,
    /// The port; 0 picks a free one.
    pub port: u16,
    /// Sampling rate override, frames per second.
    pub fps: Option<f64>,
    /// Folders the script may read besides its own (`--allow-path`).
    pub allowed: Vec<PathBuf>,
}

/// The published state of the last rebuild.
#[derive(Debug, Default)]
struct State {
    version: u64,
    ok: bool,
    build_ms: f64,
    diagnostics: Value,
    export_error: Option<String>,
    model_version: u64,
    glb: Option<Arc<Vec<u8>>>,
    scene: Value,
}

#[derive(Debug)]
struct Shared {
    file: String,
    state: Mutex<State>,
    changed: Condvar,
    allowed_hosts: Vec<String>,
    connections: AtomicUsize,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// A bound preview server (see the module docs).
#[derive(Debug)]
pub struct Preview {
    listener: TcpListener,
    shared: Arc<Shared>,
    options: PreviewOptions,
}

/// The `Host` values that name `addr`.
fn host_names(addr: SocketAddr) -> Vec<String> {
    let port = addr.port();
    let mut names = vec![match addr.ip() {
        IpAddr::V4(ip) => format!("{ip}:{port}"),
        IpAddr::V6(ip) => format!("[{ip}]:{port}"),
    }];
    if addr.ip().is_loopback() {
        names.push(format!("localhost:{port}"));
    }
    names
}

impl Preview {
    /// Listens on the address `options` names.
    ///
    /// # Errors
    /// `InvalidInput` for an unspecified address (`0.0.0.0`, `::`: name one interface, so
    /// the `Host` check knows the address), and the bind's I/O errors.
    pub fn bind(options: PreviewOptions) -> io::Result<Self> {
        let ip = options.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
        if ip.is_unspecified() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "--host needs the address of one interface, not `0.0.0.0` or `::`",
            ));
        }
        let listener = TcpListener::bind(SocketAddr::new(ip, options.port))?;
        let addr = listener.local_addr()?;
        let file = options
            .script
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let shared = Arc::new(Shared {
            file,
            state: Mutex::new(State::default()),
            changed: Condvar::new(),
            allowed_hosts: host_names(addr),
            connections: AtomicUsize::new(0),
        });
        Ok(Self {
            listener,
            shared,
            options,
        })
    }

    /// The page's address, `http://H:P/`.
    ///
    /// # Errors
    /// The socket's address cannot be read.
    pub fn url(&self) -> io::Result<String> {
        Ok(format!(
            "http://{}/",
            host_names(self.listener.local_addr()?)[0]
        ))
    }

    /// Publishes a rebuild: its diagnostics always, its model when it has one (a broken
    /// script keeps the last good model), and wakes the event streams.
    pub fn publish(&self, b: &Build) {
        let mut s = self.shared.lock();
        s.version += 1;
        s.ok = b.is_ok();
        s.build_ms = b.elapsed.as_secs_f64() * 1e3;
        s.diagnostics = diagnostics_json(&b.diagnostics);
        s.export_error.clone_from(&b.export_error);
        if let (Some(glb), Some(model)) = (&b.glb, &b.model) {
            s.glb = Some(Arc::new(glb.clone()));
            s.scene = scene_json(model);
            s.model_version = s.version;
        }
        drop(s);
        self.shared.changed.notify_all();
    }

    /// Starts the accepting thread; connections are served until the process ends.
    ///
    /// # Errors
    /// The listener cannot be shared with the thread.
    pub fn serve_in_background(&self) -> io::Result<()> {
        let listener = self.listener.try_clone()?;
        let shared = Arc::clone(&self.shared);
        std::thread::spawn(move || accept_loop(&listener, &shared));
        Ok(())
    }

    /// Builds the script, serves it, and rebuilds on every change of its files; `report`
    /// sees each build. Returns only when the watcher stops.
    ///
    /// # Errors
    /// The server or the file watcher could not be started.
    pub fn run(&self, report: &mut dyn FnMut(&Build)) -> io::Result<()> {
        let options = ExportOptions::default();
        let mut watcher = Watcher::new(&[]).map_err(io::Error::other)?;
        let mut rebuild = |watcher: &mut Watcher| -> io::Result<()> {
            let b = build(
                &self.options.script,
                self.options.fps,
                &options,
                &self.options.allowed,
            );
            // Watch the new set before publishing, so an edit made on seeing it counts.
            watcher.watch(&b.deps).map_err(io::Error::other)?;
            self.publish(&b);
            report(&b);
            Ok(())
        };
        rebuild(&mut watcher)?;
        self.serve_in_background()?;
        while watcher.wait() {
            rebuild(&mut watcher)?;
        }
        Ok(())
    }
}

fn accept_loop(listener: &TcpListener, shared: &Arc<Shared>) {
    for stream in listener.incoming() {
        let Ok(mut stream) = stream else { continue };
        if shared.connections.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
            shared.connections.fetch_sub(1, Ordering::SeqCst);
            let _ = write_response(
                &mut stream,
                503,
                "text/plain",
                b"too many connections\n",
                false,
            );
            continue;
        }
        let shared = Arc::clone(shared);
        std::thread::spawn(move || {
            let _ = handle(&mut stream, &shared);
            shared.connections.fetch_sub(1, Ordering::SeqCst);
        });
    }
}

fn text(stream: &mut TcpStream, status: u16, body: &str, head_only: bool) -> io::Result<()> {
    write_response(
        stream,
        status,
        "text/plain; charset=utf-8",
        body.as_bytes(),
        head_only,
    )
}

fn handle(stream: &mut TcpStream, shared: &Shared) -> io::Result<()> {
    stream.set_write_timeout(Some(READ_TIMEOUT))?;
    let req = match read_request(Deadline::new(stream, READ_TIMEOUT)) {
        Ok(req) => req,
        Err(e) if timed_out(&e) => {
            return text(
                stream,
                408,
                "the request head did not arrive in time\n",
                false,
            );
        }
        Err(_) => return text(stream, 400, "bad request\n", false),
    };
    stream.set_read_timeout(Some(READ_TIMEOUT))?;
    respond(stream, shared, &req)
}

fn respond(stream: &mut TcpStream, shared: &Shared, req: &Request) -> io::Result<()> {
    let host_ok = req
        .host
        .as_ref()
        .is_some_and(|h| shared.allowed_hosts.iter().any(|a| a == h));
    if !host_ok {
        return text(stream, 403, "forbidden: unknown Host\n", false);
    }
    let head_only = match req.method.as_str() {
        "GET" => false,
        "HEAD" => true,
        _ => return text(stream, 405, "only GET and HEAD\n", false),
    };
    if let Some(a) = asset(&req.path) {
        return write_response(stream, 200, a.content_type, a.bytes, head_only);
    }
    match req.path.as_str() {
        "/model.glb" => {
            let glb = shared.lock().glb.clone();
            match glb {
                Some(bytes) => write_response(stream, 200, "model/gltf-binary", &bytes, head_only),
                None => text(
                    stream,
                    503,
                    "no model yet: the script has errors\n",
                    head_only,
                ),
            }
        }
        "/api/state" => {
            let body = {
                let s = shared.lock();
                json!({
                    "version": s.version, "ok": s.ok, "file": shared.file,
                    "build_ms": s.build_ms, "diagnostics": s.diagnostics,
                    "export_error": s.export_error, "model_version": s.model_version,
                    "scene": s.scene,
                })
                .to_string()
            };
            write_response(stream, 200, "application/json", body.as_bytes(), head_only)
        }
        "/events" if !head_only => events(stream, shared),
        _ => text(stream, 404, "not found\n", head_only),
    }
}

/// Streams `data: VERSION` now and after every rebuild, until the client goes away.
fn events(stream: &mut TcpStream, shared: &Shared) -> io::Result<()> {
    write!(
        stream,
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n{COMMON_HEADERS}Connection: keep-alive\r\n\r\n"
    )?;
    let mut seen = u64::MAX;
    loop {
        let version = {
            let s = shared.lock();
            let (s, _) = shared
                .changed
                .wait_timeout_while(s, KEEPALIVE, |s| s.version == seen)
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            s.version
        };
        if version == seen {
            stream.write_all(b": keepalive\n\n")?;
        } else {
            write!(stream, "data: {version}\n\n")?;
            seen = version;
        }
        stream.flush()?;
    }
}
