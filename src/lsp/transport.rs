//! The server's stdio transport: LSP base-protocol framing (`Content-Length` headers, then
//! the JSON body) with bounds. `lsp-server`'s own reader sized its buffer from the header
//! before reading a byte: `Content-Length: 99999999999` and nothing else took 21 GB and
//! never ended, and a header line was read however long it ran.
//!
//! Here a header line is at most [`MAX_HEADER_LINE`] bytes, a body at most
//! [`MAX_BODY_BYTES`], and the body grows only as its bytes arrive. A body that is not a
//! JSON-RPC message (malformed JSON, a lone UTF-16 surrogate escape) is reported on stderr
//! and answered as JSON-RPC 2.0 asks (section 5.1: `-32700` for a body that is not JSON,
//! `-32600` for JSON that is not a message, the request's `id` when it has one, else
//! `null`), so the client knows, and the session goes on; broken framing ends it with the
//! reason.

use std::io::{self, BufRead, Read, Write};
use std::thread;

use lsp_server::{Connection, Message};

/// Longest header line read (bytes, with its `\r\n`).
pub const MAX_HEADER_LINE: u64 = 8 << 10;

/// Largest message body read: room for the largest script Kinema reads
/// ([`crate::files::MAX_SOURCE_BYTES`]) with JSON's escaping.
pub const MAX_BODY_BYTES: u64 = 4 * crate::files::MAX_SOURCE_BYTES;

/// The threads that move messages between stdio and the server's [`Connection`].
pub struct Transport {
    reader: thread::JoinHandle<io::Result<()>>,
    writer: thread::JoinHandle<io::Result<()>>,
}

impl Transport {
    /// Waits for both threads: the reader's error first (it says why input stopped).
    ///
    /// # Errors
    /// The reader's or writer's I/O or framing error.
    pub fn join(self) -> io::Result<()> {
        let reader = self
            .reader
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("reader panicked")));
        let writer = self
            .writer
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("writer panicked")));
        reader.and(writer)
    }
}

/// A connection over stdin and stdout with the bounded framing.
#[must_use]
pub fn stdio() -> (Connection, Transport) {
    let (server, client) = Connection::memory();
    let Connection { sender, receiver } = client;
    // stdout is locked per message: the reader writes its error replies between them.
    let writer = thread::spawn(move || {
        for msg in receiver {
            let mut out = io::stdout().lock();
            msg.write(&mut out)?;
            out.flush()?;
        }
        Ok(())
    });
    let reader = thread::spawn(move || {
        let mut input = io::stdin().lock();
        while let Some(body) = read_body(&mut input)? {
            let msg = match serde_json::from_slice::<Message>(&body) {
                Ok(msg) => msg,
                Err(e) => {
                    eprintln!("kinema lsp: skipped a message that is not JSON-RPC: {e}");
                    let mut out = io::stdout().lock();
                    out.write_all(&framed(&error_reply(&body, &e)))?;
                    out.flush()?;
                    continue;
                }
            };
            let exit = matches!(&msg, Message::Notification(n) if n.method == "exit");
            if sender.send(msg).is_err() || exit {
                break;
            }
        }
        Ok(())
    });
    (server, Transport { reader, writer })
}

/// The JSON-RPC error response to a body that is not a message: `-32700` (parse error)
/// when it is not JSON, else `-32600` (invalid request) with the body's `id` when that is a
/// number or a string, `null` otherwise (JSON-RPC 2.0, sections 5 and 5.1).
fn error_reply(body: &[u8], e: &serde_json::Error) -> serde_json::Value {
    let (code, what, id) = match serde_json::from_slice::<serde_json::Value>(body) {
        Err(_) => (-32700, "Parse error", serde_json::Value::Null),
        Ok(v) => {
            let id = match v.get("id") {
                Some(id @ (serde_json::Value::Number(_) | serde_json::Value::String(_))) => {
                    id.clone()
                }
                _ => serde_json::Value::Null,
            };
            (-32600, "Invalid Request", id)
        }
    };
    serde_json::json!({
        "jsonrpc": "2.0",
        "id": id,
        "error": {"code": code, "message": format!("{what}: {e}")},
    })
}

/// `value` as one base-protocol message: its `Content-Length` header, then the JSON.
fn framed(value: &serde_json::Value) -> Vec<u8> {
    let body = value.to_string();
    let mut out = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    out.extend_from_slice(body.as_bytes());
    out
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message)
}

/// One message's body, or `None` at the end of input before a header.
///
/// # Errors
/// A header line over [`MAX_HEADER_LINE`] or without `\r\n`, no or a bad
/// `Content-Length`, a body over [`MAX_BODY_BYTES`], input ending inside a message.
pub fn read_body(input: &mut impl BufRead) -> io::Result<Option<Vec<u8>>> {
    let mut size = None;
    let mut first = true;
    loop {
        let mut line = Vec::new();
        let n = input
            .by_ref()
            .take(MAX_HEADER_LINE)
            .read_until(b'\n', &mut line)?;
        if n == 0 && first {
            return Ok(None);
        }
        first = false;
        let Some(line) = line.strip_suffix(b"\r\n") else {
            return Err(invalid(if n as u64 >= MAX_HEADER_LINE {
                format!("a header line longer than {MAX_HEADER_LINE} bytes")
            } else {
                format!(
                    "a header line without \\r\\n: {:?}",
                    String::from_utf8_lossy(&line)
                )
            }));
        };
        if line.is_empty() {
            break;
        }
        let text = String::from_utf8_lossy(line);
        let (name, value) = text
            .split_once(':')
            .ok_or_else(|| invalid(format!("a header without `:`: {text:?}")))?;
        if name.trim().eq_ignore_ascii_case("Content-Length") {
            let v = value.trim();
            let n = v
                .parse::<u64>()
                .map_err(|_| invalid(format!("a Content-Length that is not a number: {v:?}")))?;
            if n > MAX_BODY_BYTES {
                return Err(invalid(format!(
                    "a message of {n} bytes, more than the {} MiB read",
                    MAX_BODY_BYTES >> 20
                )));
            }
            size = Some(n);
        }
    }
    let size = size.ok_or_else(|| invalid("a message without Content-Length".to_owned()))?;
    let mut body = Vec::new();
    input.by_ref().take(size).read_to_end(&mut body)?;
    if (body.len() as u64) < size {
        return Err(invalid(format!(
            "the input ends {} bytes into a message of {size}",
            body.len()
        )));
    }
    Ok(Some(body))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_that_is_not_a_message_gets_the_json_rpc_error_for_it() {
        let reply = |body: &str| {
            let e = serde_json::from_str::<Message>(body).unwrap_err();
            error_reply(body.as_bytes(), &e)
        };
        let parse = reply("{{");
        assert_eq!(parse["error"]["code"], -32700);
        assert!(parse["id"].is_null());
        assert_eq!(parse["jsonrpc"], "2.0");
        assert_eq!(reply("[1]")["error"]["code"], -32600);
        let with_id = reply(r#"{"id":3,"method":[]}"#);
        assert_eq!(
            (with_id["error"]["code"].clone(), with_id["id"].clone()),
            (serde_json::json!(-32600), serde_json::json!(3))
        );
        assert!(reply(r#"{"id":{},"method":[]}"#)["id"].is_null());
        let framed = framed(&parse);
        let text = String::from_utf8(framed).unwrap();
        let (head, body) = text.split_once("\r\n\r\n").unwrap();
        assert_eq!(head, format!("Content-Length: {}", body.len()));
    }

    fn read(bytes: &[u8]) -> io::Result<Option<Vec<u8>>> {
        read_body(&mut io::Cursor::new(bytes))
    }

    #[test]
    fn a_message_is_read_by_its_length() {
        let got = read(b"Content-Length: 2\r\nContent-Type: x\r\n\r\n{}tail").unwrap();
        assert_eq!(got.as_deref(), Some(&b"{}"[..]));
        assert!(read(b"").unwrap().is_none());
    }

    #[test]
    fn lengths_and_header_lines_past_the_bounds_are_errors_before_any_allocation() {
        let e = read(b"Content-Length: 99999999999\r\n\r\n{}").unwrap_err();
        assert!(e.to_string().contains("more than the 128 MiB"), "{e}");
        let long = vec![b'x'; 20_000];
        let e = read(&long).unwrap_err();
        assert!(e.to_string().contains("longer than 8192"), "{e}");
        let e = read(b"Content-Length: 10\r\n\r\n{}").unwrap_err();
        assert!(
            e.to_string().contains("ends 2 bytes into a message of 10"),
            "{e}"
        );
        assert!(read(b"garbage\r\n\r\n").is_err());
        assert!(read(b"\r\n").is_err());
    }
}
