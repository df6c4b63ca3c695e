//! `kinema lsp`: the language server. It speaks the Language Server Protocol 3.17 over
//! stdio (`lsp-server` for the JSON-RPC connection, `lsp-types` for the messages), one
//! thread for the protocol and one worker for the work.
//!
//! | file | holds |
//! | --- | --- |
//! | `server.rs` | the handshake, the protocol thread, edits, cancellation |
//! | `worker.rs` | the worker: checking, publishing, answering, the panic guard |
//! | `handlers.rs` | requests by method |
//! | `capabilities.rs` | what the server offers |
//! | `transport.rs` | stdio framing with bounds on headers and bodies |
//! | `documents.rs` | open documents and incremental sync |
//! | `position.rs` | positions in UTF-8 or UTF-16 columns to byte offsets and back |
//! | `analysis.rs` | one document checked with what it imports, its index of names |
//! | `diagnostics.rs` | the checker's diagnostics as the protocol's |
//! | `hover.rs`, `navigate.rs`, `rename.rs` | hover, definition and references, rename |
//! | `context.rs`, `completion.rs`, `keywords.rs` | completion by the cursor's context |
//! | `outline.rs`, `tokens.rs`, `format.rs`, `actions.rs` | symbols and folding, semantic tokens and inlay hints, formatting, quick fixes |
//!
//! Names, definitions and references come from [`crate::lang::index`], built from the
//! syntax trees and the checker's program.

pub mod actions;
pub mod analysis;
pub mod capabilities;
pub mod completion;
pub mod context;
pub mod diagnostics;
pub mod documents;
pub mod format;
pub mod handlers;
pub mod hover;
pub mod navigate;
pub mod outline;
pub mod position;
pub mod rename;
pub mod server;
pub mod tokens;
pub mod transport;
pub mod worker;

pub use server::run;

/// Runs the server over stdin and stdout until the client exits; errors go to stderr.
#[must_use]
pub fn run_stdio() -> std::process::ExitCode {
    let (conn, io) = transport::stdio();
    let outcome = run(&conn);
    drop(conn);
    let joined = io.join();
    match (outcome, joined) {
        (Ok(()), Ok(())) => std::process::ExitCode::SUCCESS,
        // The transport's error first: it says why input stopped, where the server only
        // sees its channel close.
        (_, Err(e)) => {
            eprintln!("kinema lsp: {e}");
            std::process::ExitCode::FAILURE
        }
        (Err(e), _) => {
            eprintln!("kinema lsp: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
