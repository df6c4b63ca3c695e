//! Ctrl-C while a REPL command runs.
//!
//! At the prompt rustyline reads the terminal in raw mode, so Ctrl-C is a key (it cancels
//! the line) and no signal is sent. While a command runs the terminal is back in its normal
//! mode, and Ctrl-C sends SIGINT: [`Interrupt`] catches it and sets the command's cancel
//! flag, which the solvers, bakes and exports poll ([`crate::ik::Cancel`]), so `:compare`
//! on a 60,000-joint chain returns to the prompt instead of ending the session. Outside a
//! command (a signal sent while the session is between two lines) SIGINT keeps its default
//! action and ends the process.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::ik::Cancel;

/// The SIGINT handler of a REPL session and the flag it sets.
#[derive(Debug, Clone)]
pub struct Interrupt {
    /// Set by SIGINT; cleared when a command starts.
    cancel: Arc<AtomicBool>,
    /// True between commands: SIGINT then takes its default action.
    idle: Arc<AtomicBool>,
}

impl Interrupt {
    /// Installs the handler (once per session).
    ///
    /// # Errors
    /// The OS refused the handler; the session then runs without Ctrl-C for commands.
    pub fn install() -> std::io::Result<Self> {
        let this = Self {
            cancel: Arc::new(AtomicBool::new(false)),
            idle: Arc::new(AtomicBool::new(true)),
        };
        let sigint = signal_hook::consts::SIGINT;
        signal_hook::flag::register_conditional_default(sigint, Arc::clone(&this.idle))?;
        signal_hook::flag::register(sigint, Arc::clone(&this.cancel))?;
        Ok(this)
    }

    /// The cancel every command of the session hands its long work.
    #[must_use]
    pub fn cancel(&self) -> Cancel {
        Cancel::never().with_flag(Arc::clone(&self.cancel))
    }

    /// A command starts: Ctrl-C from now on cancels it (until the guard is dropped).
    #[must_use]
    pub fn command(&self) -> CommandGuard<'_> {
        self.cancel.store(false, Ordering::SeqCst);
        self.idle.store(false, Ordering::SeqCst);
        CommandGuard(self)
    }
}

/// A command is running while this lives.
#[derive(Debug)]
pub struct CommandGuard<'a>(&'a Interrupt);

impl Drop for CommandGuard<'_> {
    fn drop(&mut self) {
        self.0.idle.store(true, Ordering::SeqCst);
    }
}
