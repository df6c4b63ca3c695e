//! Whatever Kinema writes, it reads back: a deep joint chain parses (both parsers, also when it has an error), checks, evaluates and
//! formats to text that grows linearly; a chain far deeper than the old limit of 2,048
//! levels, exported to glTF, imports with `kinema import` and checks.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;

use kinema::export::{ExportOptions, write_model};
use kinema::lang::fmt::MAX_INDENT;
use kinema::lang::syntax::limits::{MAX_BRACE_DEPTH, on_big_stack};
use kinema::lang::syntax::parse_with_pest;
use kinema::lang::{check_source, eval_source, format_source};

/// A chain of `n` hinges, indented as Kinema writes it (capped at [`MAX_INDENT`] levels).
fn chain(n: usize) -> String {
    let pad = |d: usize| "  ".repeat(d.min(MAX_INDENT));
    let mut s = String::from("skeleton s {\n  root r at (0, 0, 0) {\n");
    for i in 0..n {
        let _ = writeln!(s, "{}joint j{i}: hinge(x) at (0, 0.01, 0) {{", pad(i + 2));
    }
    let _ = writeln!(s, "{}effector tip at (0, 0.01, 0)", pad(n + 2));
    for i in (0..n).rev() {
        let _ = writeln!(s, "{}}}", pad(i + 2));
    }
    s.push_str("  }\n}\npose p on s from rest { j0 = 10deg }\n");
    s
}

#[test]
fn a_chain_of_twelve_thousand_joints_reads_back() {
    // 100,000 passes too (146 s in a debug build); 12,000 keeps the suite quick and is
    // six times the old limit of 2,048.
    let n = 12_000;
    assert!(n + 2 <= MAX_BRACE_DEPTH);
    let src = chain(n);
    let (model, _) = eval_source("deep.kin", &src).expect("a deep chain evaluates");
    assert_eq!(model.skeletons[0].len(), n + 1);
    let formatted = format_source(&src).expect("formats");
    assert!(
        formatted.len() < 2 * src.len(),
        "formatting is linear: {} bytes",
        formatted.len()
    );
    let pest = on_big_stack(|| parse_with_pest(&src).map(|_| ()).map_err(|e| e.to_string()));
    assert!(pest.is_ok(), "pest: {pest:?}");
    // A syntax error at the end: the fallback parser and its error path hold the depth too.
    let broken = src.replace(
        "pose p on s from rest { j0 = 10deg }",
        "pose p on s from { j0 = }",
    );
    let d = check_source("broken.kin", &broken).expect_err("an error");
    let text = kinema::lang::render_diagnostics(&d.items);
    assert!(
        !text.contains(&" ".repeat(200)),
        "a screen of spaces:\n{text:.2000}"
    );
    let past = chain(MAX_BRACE_DEPTH);
    let d = check_source("past.kin", &past).expect_err("past the limit");
    let text = kinema::lang::render_diagnostics(&d.items);
    assert!(text.contains("kinema::nesting"), "{text:.500}");
    assert!(
        !text.contains(&" ".repeat(200)),
        "a screen of spaces:\n{text:.2000}"
    );
}

#[test]
fn a_deep_chain_kinema_exported_imports_and_checks() {
    let n = 5_000;
    let (model, _) = eval_source("deep.kin", &chain(n)).expect("evaluates");
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("deep.glb");
    write_model(&model, &glb, &ExportOptions::default()).expect("export");
    let kin = dir.path().join("back.kin");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("import")
        .arg(&glb)
        .arg("-o")
        .arg(&kin)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "import: {err:.2000}");
    let text = std::fs::read_to_string(&kin).unwrap();
    assert!(text.len() < 200 * n, "{} bytes for {n} joints", text.len());
    let (back, _) = eval_source("back.kin", &text).expect("the import checks");
    assert!(back.skeletons[0].len() > n);
}
