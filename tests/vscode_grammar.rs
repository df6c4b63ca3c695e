//! The VS Code extension: its manifest names the grammar, the language configuration
//! and the client, and the TextMate grammar gives every shipped script's keywords,
//! units, numbers, names and comments their scopes (tests/vscode/grammar_test.mjs, run
//! in node with vscode-textmate and vscode-oniguruma from .ci/node_modules).

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_manifest_names_its_parts() {
    let text = std::fs::read_to_string(root().join("editors/vscode/package.json"))
        .unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v["contributes"]["languages"][0]["extensions"][0], ".kin");
    for file in [
        v["main"].as_str(),
        v["contributes"]["grammars"][0]["path"].as_str(),
        v["contributes"]["languages"][0]["configuration"].as_str(),
    ] {
        let f = file.unwrap_or_else(|| panic!("a part is missing from package.json"));
        assert!(root().join("editors/vscode").join(f).is_file(), "{f}");
    }
    let client =
        std::fs::read_to_string(root().join("editors/vscode/extension.js")).unwrap_or_default();
    assert!(
        client.contains("args: [\"lsp\"]"),
        "the client starts `kinema lsp`"
    );
    for json in [
        "language-configuration.json",
        "syntaxes/kinema.tmLanguage.json",
    ] {
        let t =
            std::fs::read_to_string(root().join("editors/vscode").join(json)).unwrap_or_default();
        assert!(
            serde_json::from_str::<serde_json::Value>(&t).is_ok(),
            "{json} is not JSON"
        );
    }
}

#[test]
#[ignore = "needs node and .ci/node_modules/vscode-textmate (npm ci in .ci; .ci/run runs it with --ignored)"]
fn the_textmate_grammar_scopes_every_shipped_script() {
    assert!(
        root().join(".ci/node_modules/vscode-textmate").is_dir(),
        "run `npm ci --prefix .ci` first"
    );
    let out = Command::new("node")
        .arg(root().join("tests/vscode/grammar_test.mjs"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run node: {e}"));
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{printed}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(printed.contains("grammar ok: "), "{printed}");
}

/// Every keyword of the language (its one table) is in the TextMate grammar's patterns, so
/// a keyword added to the grammar cannot reach editors as a plain name (`auto` once did).
#[test]
fn the_textmate_grammar_knows_every_keyword() {
    let text =
        std::fs::read_to_string(root().join("editors/vscode/syntaxes/kinema.tmLanguage.json"))
            .unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    let mut patterns = Vec::new();
    collect_matches(&v, &mut patterns);
    let words: std::collections::HashSet<&str> = patterns
        .iter()
        .flat_map(|p| p.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-')))
        .collect();
    let missing: Vec<&str> = kinema::lang::syntax::keywords::KEYWORDS
        .iter()
        .copied()
        .filter(|k| !words.contains(k))
        .collect();
    assert!(
        missing.is_empty(),
        "keywords the TextMate grammar does not know: {missing:?}"
    );
}

/// Every `match`, `begin` and `end` pattern of a TextMate grammar.
fn collect_matches(v: &serde_json::Value, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(map) => {
            for (k, x) in map {
                match (k.as_str(), x.as_str()) {
                    ("match" | "begin" | "end", Some(p)) => out.push(p.to_owned()),
                    _ => collect_matches(x, out),
                }
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|x| collect_matches(x, out)),
        _ => {}
    }
}
