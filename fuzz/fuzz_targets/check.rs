//! Fuzzes the whole language: parse, check, evaluate and format arbitrary input, and render
//! every diagnostic produced (as text, in colour and ASCII, and as JSON), so a renderer
//! crash is found too.
//! Run from the repository root: `cargo +nightly fuzz run check` (see the README).
#![no_main]

use kinema::lang::eval::backend::CoreBackend;
use kinema::lang::source::MemLoader;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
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
    if let Ok(formatted) = kinema::lang::format_source(src) {
        assert!(
            kinema::lang::parse_source("formatted.kin", &formatted).is_ok(),
            "formatted text must parse"
        );
    }
});
