//! Fuzzes every command's path on a script: check, eval, fmt, render and export, with the
//! diagnostics rendered ([`kinema::fuzz::script`], also run as property tests in
//! `tests/fuzz_paths.rs`); then renders every diagnostic of the language as text, in colour
//! with ASCII art, and as JSON, so that a renderer crash is found too.
//! Run from the repository root: `cargo +nightly fuzz run check`.
#![no_main]

use kinema::lang::eval::backend::CoreBackend;
use kinema::lang::source::MemLoader;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    kinema::fuzz::script(src);
    let mut loader = MemLoader::new();
    loader.insert("other.kin", "let shared = 1\n");
    let diags = match kinema::lang::eval_source_with("fuzz.kin", src, &loader, &CoreBackend::default()) {
        Ok((_, warnings)) => warnings,
        Err(d) => d.items,
    };
    let _ = kinema::lang::render_diagnostics(&diags);
    let styled = kinema::lang::style::Style {
        colour: true,
        width: 60,
        ascii: true,
    };
    let _ = kinema::lang::report::render_styled(&diags, styled);
    let json = kinema::lang::report_json::json_lines(&diags);
    assert_eq!(json.lines().count(), diags.len(), "one JSON line per diagnostic");
});
