//! The `kinema` command line: a thin shell over the library (see `kinema::cli`).

/// mimalloc rather than glibc's malloc: a script's syntax tree and model are many small
/// allocations, made and freed on the language's worker thread, and glibc's thread arenas
/// spend some 200 instructions on each (callgrind, `benches/lang.rs`: check+eval of the
/// 1 MB bench script is 1.5x faster). Build with `--no-default-features` for the system
/// allocator.
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    kinema::cli::main()
}
