//! Fuzzes the whole language: parse, check, evaluate and format arbitrary input.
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
    let _ = kinema::lang::eval_source_with("fuzz.kin", src, &loader, &CoreBackend::default());
    if let Ok(formatted) = kinema::lang::format_source(src) {
        assert!(
            kinema::lang::parse_source("formatted.kin", &formatted).is_ok(),
            "formatted text must parse"
        );
    }
});
