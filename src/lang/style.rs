//! How diagnostics look where they are shown, by the usual conventions: colour on a
//! terminal and none in a pipe, `NO_COLOR` (no colour) and `CLICOLOR_FORCE` (colour even
//! in a pipe) honoured, the terminal's width, and ASCII art when `TERM=dumb`. The CLI and
//! the REPL both decide here; tests render [`Style::plain`].

use std::io::IsTerminal as _;

use miette::GraphicalTheme;

/// Width when the terminal's is unknown (a pipe, a file).
pub const DEFAULT_WIDTH: usize = 100;

/// How to draw diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// ANSI colours.
    pub colour: bool,
    /// Columns to wrap at.
    pub width: usize,
    /// ASCII box drawing instead of Unicode.
    pub ascii: bool,
}

/// What the decision reads from the environment, so that it can be tested.
#[derive(Clone, Debug, Default)]
pub struct Env {
    /// The output stream is a terminal.
    pub terminal: bool,
    /// `NO_COLOR`.
    pub no_color: Option<String>,
    /// `CLICOLOR_FORCE`.
    pub clicolor_force: Option<String>,
    /// `TERM`.
    pub term: Option<String>,
    /// The terminal's width in columns, when known.
    pub columns: Option<usize>,
}

impl Style {
    /// No colour, Unicode, `width` columns: the UI tests' rendering.
    #[must_use]
    pub fn plain(width: usize) -> Self {
        Self {
            colour: false,
            width,
            ascii: false,
        }
    }

    /// The style for `env`: `NO_COLOR` (non-empty) wins, then `CLICOLOR_FORCE` (non-empty,
    /// not `0`), then whether the stream is a terminal; `TERM=dumb` means ASCII and no
    /// colour unless forced.
    #[must_use]
    pub fn decide(env: &Env) -> Self {
        let set = |v: &Option<String>| v.as_deref().is_some_and(|s| !s.is_empty());
        let dumb = env.term.as_deref() == Some("dumb");
        let forced = set(&env.clicolor_force) && env.clicolor_force.as_deref() != Some("0");
        let colour = if set(&env.no_color) {
            false
        } else {
            forced || (env.terminal && !dumb)
        };
        Self {
            colour,
            width: env
                .columns
                .filter(|_| env.terminal)
                .unwrap_or(DEFAULT_WIDTH)
                .clamp(40, 400),
            ascii: dumb,
        }
    }

    /// The style for standard error as this process finds it.
    #[must_use]
    pub fn for_stderr() -> Self {
        Self::decide(&Env::read(std::io::stderr().is_terminal()))
    }

    /// The style for standard output (the REPL prints its diagnostics there).
    #[must_use]
    pub fn for_stdout() -> Self {
        Self::decide(&Env::read(std::io::stdout().is_terminal()))
    }

    /// miette's theme for this style.
    #[must_use]
    pub fn theme(&self) -> GraphicalTheme {
        match (self.ascii, self.colour) {
            (true, true) => GraphicalTheme {
                characters: miette::ThemeCharacters::ascii(),
                styles: miette::ThemeStyles::ansi(),
            },
            (true, false) => GraphicalTheme::none(),
            (false, true) => GraphicalTheme::unicode(),
            (false, false) => GraphicalTheme::unicode_nocolor(),
        }
    }
}

impl Env {
    /// Reads the variables; `terminal` says whether the stream shown on is one.
    #[must_use]
    pub fn read(terminal: bool) -> Self {
        let var = |k: &str| std::env::var(k).ok();
        Self {
            terminal,
            no_color: var("NO_COLOR"),
            clicolor_force: var("CLICOLOR_FORCE"),
            term: var("TERM"),
            columns: terminal_size::terminal_size().map(|(w, _)| usize::from(w.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(terminal: bool) -> Env {
        Env {
            terminal,
            term: Some("xterm-256color".to_owned()),
            columns: Some(132),
            ..Env::default()
        }
    }

    #[test]
    fn colour_on_a_terminal_none_in_a_pipe() {
        assert!(Style::decide(&env(true)).colour);
        assert_eq!(Style::decide(&env(true)).width, 132);
        let pipe = Style::decide(&env(false));
        assert!(!pipe.colour);
        assert_eq!(pipe.width, DEFAULT_WIDTH);
    }

    #[test]
    fn no_color_and_clicolor_force() {
        let mut e = env(true);
        e.no_color = Some("1".to_owned());
        assert!(!Style::decide(&e).colour);
        let mut e = env(false);
        e.clicolor_force = Some("1".to_owned());
        assert!(Style::decide(&e).colour);
        e.clicolor_force = Some("0".to_owned());
        assert!(!Style::decide(&e).colour);
        e.clicolor_force = Some("1".to_owned());
        e.no_color = Some("1".to_owned());
        assert!(!Style::decide(&e).colour, "NO_COLOR wins");
        e.no_color = Some(String::new());
        assert!(Style::decide(&e).colour, "an empty NO_COLOR is unset");
    }

    #[test]
    fn dumb_terminals_get_ascii_and_no_colour() {
        let mut e = env(true);
        e.term = Some("dumb".to_owned());
        let s = Style::decide(&e);
        assert!(s.ascii && !s.colour);
    }
}
