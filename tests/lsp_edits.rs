//! `kinema lsp`'s edits and views: rename (with prepareRename and its refusals), quick
//! fixes, formatting, document symbols, folding, semantic tokens and inlay hints.

mod lsp_common;

use lsp_common::{Client, folder, pos, range, root, uri};
use serde_json::{Value, json};

fn open(c: &mut Client, name: &str) -> (String, String) {
    let path = root().join("scripts").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let u = uri(&path);
    c.open(&u, &text);
    let _ = c.diagnostics_for(&u, 1);
    (u, text)
}

fn doc_pos(u: &str, p: (u32, u32)) -> Value {
    json!({ "textDocument": { "uri": u }, "position": { "line": p.0, "character": p.1 } })
}

#[test]
fn rename_edits_every_file_and_refuses_keywords_and_collisions() {
    let (mut c, _) = Client::start(json!({}));
    let (u, text) = open(&mut c, "arm_wave.kin");
    let arm_path = root().join("scripts/arm.kin");
    let arm = std::fs::read_to_string(&arm_path).unwrap_or_default();
    let arm_uri = uri(&arm_path);
    let at = pos(&text, "pin hand", 0, 5);
    let prep = c.request("textDocument/prepareRename", doc_pos(&u, at));
    assert_eq!(
        prep,
        json!({ "range": range((at.0, at.1 - 1), (at.0, at.1 + 3)), "placeholder": "hand" })
    );
    let mut p = doc_pos(&u, at);
    p["newName"] = json!("palm");
    let edit = c.request("textDocument/rename", p.clone());
    let here: Vec<Value> = edit["changes"][&u].as_array().cloned().unwrap_or_default();
    assert_eq!(here.len(), 3, "{edit}");
    assert!(here.iter().all(|e| e["newText"] == "palm"));
    let decl = pos(&arm, "hand at", 0, 0);
    assert_eq!(
        edit["changes"][&arm_uri],
        json!([{ "range": range(decl, (decl.0, decl.1 + 4)), "newText": "palm" }])
    );
    for (bad, why) in [
        ("elbow", "already declared"),
        ("joint", "keyword"),
        ("2hands", "not a name"),
    ] {
        p["newName"] = json!(bad);
        let id = c.send_request("textDocument/rename", p.clone());
        let r = c.response(id);
        assert_eq!(r["error"]["code"], -32803, "{bad}: {r}");
        let msg = r["error"]["message"].as_str().unwrap_or("");
        assert!(msg.contains(why), "{bad}: {msg}");
    }
    // A file name cannot be renamed here.
    let at = pos(&text, "arm.kin", 0, 1);
    let id = c.send_request("textDocument/prepareRename", doc_pos(&u, at));
    assert_eq!(c.response(id)["error"]["code"], -32803);
}

#[test]
fn quick_fixes_for_did_you_mean_and_missing_units() {
    let text = "skeleton s {\n  root hips {\n    joint knee: hinge(x)\n  }\n}\npose p on s { kne = 10deg }\npose q on s { knee = 10 }\n";
    let dir = folder(&[("f.kin", text)]);
    let u = uri(&dir.path().join("f.kin"));
    let (mut c, _) = Client::start(json!({}));
    c.open(&u, text);
    let d = c.diagnostics_for(&u, 1);
    let diags = d["diagnostics"].clone();
    let actions = c.request(
        "textDocument/codeAction",
        json!({ "textDocument": { "uri": u }, "range": range((0, 0), (7, 0)),
                "context": { "diagnostics": diags } }),
    );
    let got: Vec<(String, Value, String)> = actions
        .as_array()
        .into_iter()
        .flatten()
        .map(|a| {
            let e = &a["edit"]["changes"][&u][0];
            (
                a["title"].as_str().unwrap_or("").to_owned(),
                e["range"].clone(),
                e["newText"].as_str().unwrap_or("").to_owned(),
            )
        })
        .collect();
    let kne = pos(text, "kne =", 0, 0);
    let ten = pos(text, "10 }", 0, 0);
    assert_eq!(
        got,
        vec![
            (
                "replace with `knee`".to_owned(),
                range(kne, (kne.0, kne.1 + 3)),
                "knee".to_owned()
            ),
            (
                "replace with `10deg`".to_owned(),
                range(ten, (ten.0, ten.1 + 2)),
                "10deg".to_owned()
            ),
            (
                "replace with `10rad`".to_owned(),
                range(ten, (ten.0, ten.1 + 2)),
                "10rad".to_owned()
            ),
        ]
    );
    assert_eq!(actions[0]["kind"], "quickfix");
    assert_eq!(
        actions[0]["diagnostics"][0]["code"],
        "kinema::unknown_joint"
    );
}

#[test]
fn formatting_is_the_formatters() {
    let text = "let   a=1\npose p on s{ }\n";
    let dir = folder(&[("g.kin", text)]);
    let u = uri(&dir.path().join("g.kin"));
    let (mut c, _) = Client::start(json!({}));
    c.open(&u, text);
    let edits = c.request(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": u }, "options": { "tabSize": 2, "insertSpaces": true } }),
    );
    let want = kinema::lang::format_source(text).unwrap_or_default();
    assert_eq!(
        edits,
        json!([{ "range": range((0, 0), (2, 0)), "newText": want }])
    );
    // A formatted script needs no edit; a broken one gets none.
    for (name, t) in [("h.kin", want.as_str()), ("i.kin", "pose p on s {")] {
        let u2 = uri(&dir.path().join(name));
        c.open(&u2, t);
        let edits = c.request(
            "textDocument/formatting",
            json!({ "textDocument": { "uri": u2 }, "options": { "tabSize": 2, "insertSpaces": true } }),
        );
        assert_eq!(edits, json!([]), "{name}");
    }
}

#[test]
fn outline_folding_tokens_and_inlay_hints() {
    let (mut c, _) = Client::start(json!({}));
    let (u, text) = open(&mut c, "arm.kin");
    let syms = c.request(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": u } }),
    );
    let names: Vec<&str> = syms
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|s| s["name"].as_str())
        .collect();
    assert_eq!(names, ["upper", "fore", "arm", "reach", "wave_up"]);
    let root_sym = &syms[2]["children"][0];
    assert_eq!(root_sym["name"], "pelvis");
    let kids: Vec<&str> = root_sym["children"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|s| s["name"].as_str())
        .collect();
    assert_eq!(kids, ["spine", "lift", "slider"]);
    let sk = pos(&text, "skeleton arm", 0, 0);
    assert_eq!(syms[2]["selectionRange"], range((sk.0, 9), (sk.0, 12)));

    let folds = c.request(
        "textDocument/foldingRange",
        json!({ "textDocument": { "uri": u } }),
    );
    let lines: Vec<(u64, u64)> = folds
        .as_array()
        .into_iter()
        .flatten()
        .map(|f| {
            (
                f["startLine"].as_u64().unwrap_or(0),
                f["endLine"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    assert_eq!(
        lines,
        [
            (4, 18),
            (5, 17),
            (6, 14),
            (7, 13),
            (8, 12),
            (9, 11),
            (20, 26),
            (28, 32)
        ]
    );

    let hints = c.request(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": u }, "range": range((0, 0), (40, 0)) }),
    );
    let labels: Vec<&str> = hints
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|h| h["label"].as_str())
        .collect();
    assert_eq!(
        labels,
        [
            "3 DOF, q[6..9]",
            "3 DOF, q[9..12]",
            "1 DOF, q[12]",
            "2 DOF, q[13..15]",
            "1 DOF, q[15]",
            "2 DOF, q[16..18]"
        ]
    );
    let hinge = pos(&text, "hinge(x)", 0, 8);
    assert_eq!(
        hints[2]["position"],
        json!({ "line": hinge.0, "character": hinge.1 })
    );

    let tokens = c.request(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": u } }),
    );
    let data: Vec<u64> = tokens["data"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_u64)
        .collect();
    // The first tokens: `upper` (a constant, declared), its value 0.30, `fore`, 0.25.
    assert_eq!(
        &data[..20],
        &[1, 4, 5, 6, 1, 0, 8, 4, 8, 0, 1, 4, 4, 6, 1, 0, 7, 4, 8, 0]
    );
    // Decode every token and check its text is what its type says.
    let (mut line, mut col) = (0u64, 0u64);
    let lines_of: Vec<&str> = text.lines().collect();
    for t in data.chunks(5) {
        if t[0] > 0 {
            line += t[0];
            col = t[1];
        } else {
            col += t[1];
        }
        let l: Vec<u16> = lines_of[line as usize].encode_utf16().collect();
        let word = String::from_utf16_lossy(&l[col as usize..(col + t[2]) as usize]);
        if t[3] == 8 {
            assert!(
                word.starts_with(|c: char| c.is_ascii_digit()),
                "number token `{word}`"
            );
        } else {
            assert!(
                word.chars().all(|c| c.is_alphanumeric() || c == '_'),
                "name token `{word}`"
            );
        }
    }
}
