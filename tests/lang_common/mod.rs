//! Shared helpers of the `lang_*` tests: the example scripts, the check that the fast
//! recursive descent (`kinema::lang::syntax::descent`) and pest agree, and checking and
//! evaluating a source.

#![allow(dead_code)]

use std::path::Path;

/// The text of every `.kin` file in `scripts/` and `tests/ui/` (sorted by path).
pub fn scripts() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["scripts", "tests/ui", "tests/ui/imports"] {
        let Ok(entries) = std::fs::read_dir(Path::new(dir)) else {
            continue;
        };
        let mut paths: Vec<_> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "kin"))
            .collect();
        paths.sort();
        for p in paths {
            if let Ok(s) = std::fs::read_to_string(&p) {
                out.push(s);
            }
        }
    }
    out
}

/// The fast recursive descent and pest agree: the same AST, spans included, or both
/// give up (`kinema::lang::syntax::descent`). The fast path runs without the nesting pre-scan,
/// which `parse_with_pest` runs, so this also checks that it refuses what the pre-scan
/// refuses. Returns whether the text parsed.
pub fn parsers_agree(src: &str) -> bool {
    kinema::lang::syntax::limits::on_big_stack(|| {
        let fast = kinema::lang::syntax::descent::parse(src);
        let pest = kinema::lang::syntax::parse_with_pest(src);
        match (fast, pest) {
            (Some(f), Ok(p)) => {
                assert!(f == p, "ASTs differ on:\n{src}\nfast: {f:?}\npest: {p:?}");
                true
            }
            (None, Err(_)) => false,
            (f, p) => panic!(
                "fast parse {} but pest {} on:\n{src}",
                if f.is_some() { "succeeds" } else { "gives up" },
                if p.is_ok() { "succeeds" } else { "fails" }
            ),
        }
    })
}

/// Checks and evaluates `src` as the file `name` (imports resolve beside it), panicking with
/// the rendered diagnostics on an error.
pub fn check_and_eval(
    name: &str,
    src: &str,
) -> (kinema::lang::check::program::Program, kinema::model::Model) {
    let (program, _) = kinema::lang::check_source(name, src)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap_or_else(|e| panic!("{e}"));
    let (model, _) = kinema::lang::eval_source(name, src)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap_or_else(|e| panic!("{e}"));
    (program, model)
}
