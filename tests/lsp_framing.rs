//! The server's framing on hostile bytes: a `Content-Length` past the bound ends the
//! session at once with the reason (it once allocated the length: 21 GB for
//! `Content-Length: 99999999999`, never ending), and a body that is not JSON-RPC is
//! answered with a JSON-RPC error and skipped while the session goes on.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write as _;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn framed(body: &str) -> Vec<u8> {
    format!("Content-Length: {}\r\n\r\n{body}", body.len()).into_bytes()
}

/// `kinema lsp` under a 2.5 GB address-space limit, fed `input`, stdin then closed.
fn lsp(input: &[u8]) -> Output {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2500000 && exec \"$0\" lsp")
        .arg(env!("CARGO_BIN_EXE_kinema"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn a_length_past_the_bound_ends_the_session_with_the_reason() {
    let start = Instant::now();
    let o = lsp(b"Content-Length: 99999999999\r\n\r\n{}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("99999999999 bytes, more than the 128 MiB"),
        "{err}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn a_body_that_is_not_json_rpc_is_answered_and_skipped_and_the_session_goes_on() {
    let mut input = framed("{{{{");
    input.extend(framed(
        r#"{"jsonrpc":"2.0","method":"x","params":{"s":"\ud800"}}"#,
    ));
    input.extend(framed("[1, 2]"));
    input.extend(framed(r#"{"id":"q","method":5,"error":2}"#));
    input.extend(framed(
        r#"{"jsonrpc":"2.0","id":1,"method":"initialize","params":{"capabilities":{}}}"#,
    ));
    input.extend(framed(
        r#"{"jsonrpc":"2.0","method":"initialized","params":{}}"#,
    ));
    input.extend(framed(r#"{"jsonrpc":"2.0","id":2,"method":"shutdown"}"#));
    input.extend(framed(r#"{"jsonrpc":"2.0","method":"exit"}"#));
    let o = lsp(&input);
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert_eq!(
        err.matches("skipped a message that is not JSON-RPC")
            .count(),
        4,
        "{err}"
    );
    // Each is answered (JSON-RPC 2.0, 5.1): not JSON (the first two), JSON but no message.
    let replies: Vec<serde_json::Value> = out
        .split("Content-Length: ")
        .filter_map(|m| m.split_once("\r\n\r\n"))
        .map(|(_, body)| serde_json::from_str(body).unwrap())
        .collect();
    let errors: Vec<(i64, &serde_json::Value)> = replies
        .iter()
        .filter_map(|r| Some((r["error"]["code"].as_i64()?, &r["id"])))
        .collect();
    let null = serde_json::Value::Null;
    let q = serde_json::json!("q");
    assert_eq!(
        errors,
        [
            (-32700, &null),
            (-32700, &null),
            (-32600, &null),
            (-32600, &q)
        ],
        "{out}"
    );
    assert!(out.contains("\"capabilities\""), "{out}");
    assert!(out.contains("\"id\":2"), "{out}");
}
