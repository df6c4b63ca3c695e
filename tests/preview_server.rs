//! The preview server's routes over real TCP: the page, the model, the state, events, and
//! the refusals (foreign or missing `Host`, other methods, unknown paths).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::time::Duration;

use kinema::export::{ExportOptions, glb_bytes};
use kinema::preview::{Preview, PreviewOptions, build};

fn walk() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin")
}

fn server(script: &Path) -> (Preview, u16) {
    let p = Preview::bind(PreviewOptions {
        script: script.to_path_buf(),
        host: None,
        port: 0,
        fps: None,
        allowed: Vec::new(),
    })
    .unwrap();
    let url = p.url().unwrap();
    let port: u16 = url
        .trim_start_matches("http://127.0.0.1:")
        .trim_end_matches('/')
        .parse()
        .unwrap();
    p.serve_in_background().unwrap();
    (p, port)
}

/// Sends `head` and returns (status, headers, body).
fn raw(port: u16, head: &str) -> (u16, String, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(head.as_bytes()).unwrap();
    let mut bytes = Vec::new();
    s.read_to_end(&mut bytes).unwrap();
    let split = bytes.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let headers = String::from_utf8(bytes[..split].to_vec()).unwrap();
    let status = headers[9..12].parse().unwrap();
    (status, headers, bytes[split + 4..].to_vec())
}

fn get(port: u16, path: &str) -> (u16, String, Vec<u8>) {
    raw(
        port,
        &format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"),
    )
}

#[test]
fn serves_the_page_the_vendored_modules_and_the_exported_glb() {
    let (p, port) = server(&walk());
    p.publish(&build(&walk(), None, &ExportOptions::default(), &[]));
    let (status, headers, body) = get(port, "/");
    assert_eq!(status, 200);
    assert!(headers.contains("text/html"));
    assert!(String::from_utf8(body).unwrap().contains("importmap"));
    for path in [
        "/app.js",
        "/style.css",
        "/vendor/three/build/three.module.min.js",
        "/vendor/three/examples/jsm/loaders/GLTFLoader.js",
    ] {
        assert_eq!(get(port, path).0, 200, "{path}");
    }
    let (status, headers, glb) = get(port, "/model.glb?v=1");
    assert_eq!(status, 200);
    assert!(headers.contains("model/gltf-binary"));
    let (model, _) = kinema::lang::load_file(&walk()).unwrap();
    assert_eq!(glb, glb_bytes(&model, &ExportOptions::default()).unwrap());
    let (status, _, state) = get(port, "/api/state");
    assert_eq!(status, 200);
    let state: serde_json::Value = serde_json::from_slice(&state).unwrap();
    assert_eq!(state["ok"], true);
    assert_eq!(state["file"], "walk.kin");
    assert_eq!(state["scene"]["animations"][0]["name"], "walk");
    // Localhost names the same loopback address.
    let (status, _, _) = raw(
        port,
        &format!("GET / HTTP/1.1\r\nHost: localhost:{port}\r\n\r\n"),
    );
    assert_eq!(status, 200);
    let (status, headers, body) = raw(
        port,
        &format!("HEAD /model.glb HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"),
    );
    assert_eq!(status, 200);
    assert!(body.is_empty());
    assert!(headers.contains(&format!("Content-Length: {}", glb.len())));
}

#[test]
fn refuses_foreign_hosts_other_methods_and_unknown_paths() {
    let (p, port) = server(&walk());
    p.publish(&build(&walk(), None, &ExportOptions::default(), &[]));
    // DNS rebinding: the attacker's name in Host.
    for host in [
        format!("evil.example:{port}"),
        "127.0.0.1".into(),
        format!("127.0.0.1:{}", port.wrapping_add(1)),
    ] {
        let (status, _, _) = raw(
            port,
            &format!("GET /model.glb HTTP/1.1\r\nHost: {host}\r\n\r\n"),
        );
        assert_eq!(status, 403, "{host}");
    }
    assert_eq!(raw(port, "GET / HTTP/1.1\r\n\r\n").0, 403, "no Host");
    assert_eq!(
        raw(
            port,
            &format!(
                "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Length: 0\r\n\r\n"
            )
        )
        .0,
        405
    );
    for path in [
        "/nope",
        "/../Cargo.toml",
        "/scripts/walk.kin",
        "/walk.kin",
        "/vendor/",
        "/vendor/three/package.json",
    ] {
        assert_eq!(get(port, path).0, 404, "{path}");
    }
    assert_eq!(raw(port, "BROKEN\r\n\r\n").0, 400);
}

#[test]
fn a_broken_rebuild_keeps_the_model_and_reports_its_diagnostics() {
    let dir = tempfile::tempdir().unwrap();
    for f in ["walk.kin", "humanoid.kin"] {
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scripts")
                .join(f),
            dir.path().join(f),
        )
        .unwrap();
    }
    let script = dir.path().join("walk.kin");
    let (p, port) = server(&script);
    assert_eq!(
        get(port, "/model.glb").0,
        503,
        "no model before the first build"
    );
    p.publish(&build(&script, None, &ExportOptions::default(), &[]));
    let good = get(port, "/model.glb").2;
    let text = std::fs::read_to_string(&script).unwrap();
    std::fs::write(
        &script,
        text.replacen("l_knee = 22.02deg", "l_kneee = 22.02deg", 1),
    )
    .unwrap();
    p.publish(&build(&script, None, &ExportOptions::default(), &[]));
    assert_eq!(get(port, "/model.glb").2, good);
    let state: serde_json::Value = serde_json::from_slice(&get(port, "/api/state").2).unwrap();
    assert_eq!(state["ok"], false);
    assert_eq!(state["version"], 2);
    assert_eq!(state["model_version"], 1);
    let d = &state["diagnostics"][0];
    assert_eq!(d["severity"], "error");
    assert_eq!(d["line"], 21);
    assert!(d["code"].as_str().unwrap().starts_with("kinema::"));
}

#[test]
fn events_stream_a_version_per_rebuild() {
    let (p, port) = server(&walk());
    p.publish(&build(&walk(), None, &ExportOptions::default(), &[]));
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(format!("GET /events HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").as_bytes())
        .unwrap();
    let mut seen = String::new();
    let mut buf = [0u8; 4096];
    while !seen.contains("data: 1\n\n") {
        let n = s.read(&mut buf).unwrap();
        assert!(n > 0);
        seen.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
    assert!(seen.contains("text/event-stream"));
    p.publish(&build(&walk(), None, &ExportOptions::default(), &[]));
    while !seen.contains("data: 2\n\n") {
        let n = s.read(&mut buf).unwrap();
        assert!(n > 0);
        seen.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
}

#[test]
fn binds_loopback_only_unless_asked_and_never_the_wildcard() {
    let (p, _) = server(&walk());
    assert!(p.url().unwrap().starts_with("http://127.0.0.1:"));
    let wild = Preview::bind(PreviewOptions {
        script: walk(),
        host: Some("0.0.0.0".parse().unwrap()),
        port: 0,
        fps: None,
        allowed: Vec::new(),
    });
    assert!(wild.is_err());
}
