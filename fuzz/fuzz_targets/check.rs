//! Fuzzes every command's path on a script: check, eval, fmt, render and export, with the
//! diagnostics rendered ([`kinema::cli::fuzz_paths::script`], also run as property tests in
//! `tests/fuzz_paths.rs`). Run from the repository root: `cargo +nightly fuzz run check`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(src) = std::str::from_utf8(data) {
        kinema::cli::fuzz_paths::script(src);
    }
});
