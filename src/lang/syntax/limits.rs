//! Resource limits that keep the parser and the passes safe on hostile input.
//!
//! Deep nesting is refused with a `kinema::nesting` diagnostic before pest sees the input,
//! and the recursive passes run on a thread with [`STACK_BYTES`] of stack, so a script
//! can never overflow the stack.

/// Deepest parenthesis nesting accepted (expressions, tuples, calls).
pub const MAX_PAREN_DEPTH: usize = 256;
/// Deepest brace nesting accepted: a joint chain as deep as the largest skeleton a Rhai
/// generator may build (100,000 joints) fits, so that whatever Kinema writes (an imported
/// or exported chain) it reads back. Every recursive pass runs on the [`STACK_BYTES`] worker
/// stack, measured to hold this depth with room to spare (tests/lang_deep_chain.rs).
pub const MAX_BRACE_DEPTH: usize = 120_000;
/// Longest run of unary minus signs accepted.
pub const MAX_UNARY_RUN: usize = 256;
/// Deepest expression tree accepted (a long `a + b + c ...` chain is deep too).
pub const MAX_EXPR_DEPTH: usize = 512;
/// Stack of the worker thread that parses, checks, formats and evaluates.
pub const STACK_BYTES: usize = 1 << 30;

/// Runs `f` on a thread with a [`STACK_BYTES`] stack (virtual memory: only the pages
/// used are committed), or on the current thread if no thread can be spawned.
pub fn on_big_stack<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    let mut slot = Some(f);
    let outcome = std::thread::scope(|scope| {
        let spawned = std::thread::Builder::new()
            .name("kinema-lang".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(scope, || slot.take().map(|f| f()));
        spawned.ok().map(|h| h.join())
    });
    match outcome {
        Some(Ok(Some(v))) => v,
        Some(Err(panic)) => std::panic::resume_unwind(panic),
        // Spawning failed, so the closure is still in `slot`: run it here.
        _ => match slot.take() {
            Some(f) => f(),
            None => unreachable!("the worker took the closure and returned nothing"),
        },
    }
}
