//! Live preview: `kinema preview` serves a page that draws the script's exported character
//! with three.js and reloads it on save; `kinema run --watch` rewrites an output file on
//! every save. Both rebuild through [`build::build`] (check, evaluate, export in memory) and
//! wait for changes with [`watch::Watcher`].
//!
//! A presentation layer beside `repl`: it uses `lang` (check and evaluate), `export` (the
//! same `.glb` bytes `run -o x.glb` writes) and `script` (Rhai generators a script runs),
//! never the CLI.
//!
//! - [`build`](mod@build): one rebuild and the files it read (what to watch next).
//! - [`scene`]: the JSON the page needs beside the `.glb`: poses, animations, markers.
//! - [`diag_json`]: diagnostics as JSON (code, message, `line:col`).
//! - [`watch`]: debounced file watching with `notify`.
//! - [`run_watch`](mod@run_watch): the `run --watch` loop.
//! - [`http`]: a minimal HTTP/1.1 request reader and response writer over `std::net`.
//! - [`assets`]: the page and the vendored three.js, embedded in the binary.
//! - [`server`]: routes, the `Host` check and server-sent events.
//! - `browser.rs`: [`open_in_browser`] for `--open`.

pub mod assets;
mod browser;
pub mod build;
pub mod diag_json;
pub mod http;
pub mod run_watch;
pub mod scene;
pub mod server;
pub mod watch;

pub use browser::{BROWSER_OPENER, open_in_browser};
pub use build::{Build, build};
pub use run_watch::{RebuildLine, run_watch};
pub use server::{Preview, PreviewOptions};
pub use watch::Watcher;
