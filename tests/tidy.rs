//! Tidy checks (as rust-analyzer runs inside `cargo test`): the layers' dependencies point one
//! way. The core never uses the language, the REPL, Rhai, miette, pest or rustyline; the
//! exporters never use the language.

use std::fs;
use std::path::{Path, PathBuf};

/// Layers from the bottom up; each may use only the layers before it.
const LAYERS: &[&str] = &[
    "plural", "files", "math", "skeleton", "pose", "fk", "ik", "anim", "rigs", "model", "lang",
    "export", "render", "script", "repl", "cli",
];

/// What a layer may use besides lower layers (sibling presentation layers sit side by side).
fn allowed_extra(layer: &str) -> &'static [&'static str] {
    match layer {
        // The REPL drives everything below the CLI.
        "repl" => &["export", "render", "script"],
        "render" => &[],
        _ => &[],
    }
}

const CORE_FORBIDDEN_CRATES: &[&str] = &["miette", "rhai", "rustyline", "pest", "clap"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn layer_files(layer: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root.join(layer), &mut files);
    let single = root.join(format!("{layer}.rs"));
    if single.exists() {
        files.push(single);
    }
    files
}

#[test]
fn layers_depend_only_downwards() {
    let mut problems = Vec::new();
    for (i, layer) in LAYERS.iter().enumerate() {
        let higher: Vec<&str> = LAYERS[i + 1..]
            .iter()
            .copied()
            .filter(|h| !allowed_extra(layer).contains(h))
            .collect();
        let core = LAYERS
            .iter()
            .position(|l| *l == "model")
            .is_some_and(|m| i <= m);
        for file in layer_files(layer) {
            let Ok(text) = fs::read_to_string(&file) else {
                continue;
            };
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for h in &higher {
                    if code.contains(&format!("crate::{h}::"))
                        || code.contains(&format!("crate::{h}}}"))
                        || code.contains(&format!("kinema::{h}::"))
                    {
                        problems.push(format!(
                            "{}:{}: layer `{layer}` uses higher layer `{h}`",
                            file.display(),
                            n + 1
                        ));
                    }
                }
                if core {
                    for c in CORE_FORBIDDEN_CRATES {
                        if code.contains(&format!("{c}::")) || code.contains(&format!("use {c}")) {
                            problems.push(format!(
                                "{}:{}: core layer `{layer}` uses `{c}`",
                                file.display(),
                                n + 1
                            ));
                        }
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "layering violations:\n{}",
        problems.join("\n")
    );
}
