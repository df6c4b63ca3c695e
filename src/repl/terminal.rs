//! The thin terminal layer: a rustyline editor whose helper owns the [`ReplState`] and asks it
//! for completions, hints, highlighting and whether an entry is complete.

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use rustyline::completion::{Completer, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::Hinter;
use rustyline::history::DefaultHistory;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{CompletionType, Config, Context, EditMode, Editor, Helper};

use super::diag::RenderStyle;
use super::highlight::highlight;
use super::input::is_complete;
use super::state::ReplState;

/// The rustyline helper: completion, hints, highlighting and validation, all from the state.
pub struct KinemaHelper {
    /// The session.
    pub state: ReplState,
    colour: bool,
}

impl Helper for KinemaHelper {}

impl Completer for KinemaHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let (start, words) = self.state.complete(line, pos);
        Ok((
            start,
            words
                .into_iter()
                .map(|w| Pair {
                    display: w.clone(),
                    replacement: w,
                })
                .collect(),
        ))
    }
}

impl Hinter for KinemaHelper {
    type Hint = String;

    fn hint(&self, line: &str, pos: usize, ctx: &Context<'_>) -> Option<String> {
        self.state.hint(line, pos).or_else(|| {
            // Otherwise the rest of the latest history entry that starts with the line.
            if line.is_empty() || pos < line.len() {
                return None;
            }
            let history = ctx.history();
            let mut i = history.len();
            while i > 0 {
                i -= 1;
                if let Ok(Some(entry)) =
                    history.get(i, rustyline::history::SearchDirection::Reverse)
                    && entry.entry.starts_with(line)
                    && entry.entry.len() > line.len()
                {
                    return entry.entry.get(line.len()..).map(str::to_string);
                }
            }
            None
        })
    }
}

impl Highlighter for KinemaHelper {
    fn highlight<'l>(&self, line: &'l str, _pos: usize) -> Cow<'l, str> {
        if !self.colour {
            return Cow::Borrowed(line);
        }
        let names = self.state.scope_names();
        Cow::Owned(highlight(line, &|n| names.contains(n)))
    }

    fn highlight_hint<'h>(&self, hint: &'h str) -> Cow<'h, str> {
        if self.colour {
            Cow::Owned(format!("\x1b[2m{hint}\x1b[0m"))
        } else {
            Cow::Borrowed(hint)
        }
    }

    fn highlight_char(&self, _line: &str, _pos: usize, _kind: CmdKind) -> bool {
        self.colour
    }
}

impl Validator for KinemaHelper {
    fn validate(&self, ctx: &mut ValidationContext<'_>) -> rustyline::Result<ValidationResult> {
        Ok(if is_complete(ctx.input()) {
            ValidationResult::Valid(None)
        } else {
            ValidationResult::Incomplete
        })
    }
}

/// Where the history is kept: `<data dir>/kinema/history.txt` (`~/.local/share` on Linux),
/// or `KINEMA_HISTORY` when set.
#[must_use]
pub fn history_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("KINEMA_HISTORY") {
        return Some(PathBuf::from(p));
    }
    dirs::data_dir().map(|d| d.join("kinema").join("history.txt"))
}

/// Most lines in a row that are not UTF-8 before the session ends.
const MAX_NOT_TEXT: usize = 100;

/// Runs the interactive REPL on the terminal, loading `file` first when given; scripts may
/// also read the `allowed` folders (`--allow-path`, `KINEMA_PATH`). Returns the
/// process exit code: 0 when the user leaves (Ctrl-D or `:quit`), 2 when the terminal
/// cannot be used. Errors inside the session never end it.
///
/// The session's life in order: the terminal, the state (with Ctrl-C and the style), the
/// file, the history, the loop over the editor's outcomes, the history saved.
#[must_use]
pub fn run_interactive(file: Option<&Path>, allowed: Vec<PathBuf>) -> ExitCode {
    // The REPL prints diagnostics on stdout: colour, width and ASCII art follow it.
    let style = crate::lang::style::Style::for_stdout();
    let Some(mut editor) = open_editor() else {
        return ExitCode::from(2);
    };
    let mut state = ReplState::with_allowed(allowed);
    let interrupt = install_interrupt(&mut state);
    state.set_style(RenderStyle {
        colour: style.colour,
        width: style.width,
        ascii: style.ascii,
    });
    println!(
        "kinema {} REPL: `:help` lists the commands, Ctrl-D leaves",
        env!("CARGO_PKG_VERSION")
    );
    if let Some(path) = file {
        let _running = interrupt.as_ref().map(super::interrupt::Interrupt::command);
        match state.load(path) {
            Ok(text) => println!("{text}"),
            Err(text) => print!("{text}"),
        }
    }
    let colour = style.colour;
    editor.set_helper(Some(KinemaHelper { state, colour }));
    let history = history_path();
    if let Some(h) = &history {
        let _ = editor.load_history(h);
    }
    // Lines in a row that were not UTF-8: one is reported and skipped; an input that is
    // nothing but such bytes (a binary file on stdin) ends the session.
    let mut not_text = 0;
    loop {
        let prompt = editor
            .helper()
            .map_or_else(|| "kinema> ".to_string(), |h| h.state.prompt());
        match editor.readline(&prompt) {
            Ok(entry) => {
                not_text = 0;
                if !entry.trim().is_empty() {
                    let _ = editor.add_history_entry(entry.as_str());
                }
                let Some(helper) = editor.helper_mut() else {
                    break;
                };
                if run_entry(helper, &entry, interrupt.as_ref()) {
                    break;
                }
            }
            Err(ReadlineError::Interrupted) => {
                if let Some(h) = editor.helper_mut() {
                    h.state.cancel_pending();
                }
                println!("^C (line cancelled; Ctrl-D leaves)");
            }
            Err(ReadlineError::Eof) => break,
            Err(ReadlineError::Io(e)) if e.kind() == std::io::ErrorKind::InvalidData => {
                not_text += 1;
                if not_text > MAX_NOT_TEXT {
                    eprintln!("error: the input is not UTF-8 text; leaving");
                    break;
                }
                eprintln!("error: that line is not UTF-8 text; it was skipped");
            }
            Err(e) => {
                eprintln!("error: {e}");
                break;
            }
        }
    }
    if let Some(h) = &history {
        if let Some(dir) = h.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = editor.save_history(h);
    }
    ExitCode::SUCCESS
}

/// The line editor (Emacs keys, a list of completions, history added by the loop), or
/// `None` with the reason printed when the terminal cannot be used.
fn open_editor() -> Option<Editor<KinemaHelper, DefaultHistory>> {
    let config = Config::builder()
        .history_ignore_space(true)
        .completion_type(CompletionType::List)
        .edit_mode(EditMode::Emacs)
        .auto_add_history(false)
        .build();
    match Editor::with_config(config) {
        Ok(e) => Some(e),
        Err(e) => {
            eprintln!("error: cannot open the terminal: {e}");
            None
        }
    }
}

/// Ctrl-C while a command runs cancels it (see `interrupt.rs`); a session where it cannot
/// be installed runs on with a warning.
fn install_interrupt(state: &mut ReplState) -> Option<super::interrupt::Interrupt> {
    match super::interrupt::Interrupt::install() {
        Ok(i) => {
            state.set_cancel(i.cancel());
            Some(i)
        }
        Err(e) => {
            eprintln!("warning: Ctrl-C cannot stop commands in this session: {e}");
            None
        }
    }
}

/// Evaluates one entered line (Ctrl-C cancels it while it runs) and prints its output;
/// returns whether the line asked to leave.
fn run_entry(
    helper: &mut KinemaHelper,
    entry: &str,
    interrupt: Option<&super::interrupt::Interrupt>,
) -> bool {
    let running = interrupt.map(super::interrupt::Interrupt::command);
    let out = helper.state.eval_line(entry);
    drop(running);
    if out.needs_more {
        // The validator normally prevents this; drop the fragment.
        helper.state.cancel_pending();
    }
    if !out.text.is_empty() {
        if out.text.ends_with('\n') {
            print!("{}", out.text);
        } else {
            println!("{}", out.text);
        }
    }
    out.quit
}
