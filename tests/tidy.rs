//! Tidy checks (as rust-analyzer runs inside `cargo test`): the layers' dependencies point one
//! way. The core never uses the language, the REPL, Rhai, miette, pest or rustyline; the
//! exporters never use the language.
//!
//! The check reads the module paths each file really names (`tidy_support/paths.rs`: every
//! `crate::`, `super::` and `self::` path, grouped or not, in `use` items or inline), so a
//! grouped import, a `super::super::` or a path in an expression cannot walk around it; the
//! fixture `tidy_fixtures/evasions.rs` holds each evasion and must fail it.

#[path = "tidy_support/paths.rs"]
mod paths;

use std::fs;
use std::path::{Path, PathBuf};

use paths::named_paths;

/// Layers from the bottom up; each may use only the layers before it.
const LAYERS: &[&str] = &[
    "plural", "files", "math", "skeleton", "pose", "fk", "ik", "anim", "rigs", "model", "retarget",
    "lang", "export", "import", "render", "script", "motion", "batch", "lsp", "preview", "repl",
    "cli",
];

/// What a layer may use besides lower layers (sibling presentation layers sit side by side).
fn allowed_extra(layer: &str) -> &'static [&'static str] {
    match layer {
        // The REPL drives everything below the CLI.
        "repl" => &["export", "render", "script"],
        _ => &[],
    }
}

/// Crates the core (every layer up to `model`) must not use.
const CORE_FORBIDDEN_CRATES: &[&str] =
    &["miette", "rhai", "rustyline", "pest", "pest_derive", "clap"];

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

/// The module path of a file under `src/` (`src/ik/problem.rs` -> `["ik", "problem"]`,
/// `src/ik/mod.rs` -> `["ik"]`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap_or(file).with_extension("");
    let mut m: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if m.last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        m.pop();
    }
    m
}

/// Every layering problem of one file of `layer`, as `file:line: message`.
fn problems_of(file_name: &str, text: &str, module: &[String], layer: &str) -> Vec<String> {
    let Some(i) = LAYERS.iter().position(|l| *l == layer) else {
        return Vec::new();
    };
    let higher: Vec<&str> = LAYERS[i + 1..]
        .iter()
        .copied()
        .filter(|h| !allowed_extra(layer).contains(h))
        .collect();
    let core = LAYERS
        .iter()
        .position(|l| *l == "model")
        .is_some_and(|m| i <= m);
    let mut out = Vec::new();
    for p in named_paths(text, module, CORE_FORBIDDEN_CRATES) {
        let first = p.segments.first().map_or("", String::as_str);
        if p.external {
            if core {
                out.push(format!(
                    "{file_name}:{}: core layer `{layer}` uses `{first}`",
                    p.line
                ));
            }
        } else if first == "<crate alias>" {
            out.push(format!(
                "{file_name}:{}: `crate as ..` hides which layer a path names",
                p.line
            ));
        } else if higher.contains(&first) {
            out.push(format!(
                "{file_name}:{}: layer `{layer}` uses higher layer `{first}` ({})",
                p.line,
                p.segments.join("::")
            ));
        }
    }
    out
}

#[test]
fn layers_depend_only_downwards() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in &files {
        let module = module_of(&src, file);
        let Some(layer) = module.first() else {
            continue;
        };
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        checked += 1;
        problems.extend(problems_of(
            &file.display().to_string(),
            &text,
            &module,
            layer,
        ));
    }
    assert!(checked > 100, "only {checked} files under src/ were read");
    assert!(
        problems.is_empty(),
        "layering violations:\n{}",
        problems.join("\n")
    );
}

/// The check itself: every evasion in the fixture is caught, on its own line, and nothing
/// else is.
#[test]
fn every_evasion_fails_the_check() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tidy_fixtures/evasions.rs");
    let text = fs::read_to_string(&fixture).expect("the fixture is readable");
    let module = vec!["ik".to_owned(), "evasions".to_owned()];
    let found = problems_of("evasions.rs", &text, &module, "ik");
    let mut flagged: Vec<usize> = found
        .iter()
        .filter_map(|p| p.split(':').nth(1)?.parse().ok())
        .collect();
    flagged.sort_unstable();
    flagged.dedup();
    let expected: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("// EVASION"))
        .map(|(n, _)| n + 1)
        .collect();
    assert!(expected.len() >= 10, "the fixture lost its evasions");
    assert_eq!(flagged, expected, "problems found:\n{}", found.join("\n"));
}
