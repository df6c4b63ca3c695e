//! `kinema lsp` over its stdio: the handshake, position encodings, diagnostics (open,
//! incremental change, save, imports), cancellation and the panic guard.

mod lsp_common;

use lsp_common::{Client, folder, pos, range, uri};
use serde_json::{Value, json};

const ARM: &str = "skeleton arm {
  root pelvis at (0, 1, 0) {
    joint elbow: hinge(x) at (0, -0.3, 0) limits(-150deg..0deg) {
      effector hand at (0, -0.25, 0)
    }
  }
}
";

fn broken() -> String {
    format!("{ARM}pose p on arm {{\n  /* 𝄞 */ elbw = -30deg\n}}\npose q on arm {{ elbow = -30 }}\n")
}

fn codes_and_ranges(d: &Value) -> Vec<(String, Value)> {
    d["diagnostics"]
        .as_array()
        .map(|v| {
            v.iter()
                .map(|x| {
                    (
                        x["code"].as_str().unwrap_or("").to_owned(),
                        x["range"].clone(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn diagnostics_have_codes_and_exact_utf16_ranges() {
    let text = broken();
    let dir = folder(&[("b.kin", &text)]);
    let u = uri(&dir.path().join("b.kin"));
    let (mut c, init) = Client::start(json!({}));
    assert_eq!(init["capabilities"]["positionEncoding"], "utf-16");
    c.open(&u, &text);
    let d = c.diagnostics_for(&u, 1);
    let line = pos(&text, "elbw", 0, 0).0;
    assert_eq!(
        codes_and_ranges(&d),
        vec![
            (
                "kinema::unknown_joint".to_owned(),
                range((line, 11), (line, 15))
            ),
            (
                "kinema::missing_unit".to_owned(),
                range((line + 2, 24), (line + 2, 27))
            ),
        ]
    );
    let first = &d["diagnostics"][0];
    assert_eq!(first["severity"], 1);
    assert!(
        first["message"]
            .as_str()
            .unwrap_or("")
            .contains("did you mean `elbow`?"),
        "{first}"
    );
    let href = first["codeDescription"]["href"].as_str().unwrap_or("");
    assert!(
        href.ends_with("docs/language.md#code-unknown_joint"),
        "{href}"
    );
    assert!(c.shutdown());
}

#[test]
fn utf8_columns_when_the_client_offers_them() {
    let text = broken();
    let dir = folder(&[("b.kin", &text)]);
    let u = uri(&dir.path().join("b.kin"));
    let (mut c, init) =
        Client::start(json!({ "general": { "positionEncodings": ["utf-8", "utf-16"] } }));
    assert_eq!(init["capabilities"]["positionEncoding"], "utf-8");
    c.open(&u, &text);
    let d = c.diagnostics_for(&u, 1);
    let line = pos(&text, "elbw", 0, 0).0;
    assert_eq!(d["diagnostics"][0]["range"], range((line, 13), (line, 17)));
}

#[test]
fn incremental_changes_and_saves_recheck() {
    let text = broken();
    let dir = folder(&[("b.kin", &text)]);
    let u = uri(&dir.path().join("b.kin"));
    let (mut c, _) = Client::start(json!({}));
    c.open(&u, &text);
    assert_eq!(
        c.diagnostics_for(&u, 1)["diagnostics"]
            .as_array()
            .map(Vec::len),
        Some(2)
    );
    // Fix the typo: insert `o` after `elb` (after the astral character: UTF-16 columns).
    let (l, ch) = pos(&text, "elbw", 0, 3);
    assert_eq!(ch, 14, "two UTF-16 units for the astral character");
    c.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": u, "version": 2 },
                "contentChanges": [ { "range": range((l, ch), (l, ch)), "text": "o" } ] }),
    );
    let d = c.diagnostics_for(&u, 2);
    assert_eq!(
        codes_and_ranges(&d),
        vec![(
            "kinema::missing_unit".to_owned(),
            range((l + 2, 24), (l + 2, 27))
        )]
    );
    // Then the unit, and a save.
    c.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": u, "version": 3 },
                "contentChanges": [ { "range": range((l + 2, 27), (l + 2, 27)), "text": "deg" } ] }),
    );
    assert_eq!(c.diagnostics_for(&u, 3)["diagnostics"], json!([]));
    c.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": u } }),
    );
    assert_eq!(c.diagnostics_for(&u, 3)["diagnostics"], json!([]));
}

#[test]
fn a_change_to_an_import_rechecks_its_importer() {
    let lib = ARM;
    let main = "import \"lib.kin\"\npose p on arm { elbow = -30deg }\n";
    let dir = folder(&[("lib.kin", lib), ("main.kin", main)]);
    let (lu, mu) = (
        uri(&dir.path().join("lib.kin")),
        uri(&dir.path().join("main.kin")),
    );
    let (mut c, _) = Client::start(json!({}));
    c.open(&mu, main);
    assert_eq!(c.diagnostics_for(&mu, 1)["diagnostics"], json!([]));
    c.open(&lu, lib);
    assert_eq!(c.diagnostics_for(&lu, 1)["diagnostics"], json!([]));
    // Opening the library re-checks its importer (now reading the editor's text).
    assert_eq!(c.diagnostics(&mu)["diagnostics"], json!([]));
    // Rename the joint in the open (unsaved) library: the importer's pose breaks.
    let (l, ch) = pos(lib, "elbow", 0, 0);
    c.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": lu, "version": 2 },
                "contentChanges": [ { "range": range((l, ch), (l, ch + 5)), "text": "knee" } ] }),
    );
    assert_eq!(c.diagnostics_for(&lu, 2)["diagnostics"], json!([]));
    let d = c.diagnostics_for(&mu, 1);
    let (ml, mc) = pos(main, "elbow", 0, 0);
    assert_eq!(
        codes_and_ranges(&d),
        vec![(
            "kinema::unknown_joint".to_owned(),
            range((ml, mc), (ml, mc + 5))
        )]
    );
}

#[test]
fn diagnostics_of_an_imported_file_that_is_not_open() {
    let lib = "skeleton arm {\n  root pelvis {\n    joint elbow: hinge(q)\n  }\n}\n";
    let main = "import \"lib.kin\"\n";
    let dir = folder(&[("lib.kin", lib), ("main.kin", main)]);
    let (lu, mu) = (
        uri(&dir.path().join("lib.kin")),
        uri(&dir.path().join("main.kin")),
    );
    let (mut c, _) = Client::start(json!({}));
    c.open(&mu, main);
    let d = c.diagnostics(&lu);
    let (l, ch) = pos(lib, "q)", 0, 0);
    assert_eq!(
        d["diagnostics"][0]["range"]["start"],
        json!({ "line": l, "character": ch })
    );
}

#[test]
fn cancelled_requests_are_answered_once_and_panics_are_errors() {
    // A large document keeps the worker busy, so the hover behind it is cancelled first.
    let mut big = String::from(ARM);
    for i in 0..4000 {
        big.push_str(&format!("pose p{i} on arm {{ elbow = -{}deg }}\n", i % 150));
    }
    let dir = folder(&[("big.kin", &big)]);
    let u = uri(&dir.path().join("big.kin"));
    let (mut c, _) = Client::start_with(json!({}), &[("KINEMA_LSP_DEBUG", "1")]);
    c.open(&u, &big);
    let id = c.send_request(
        "textDocument/hover",
        json!({ "textDocument": { "uri": u }, "position": { "line": 2, "character": 12 } }),
    );
    c.notify("$/cancelRequest", json!({ "id": id }));
    let r = c.response(id);
    assert_eq!(r["error"]["code"], -32800, "{r}");
    // A panicking handler: an InternalError, and the server goes on.
    let id = c.send_request("kinema/debugPanic", json!({}));
    let r = c.response(id);
    assert_eq!(r["error"]["code"], -32603, "{r}");
    let h = c.at("textDocument/hover", &u, 2, 12);
    assert!(
        h["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .contains("elbow"),
        "{h}"
    );
    // Unknown methods are refused, not fatal.
    let id = c.send_request("kinema/noSuchMethod", json!({}));
    assert_eq!(c.response(id)["error"]["code"], -32601);
    assert!(c.alive());
    assert!(c.shutdown());
}
