//! The `kinema` command line: a thin shell over the library (see `kinema::cli`).

fn main() -> std::process::ExitCode {
    kinema::cli::main()
}
