//! The interactive REPL (`kinema repl [FILE]`).
//!
//! The logic is a library type, [`ReplState`], independent of the terminal:
//! [`ReplState::eval_line`] takes what was typed and returns a [`ReplOutput`] (text with
//! diagnostics already rendered, whether more input is needed for an unclosed `{`, whether
//! the user asked to leave). Lines starting with `:` are commands (see [`commands::COMMANDS`]);
//! anything else is a Kinema statement evaluated in the session's model. The terminal layer
//! ([`run_interactive`]) is a thin rustyline editor over it.
//!
//! | file | holds |
//! | --- | --- |
//! | `state.rs` | [`ReplState`], [`ReplOutput`], command dispatch, undoable changes |
//! | `session.rs` | the undoable document: model, source, working pose, takes |
//! | `commands.rs` | the command table (`:help`, completion, hints) |
//! | `edit.rs`, `files.rs`, `ik.rs`, `balance.rs`, `rhai_eval.rs` | the commands |
//! | `take_balance.rs` | `:balance over .. during ..`: balance along time in the current animation |
//! | `inspect.rs` | `:joints`, `:coords`, `:fk` text |
//! | `save.rs` | model and pose as `.kin` source (`:save`) |
//! | `bake.rs` | blending two poses (linear, slerp) |
//! | `lang_bridge.rs` | evaluating statements and `:set` values with the language |
//! | `args.rs` | command arguments: lengths, times, vectors |
//! | `input.rs`, `highlight.rs`, `complete.rs` | lexing, colours, completion |
//! | `diag.rs` | the REPL's miette diagnostics and their rendering |
//! | `history.rs` | the undo stack |
//! | `terminal.rs` | rustyline: history file, completion, hints, highlighting, validation |
//! | `interrupt.rs` | Ctrl-C while a command runs: a SIGINT handler that cancels it |

pub mod args;
pub mod bake;
mod balance;
pub mod commands;
pub mod complete;
pub mod diag;
mod edit;
mod files;
pub mod highlight;
pub mod history;
mod ik;
pub mod input;
pub mod inspect;
pub mod interrupt;
mod lang_bridge;
mod rhai_eval;
pub mod save;
pub mod session;
mod state;
mod take_balance;
pub mod terminal;

pub use diag::{RenderStyle, ReplError};
pub use state::{Fail, ReplOutput, ReplState};
pub use terminal::{history_path, run_interactive};
