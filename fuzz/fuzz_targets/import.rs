//! Fuzzes `kinema import` on arbitrary bytes as BVH, glTF and GLB, then the `.kin` emission
//! and its check, with the diagnostics rendered ([`kinema::fuzz::model_file`],
//! also run as property tests in `tests/fuzz_paths.rs`). Run from the repository root:
//! `cargo +nightly fuzz run import`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    kinema::fuzz::model_file(data);
});
