//! Robustness: random edits (insertions, deletions, pasted garbage, half-typed lines)
//! applied to every shipped script through incremental `didChange`, with a request after
//! each; the server answers every request, never with an internal error (a caught panic),
//! and never exits.

mod lsp_common;

use lsp_common::{Client, root, uri};
use proptest::prelude::*;
use serde_json::{Value, json};

/// One edit, with its place as a fraction of the text.
#[derive(Clone, Debug)]
enum Edit {
    Insert(f64, String),
    Delete(f64, usize),
    Replace(f64, usize, String),
}

const GARBAGE: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "\"",
    "/*",
    "*/",
    "//",
    "..",
    "->",
    ":",
    ",",
    "=",
    "-",
    "é",
    "𝄞",
    "\r",
    "\n",
    "\t",
    "\u{0}",
    "30deg",
    "1e309",
    "pose p on",
    "joint j: hinge(",
    "ik ",
    "pin ",
    "using dls(",
    "interpolate ",
    "ease ",
    "import \"",
    "skeleton",
    "root",
    "animation a on arm {",
    "0s: ",
    "limits(",
    "rot(x, ",
    "quat(",
    "euler(XYZ, ",
    "let x = ",
    "solve s from ",
];

fn garbage() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop_oneof![
            prop::sample::select(GARBAGE).prop_map(str::to_owned),
            "[a-z_ ]{1,8}",
            any::<char>().prop_map(|c| c.to_string()),
        ],
        1..4,
    )
    .prop_map(|v| v.concat())
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0f64, garbage()).prop_map(|(at, t)| Edit::Insert(at, t)),
        (0.0..1.0f64, 1..40usize).prop_map(|(at, n)| Edit::Delete(at, n)),
        (0.0..1.0f64, 1..12usize, garbage()).prop_map(|(at, n, t)| Edit::Replace(at, n, t)),
    ]
}

fn boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The LSP position (UTF-16 columns) of byte `offset`; lines end at `\n`, `\r\n`, `\r`.
fn position(text: &str, offset: usize) -> Value {
    let before = &text[..offset];
    let b = before.as_bytes();
    let (mut line, mut start) = (0u32, 0usize);
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' || (c == b'\r' && b.get(i + 1) != Some(&b'\n')) {
            line += 1;
            start = i + 1;
        }
    }
    // A `\r` just before `offset` whose `\n` follows it outside `before`.
    if b.last() == Some(&b'\r') && text.as_bytes().get(offset) == Some(&b'\n') {
        line -= 1;
        start = before[..before.len() - 1]
            .rfind(['\n', '\r'])
            .map_or(0, |i| i + 1);
        let col = before[start..].encode_utf16().count() as u32;
        return json!({ "line": line, "character": col });
    }
    let col = before[start..].encode_utf16().count() as u32;
    json!({ "line": line, "character": col })
}

const REQUESTS: &[&str] = &[
    "textDocument/hover",
    "textDocument/completion",
    "textDocument/definition",
    "textDocument/references",
    "textDocument/prepareRename",
    "textDocument/documentSymbol",
    "textDocument/foldingRange",
    "textDocument/semanticTokens/full",
    "textDocument/inlayHint",
    "textDocument/formatting",
    "textDocument/codeAction",
];

fn request_params(method: &str, u: &str, p: &Value) -> Value {
    let doc = json!({ "uri": u });
    match method {
        "textDocument/references" => {
            json!({ "textDocument": doc, "position": p, "context": { "includeDeclaration": true } })
        }
        "textDocument/documentSymbol"
        | "textDocument/foldingRange"
        | "textDocument/semanticTokens/full" => json!({ "textDocument": doc }),
        "textDocument/inlayHint" => {
            json!({ "textDocument": doc, "range": { "start": { "line": 0, "character": 0 }, "end": p } })
        }
        "textDocument/formatting" => {
            json!({ "textDocument": doc, "options": { "tabSize": 2, "insertSpaces": true } })
        }
        "textDocument/codeAction" => {
            json!({ "textDocument": doc, "range": { "start": p, "end": p }, "context": { "diagnostics": [] } })
        }
        _ => json!({ "textDocument": doc, "position": p }),
    }
}

fn scripts() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("scripts"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "kin"))
        .map(|p| p.display().to_string())
        .collect();
    v.sort();
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn random_edits_never_break_the_server(
        which in 0..64usize,
        edits in prop::collection::vec(edit(), 10..30),
    ) {
        let all = scripts();
        let path = std::path::PathBuf::from(&all[which % all.len()]);
        let mut text = std::fs::read_to_string(&path).unwrap_or_default();
        let u = uri(&path);
        let (mut c, _) = Client::start(json!({}));
        c.open(&u, &text);
        for (version, e) in edits.iter().enumerate() {
            let (at, len, new) = match e {
                Edit::Insert(at, t) => (*at, 0, t.clone()),
                Edit::Delete(at, n) => (*at, *n, String::new()),
                Edit::Replace(at, n, t) => (*at, *n, t.clone()),
            };
            let start = boundary(&text, (at * text.len() as f64) as usize);
            let end = boundary(&text, start + len);
            // Never split a `\r\n`: the protocol counts it as one line break.
            let start = if start > 0 && text.as_bytes()[start - 1] == b'\r' && text.as_bytes().get(start) == Some(&b'\n') { start - 1 } else { start };
            let end = if end > 0 && end < text.len() && text.as_bytes()[end - 1] == b'\r' && text.as_bytes()[end] == b'\n' { end + 1 } else { end };
            let range = json!({ "start": position(&text, start), "end": position(&text, end) });
            text.replace_range(start..end, &new);
            c.notify("textDocument/didChange", json!({
                "textDocument": { "uri": u, "version": version + 2 },
                "contentChanges": [ { "range": range, "text": new } ],
            }));
            let method = REQUESTS[version % REQUESTS.len()];
            let cursor = boundary(&text, start + new.len());
            let p = position(&text, cursor);
            let id = c.send_request(method, request_params(method, &u, &p));
            let r = c.response(id);
            prop_assert!(r.get("error").is_none_or(|e| e["code"] != -32603), "{method}: {r}");
        }
        // The server's text is the client's: the library's check of the client's text
        // finds the codes the server published.
        let d = c.diagnostics_for(&u, (edits.len() + 1) as i64);
        let served: Vec<String> = d["diagnostics"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|x| x["code"].as_str().unwrap_or("").to_owned())
            .collect();
        let loader = kinema::script::ScriptLoader::default();
        let (_, diags) = kinema::lang::check_with(&path, &text, &loader);
        let name = kinema::lang::source::normalize(&path).display().to_string();
        let want: Vec<String> = diags.items.iter().filter(|d| d.file.name() == name).map(|d| d.code()).collect();
        prop_assert_eq!(served, want);
        let syms = c.request("textDocument/documentSymbol", json!({ "textDocument": { "uri": u } }));
        prop_assert!(syms.is_array());
        prop_assert!(c.alive());
        prop_assert!(c.shutdown());
    }
}
