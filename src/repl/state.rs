//! [`ReplState`]: the REPL as a library type. `eval_line` takes what the user typed and
//! returns what to print; nothing here touches the terminal.

use std::path::PathBuf;

use super::commands::{self, COMMANDS};
use super::diag::{RenderStyle, ReplError, did_you_mean, one_of, render_against, span};
use super::history::UndoStack;
use super::input::is_complete;
use super::session::Document;
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// The diagnostic for an unknown command typed at `start..end`: the commands it is a prefix
/// of first (`:s`: `:set`, `:save`, `:show`), else the closest names.
fn unknown_command(name: &str, start: usize, end: usize) -> ReplError {
    let colon = if name.starts_with(':') {
        name.to_string()
    } else {
        format!(":{name}")
    };
    let prefixed = commands::with_prefix(&colon);
    let help = if prefixed.is_empty() {
        did_you_mean(&colon, COMMANDS.iter().map(|c| c.name))
    } else {
        one_of(&prefixed)
    };
    ReplError::UnknownCommand {
        name: name.to_string(),
        span: span(start, end),
        help: help.or_else(|| Some("`:help` lists the commands".into())),
    }
}

/// Whether `entry` is a bare `JOINT = VALUE` (or `JOINT.FIELD = VALUE`): the byte offset of
/// the joint name if so. The language's items all start with a keyword, so such a line is
/// never a statement.
fn bare_assignment(entry: &str) -> Option<usize> {
    let at = entry.len() - entry.trim_start().len();
    let body = &entry[at..];
    let name_end = body
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
        .unwrap_or(body.len());
    let name = &body[..name_end];
    let rest = body[name_end..].trim_start();
    let first = name.chars().next()?;
    let keyword = super::input::is_keyword(name);
    (!keyword
        && (first.is_ascii_alphabetic() || first == '_')
        && rest.starts_with('=')
        && !rest.starts_with("=="))
    .then_some(at)
}

/// The answer to a command stopped by Ctrl-C: what it was and that nothing changed.
fn cancelled_text(entry: &str) -> String {
    let what = entry.split_whitespace().next().unwrap_or("the command");
    format!("^C: `{what}` was cancelled; the session is as it was before it\n")
}

/// What one entry produced.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReplOutput {
    /// Text to print (may be empty); diagnostics are already rendered.
    pub text: String,
    /// Whether the entry failed (the session goes on either way).
    pub is_error: bool,
    /// Whether the input so far is incomplete (an unclosed `{`): nothing was evaluated, and
    /// the next line continues it.
    pub needs_more: bool,
    /// Whether the user asked to leave (`:quit`).
    pub quit: bool,
}

impl ReplOutput {
    fn ok(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            ..Self::default()
        }
    }
}

/// Why a command failed: a REPL diagnostic (rendered against the typed line) or text the
/// language layer already rendered against its own source.
#[derive(Debug, Clone, PartialEq)]
pub enum Fail {
    /// A REPL diagnostic with spans into the typed entry.
    Repl(ReplError),
    /// Already rendered diagnostics.
    Rendered(String),
}

impl From<ReplError> for Fail {
    fn from(e: ReplError) -> Self {
        Self::Repl(e)
    }
}

/// The result of a command: text to print, or a failure.
pub type CmdResult = Result<String, Fail>;

/// A typed command line as its handler reads it: the whole entry (for spans to its end), the
/// text after the command's name and the byte where that text starts, and the span of the
/// name itself (where "needs a skeleton" points). One value, so that every handler takes
/// the same argument instead of restating four.
#[derive(Debug, Clone, Copy)]
pub(super) struct CmdLine<'a> {
    /// The whole entry as typed.
    pub(super) entry: &'a str,
    /// The text after the command's name.
    pub(super) args: &'a str,
    /// Where `args` starts in `entry`.
    pub(super) args_at: usize,
    /// The command's name.
    pub(super) cmd: miette::SourceSpan,
}

/// The state of one interactive session: the document (model, source, working pose, takes),
/// undo history, an incomplete multi-line entry, and how to render diagnostics.
///
/// ```no_run
/// use kinema::repl::ReplState;
/// let mut repl = ReplState::new();
/// let out = repl.eval_line(":hepl");
/// assert!(out.is_error && out.text.contains("did you mean `:help`?"));
/// assert!(repl.eval_line(":help").text.contains(":ik EFFECTOR"));
/// ```
#[derive(Debug, Clone)]
pub struct ReplState {
    pub(super) doc: Document,
    pub(super) undo: UndoStack<Document>,
    pending: String,
    pub(super) style: RenderStyle,
    /// Where `:show` writes when no file is given.
    pub(super) show_path: PathBuf,
    /// The language's backend with a cache of solves and bakes.
    pub(super) memo: std::sync::Arc<super::lang_bridge::MemoBackend>,
    /// Reads imports and runs (and remembers) `generate` scripts for the session.
    pub(super) loader: std::sync::Arc<crate::script::ScriptLoader>,
    /// What stops a running command's long work (Ctrl-C): solves, bakes, exports.
    pub(super) cancel: crate::ik::Cancel,
}

impl Default for ReplState {
    fn default() -> Self {
        Self::new()
    }
}

impl ReplState {
    /// An empty session (no skeleton yet), diagnostics without colour.
    #[must_use]
    pub fn new() -> Self {
        Self {
            doc: Document {
                take: "take".into(),
                ..Document::default()
            },
            undo: UndoStack::new(200),
            pending: String::new(),
            style: RenderStyle::default(),
            show_path: PathBuf::from("kinema-show.svg"),
            memo: std::sync::Arc::default(),
            loader: std::sync::Arc::default(),
            cancel: crate::ik::Cancel::never(),
        }
    }

    /// Makes every command's solves, bakes and exports stop when `cancel` fires (the
    /// terminal hands the flag its Ctrl-C handler sets); such a command then fails with
    /// "cancelled" and leaves the session as it was. Clears the cache of solves and bakes.
    pub fn set_cancel(&mut self, cancel: crate::ik::Cancel) {
        self.memo =
            std::sync::Arc::new(super::lang_bridge::MemoBackend::with_cancel(cancel.clone()));
        self.cancel = cancel;
    }

    /// An empty session whose scripts may also read from `folders` (`--allow-path`,
    /// `KINEMA_PATH`: see [`crate::files::allowed_folders`]).
    #[must_use]
    pub fn with_allowed(folders: Vec<PathBuf>) -> Self {
        Self {
            loader: std::sync::Arc::new(crate::script::ScriptLoader::with_allowed(folders)),
            ..Self::new()
        }
    }

    /// Refuses a write over a file the session read: an import or generator of its
    /// scripts, and with `loaded_too` the loaded script itself (which `:save` may replace
    /// with the session, but an SVG may not).
    ///
    /// # Errors
    /// `AlreadyExists`, naming the input.
    pub fn check_writable(&self, path: &std::path::Path, loaded_too: bool) -> std::io::Result<()> {
        self.loader.inputs().check_writable(path)?;
        if loaded_too
            && let Some(script) = &self.doc.source.path
            && let Some(id) = crate::files::FileId::of_path(path)
            && crate::files::FileId::of_path(script) == Some(id)
        {
            return Err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                format!(
                    "it is `{}`, the session's script; write the output to another file",
                    script.display()
                ),
            ));
        }
        Ok(())
    }

    /// A session over an existing model (built in code or by a generator); the model is
    /// written as source (skeletons and poses) so that typed statements can refer to it and
    /// `:save` reproduces it. The first skeleton is current, at rest.
    #[must_use]
    pub fn with_model(model: Model) -> Self {
        let mut s = Self::new();
        // A model holds finite numbers (the pose setters and the builder refuse others); a
        // comment says so if one got in.
        s.doc.source.base = super::save::model_text(&model)
            .unwrap_or_else(|e| format!("// the model cannot be written as source: {e}\n"));
        s.doc.model = model;
        s.doc.reset_current();
        s
    }

    /// Sets how diagnostics are rendered (colour in a terminal, width).
    pub fn set_style(&mut self, style: RenderStyle) {
        self.style = style;
    }

    /// Sets where `:show` without a file writes its SVG.
    pub fn set_show_path(&mut self, path: impl Into<PathBuf>) {
        self.show_path = path.into();
    }

    /// The session's model.
    #[must_use]
    pub fn model(&self) -> &Model {
        &self.doc.model
    }

    /// The current skeleton and working pose, if any.
    #[must_use]
    pub fn current(&self) -> Option<(&Skeleton, &Pose)> {
        self.doc.current().map(|(_, s, c)| (s, &c.pose))
    }

    /// The session's source text (the loaded file and the statements typed since).
    #[must_use]
    pub fn source_text(&self) -> String {
        self.doc.source.text()
    }

    /// Whether a multi-line entry is waiting for more lines.
    #[must_use]
    pub fn is_pending(&self) -> bool {
        !self.pending.is_empty()
    }

    /// Drops an incomplete multi-line entry (Ctrl-C).
    pub fn cancel_pending(&mut self) {
        self.pending.clear();
    }

    /// The prompt for the next line: the current skeleton's name, or `...` inside an open
    /// `{`.
    #[must_use]
    pub fn prompt(&self) -> String {
        if self.is_pending() {
            return "   ... ".into();
        }
        match self.doc.current() {
            Some((_, s, _)) => format!("{}> ", s.name()),
            None => "kinema> ".into(),
        }
    }

    /// Evaluates one line of input. A line that leaves a `{` open is buffered and answered
    /// with `needs_more`; the entry is evaluated when its braces close. `text` may also be a
    /// whole multi-line entry (what the terminal's validator hands over). Never panics and
    /// never ends the session on an error.
    pub fn eval_line(&mut self, line: &str) -> ReplOutput {
        if self.pending.is_empty() {
            self.pending = line.to_string();
        } else {
            self.pending.push('\n');
            self.pending.push_str(line);
        }
        if !is_complete(&self.pending) {
            return ReplOutput {
                needs_more: true,
                ..ReplOutput::default()
            };
        }
        let entry = std::mem::take(&mut self.pending);
        self.eval_entry(&entry)
    }

    fn eval_entry(&mut self, entry: &str) -> ReplOutput {
        let trimmed = entry.trim();
        if trimmed.is_empty() || trimmed.starts_with("//") && !trimmed.contains('\n') {
            return ReplOutput::default();
        }
        if trimmed == ":q!" || commands::find(trimmed).is_some_and(|c| c.name == ":quit") {
            return ReplOutput {
                quit: true,
                ..ReplOutput::default()
            };
        }
        let result = if trimmed.starts_with(':') {
            self.command(entry)
        } else if let Some(assignment) = bare_assignment(entry) {
            // `elbow = -20deg` is not an item of the language (items start with a keyword):
            // it can only mean `:set`.
            self.set_cmd(CmdLine {
                entry,
                args: entry,
                args_at: 0,
                cmd: span(assignment, assignment),
            })
        } else {
            self.statement(entry)
        };
        let result = if self.cancel.is_interrupted() {
            Err(Fail::Rendered(cancelled_text(trimmed)))
        } else {
            result
        };
        match result {
            Ok(text) => ReplOutput::ok(text),
            Err(Fail::Repl(e)) => ReplOutput {
                text: render_against(e, entry, self.style),
                is_error: true,
                ..ReplOutput::default()
            },
            Err(Fail::Rendered(text)) => ReplOutput {
                text,
                is_error: true,
                ..ReplOutput::default()
            },
        }
    }

    /// Runs `f` on the document; keeps the change (recorded for `:undo` as `label`) when it
    /// succeeds, and restores the document when it fails.
    pub(super) fn change(
        &mut self,
        label: &str,
        f: impl FnOnce(&mut Self) -> CmdResult,
    ) -> CmdResult {
        let before = self.doc.clone();
        match f(self) {
            // Ctrl-C: what the command computed may be partial (a solve stopped early).
            Ok(_) if self.cancel.is_interrupted() => {
                self.doc = before;
                Err(Fail::Rendered(cancelled_text(label)))
            }
            Ok(text) => {
                self.undo.record(label.trim(), before);
                Ok(text)
            }
            Err(e) => {
                self.doc = before;
                Err(e)
            }
        }
    }

    // Long: the dispatch of every `:command` of `commands.rs`'s table, one short arm each,
    // after the split of the entry into the command's name and its arguments.
    fn command(&mut self, entry: &str) -> CmdResult {
        let start = entry.len() - entry.trim_start().len();
        let body = &entry[start..];
        let name_len = body.find(char::is_whitespace).unwrap_or(body.len());
        let name = &body[..name_len];
        let args_at = start + name_len;
        let args = &entry[args_at..];
        let line = CmdLine {
            entry,
            args,
            args_at,
            cmd: span(start, args_at),
        };
        let no_args = |this: &Self| -> Result<(), ReplError> {
            if args.trim().is_empty() {
                Ok(())
            } else {
                let _ = this;
                Err(ReplError::Usage {
                    message: format!("`{name}` takes no arguments"),
                    span: span(
                        args_at + (args.len() - args.trim_start().len()),
                        entry.trim_end().len(),
                    ),
                    label: "unexpected".into(),
                    help: None,
                })
            }
        };
        let name = commands::find(name).map_or(name, |c| c.name);
        match name {
            ":help" => match args.trim() {
                "" => Ok(commands::help_text()),
                topic => match commands::find(topic) {
                    Some(c) => Ok(commands::help_for(c)),
                    None => {
                        let at = args_at + (args.len() - args.trim_start().len());
                        Err(unknown_command(topic, at, at + topic.len()).into())
                    }
                },
            },
            ":load" => self.load_cmd(entry, args, args_at),
            ":reload" => {
                no_args(self)?;
                self.reload_cmd(span(start, args_at))
            }
            ":joints" => {
                no_args(self)?;
                let (_, s, _) = self.need_current(span(start, args_at))?;
                Ok(super::inspect::joints_text(s))
            }
            ":coords" => {
                no_args(self)?;
                let (_, s, c) = self.need_current(span(start, args_at))?;
                Ok(super::inspect::q_text(s, &c.pose))
            }
            ":fk" => self.fk_cmd(line),
            ":set" => self.set_cmd(line),
            ":pose" => self.pose_cmd(line),
            ":anim" => self.anim_cmd(entry, args, args_at),
            ":key" => self.key_cmd(line),
            ":undo" => {
                no_args(self)?;
                Ok(match self.undo.undo(&mut self.doc) {
                    Some(label) => format!("undid `{label}`"),
                    None => "nothing to undo".into(),
                })
            }
            ":redo" => {
                no_args(self)?;
                Ok(match self.undo.redo(&mut self.doc) {
                    Some(label) => format!("redid `{label}`"),
                    None => "nothing to redo".into(),
                })
            }
            ":save" => self.save_cmd(line),
            ":show" => self.show_cmd(line),
            ":export" => self.export_cmd(line),
            ":rhai" => self.rhai_cmd(args, args_at),
            ":ik" => self.ik_cmd(line),
            ":compare" => self.compare_cmd(line),
            ":com" => self.com_cmd(line),
            ":balance" => self.balance_cmd(line),
            _ => Err(unknown_command(name, start, args_at).into()),
        }
    }

    /// The current skeleton and pose, or the `no skeleton` diagnostic at `at`.
    pub(super) fn need_current(
        &self,
        at: miette::SourceSpan,
    ) -> Result<
        (
            crate::model::SkeletonIndex,
            &Skeleton,
            &super::session::Current,
        ),
        ReplError,
    > {
        self.doc.current().ok_or(ReplError::NoSkeleton { span: at })
    }
}
