//! Just enough HTTP/1.1 for a local page: read one request's head (method, path, `Host`),
//! write one response and close. Bodies are never read (the server only answers `GET` and
//! `HEAD`); the head is capped at [`MAX_HEAD`] bytes and must arrive whole before one
//! deadline ([`Deadline`]).

use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// The largest request head accepted, bytes.
pub const MAX_HEAD: u64 = 16 * 1024;

/// A request's method, target path (query removed) and `Host` header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    /// `GET`, `HEAD`, ...
    pub method: String,
    /// The path without the query, e.g. `/model.glb`.
    pub path: String,
    /// The `Host` header, when there was one (lower-cased).
    pub host: Option<String>,
}

/// A socket read against one deadline for the whole request head. A socket's read timeout
/// bounds each read alone, so a client that sent a byte every few seconds (slowloris) kept
/// its connection, one of the server's few, for as long as it liked; here each read may
/// wait only for what is left of the time the head was given.
pub struct Deadline<'a> {
    stream: &'a TcpStream,
    until: Instant,
}

impl<'a> Deadline<'a> {
    /// Reads from `stream` until `within` from now.
    #[must_use]
    pub fn new(stream: &'a TcpStream, within: Duration) -> Self {
        Self {
            stream,
            until: Instant::now() + within,
        }
    }
}

impl Read for Deadline<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let left = self.until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the request head did not arrive in time",
            ));
        }
        self.stream.set_read_timeout(Some(left))?;
        let mut stream = self.stream;
        stream.read(buf)
    }
}

/// Whether `e` is a read that ran out of time (a socket timeout is `WouldBlock` on Unix,
/// `TimedOut` on Windows and from [`Deadline`]).
#[must_use]
pub fn timed_out(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock
    )
}

/// Reads one request head from `stream`.
///
/// # Errors
/// `InvalidData` for a malformed or oversized head, and the stream's I/O errors.
pub fn read_request(stream: impl Read) -> io::Result<Request> {
    let bad = |why: &str| io::Error::new(io::ErrorKind::InvalidData, why.to_string());
    let mut reader = BufReader::new(stream.take(MAX_HEAD));
    let mut line = String::new();
    reader.read_line(&mut line)?;
    let mut parts = line.split_ascii_whitespace();
    let (Some(method), Some(target), Some(version)) = (parts.next(), parts.next(), parts.next())
    else {
        return Err(bad("malformed request line"));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(bad("not HTTP/1.x"));
    }
    let path = target.split(['?', '#']).next().unwrap_or("").to_string();
    let method = method.to_string();
    let mut host = None;
    loop {
        line.clear();
        if reader.read_line(&mut line)? == 0 {
            return Err(bad("request head ended early or is too long"));
        }
        let header = line.trim_end_matches(['\r', '\n']);
        if header.is_empty() {
            break;
        }
        if let Some((name, value)) = header.split_once(':')
            && name.trim().eq_ignore_ascii_case("host")
        {
            if host.is_some() {
                return Err(bad("two Host headers"));
            }
            host = Some(value.trim().to_ascii_lowercase());
        }
    }
    Ok(Request { method, path, host })
}

/// The reason phrase of the status codes this server sends.
#[must_use]
pub fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        503 => "Service Unavailable",
        _ => "Error",
    }
}

/// Headers every response carries: no caching (the model changes under the same URL), no
/// MIME sniffing, no framing by other sites, and a policy that lets the page load only from
/// this server (the inline import map needs `'unsafe-inline'` for scripts).
pub const COMMON_HEADERS: &str = "Cache-Control: no-store\r\n\
X-Content-Type-Options: nosniff\r\n\
X-Frame-Options: DENY\r\n\
Referrer-Policy: no-referrer\r\n\
Content-Security-Policy: default-src 'self'; script-src 'self' 'unsafe-inline'; \
connect-src 'self'; img-src 'self' data: blob:; style-src 'self'; frame-ancestors 'none'\r\n";

/// Writes a whole response (`head_only` for `HEAD`: the headers without the body) and
/// flushes it.
///
/// # Errors
/// The stream's I/O errors.
pub fn write_response(
    mut out: impl Write,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) -> io::Result<()> {
    write!(
        out,
        "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n{COMMON_HEADERS}Connection: close\r\n\r\n",
        reason(status),
        body.len()
    )?;
    if !head_only {
        out.write_all(body)?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_head_dripped_byte_by_byte_times_out_at_the_deadline() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let client = std::thread::spawn(move || {
            let mut c = TcpStream::connect(addr).unwrap();
            // Each byte well within a per-read timeout, the head never finished.
            for b in b"GET / HTTP/1.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaa".iter() {
                if c.write_all(&[*b]).is_err() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        });
        let (server, _) = listener.accept().unwrap();
        let start = Instant::now();
        let err = read_request(Deadline::new(&server, Duration::from_millis(200))).unwrap_err();
        let took = start.elapsed();
        assert!(timed_out(&err), "{err}");
        assert!(took >= Duration::from_millis(200), "{took:?}");
        assert!(took < Duration::from_millis(900), "{took:?}");
        drop(server);
        client.join().unwrap();
    }

    #[test]
    fn reads_method_path_and_host() {
        let r = read_request(
            &b"GET /model.glb?v=3 HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nAccept: */*\r\n\r\n"[..],
        )
        .unwrap();
        assert_eq!(r.method, "GET");
        assert_eq!(r.path, "/model.glb");
        assert_eq!(r.host.as_deref(), Some("127.0.0.1:8080"));
    }

    #[test]
    fn refuses_malformed_heads() {
        assert!(read_request(&b"GET\r\n\r\n"[..]).is_err());
        assert!(read_request(&b"GET / SPDY/3\r\n\r\n"[..]).is_err());
        assert!(read_request(&b"GET / HTTP/1.1\r\nHost: a\r\n"[..]).is_err());
        assert!(read_request(&b"GET / HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n"[..]).is_err());
        let long = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(20_000));
        assert!(read_request(long.as_bytes()).is_err());
    }
}
