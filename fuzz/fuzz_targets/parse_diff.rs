//! Differential fuzzing of the two parsers: the hand-written recursive descent
//! (`kinema::lang::syntax::descent`, the fast path) must give the AST that pest gives, spans
//! included, or give up where pest fails. Run from the repository root:
//! `cargo +nightly fuzz run parse_diff` (see the README).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    kinema::lang::syntax::limits::on_big_stack(|| {
        let fast = kinema::lang::syntax::descent::parse(src);
        let pest = kinema::lang::syntax::parse_with_pest(src);
        match (fast, pest) {
            (Some(f), Ok(p)) => assert!(f == p, "the parsers build different trees"),
            (None, Err(_)) => {}
            (Some(_), Err(_)) => panic!("the fast path accepts what pest refuses"),
            (None, Ok(_)) => panic!("the fast path gives up on what pest parses"),
        }
    });
});
