//! Commands that read or write files: `:load`, `:reload`, `:save`, `:show`, `:export`.

use std::path::{Path, PathBuf};

use super::diag::{ReplError, did_you_mean, span};
use super::session::{Document, Source};
use super::state::{CmdLine, CmdResult, Fail, ReplState};
use crate::files::FileKind;
use crate::lang::emit::EmitError;
use crate::plural::count;
use crate::render::{RenderOptions, svg};

/// The path argument of a command: the rest of the line, trimmed, with optional quotes.
fn path_arg(args: &str, args_at: usize) -> Option<(PathBuf, usize, usize)> {
    let lead = args.len() - args.trim_start().len();
    let t = args.trim();
    if t.is_empty() {
        return None;
    }
    let unquoted = t
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(t);
    Some((
        PathBuf::from(unquoted),
        args_at + lead,
        args_at + lead + t.len(),
    ))
}

fn need_path(
    args: &str,
    args_at: usize,
    cmd: miette::SourceSpan,
    name: &str,
    example: &str,
) -> Result<(PathBuf, usize, usize), ReplError> {
    path_arg(args, args_at).ok_or_else(|| {
        ReplError::usage(
            format!("`{name}` needs a file"),
            cmd,
            Some(format!("e.g. `{name} {example}`")),
        )
    })
}

/// Refuses an output path whose extension names another kind than `kind`
/// ([`crate::files::output_kind`]), at the path.
fn wrong_kind(
    path: &Path,
    (name, kind, help): (&str, FileKind, &str),
    (start, end): (usize, usize),
) -> Result<(), ReplError> {
    crate::files::output_kind(path, name, kind)
        .map_err(|m| ReplError::usage(m, span(start, end), Some(help.to_owned())))
}

/// Writes `text` (of `what`: the command, the kind it writes and a help) to `path`
/// atomically, unless the session read that file (with `loaded_too`, the loaded script
/// counts as read) or the path's extension names another kind.
fn write_file(
    state: &ReplState,
    (path, text): (&Path, &str),
    what: (&str, FileKind, &str),
    (start, end): (usize, usize),
    loaded_too: bool,
) -> Result<(), ReplError> {
    let fail = |message: String| ReplError::Io {
        action: "cannot write",
        path: path.display().to_string(),
        message,
        span: span(start, end),
    };
    state
        .check_writable(path, loaded_too)
        .map_err(|e| fail(e.to_string()))?;
    wrong_kind(path, what, (start, end))?;
    crate::export::write_atomic(path, text.as_bytes()).map_err(|e| {
        fail(match e {
            crate::export::ExportError::Io { source, .. } => source.to_string(),
            other => other.to_string(),
        })
    })
}

impl ReplState {
    /// Loads a script as the session (an undoable change): evaluates it, makes its first
    /// skeleton current at rest, drops the typed statements and takes.
    ///
    /// # Errors
    /// The file cannot be read, or the script has errors (rendered against the file).
    pub fn load(&mut self, path: &Path) -> Result<String, String> {
        match self.load_path(path, 0, 0, &format!(":load {}", path.display())) {
            Ok(text) => Ok(text),
            Err(Fail::Rendered(t)) => Err(t),
            Err(Fail::Repl(e)) => Err(super::diag::render_against(e, "", self.style)),
        }
    }

    fn load_path(&mut self, path: &Path, start: usize, end: usize, label: &str) -> CmdResult {
        let kind = crate::files::accept(path, ":load", &[FileKind::Script, FileKind::Generator])
            .map_err(|message| ReplError::Usage {
                message,
                span: span(start, end),
                label: "this file".into(),
                help: Some("generate a `.kin` with `kinema import` for glTF and BVH files".into()),
            })?;
        let text = if kind == FileKind::Generator {
            // A generator runs once; the session holds the model it made, as `.kin` text.
            let model =
                crate::script::run_file(path, &Vec::new()).map_err(|e| ReplError::Failed {
                    message: e.render_plain(crate::lang::RENDER_WIDTH),
                    span: span(start, end),
                    label: "this generator".into(),
                })?;
            super::save::model_text(&model).map_err(|e| ReplError::Failed {
                message: e.to_string(),
                span: span(start, end),
                label: "this generator".into(),
            })?
        } else {
            crate::files::read_source(path).map_err(|e| ReplError::Io {
                action: "cannot read",
                path: path.display().to_string(),
                message: e.to_string(),
                span: span(start, end),
            })?
        };
        self.change(label, |this| {
            let source = Source {
                path: Some(path.to_path_buf()),
                base: text,
                typed: Vec::new(),
            };
            let (model, warnings) = this.evaluate(&source)?;
            this.doc = Document {
                model,
                source,
                take: this.doc.take.clone(),
                ..Document::default()
            };
            this.doc.reset_current();
            let mut out = format!("loaded {}: {}", path.display(), this.summary());
            for w in warnings {
                out.push('\n');
                out.push_str(w.trim_end());
            }
            Ok(out)
        })
    }

    pub(super) fn load_cmd(&mut self, entry: &str, args: &str, args_at: usize) -> CmdResult {
        let cmd = span(0, args_at);
        let (path, start, end) = need_path(args, args_at, cmd, ":load", "scripts/arm.kin")?;
        self.load_path(&path, start, end, entry)
    }

    pub(super) fn reload_cmd(&mut self, cmd: miette::SourceSpan) -> CmdResult {
        let Some(path) = self.doc.source.path.clone() else {
            return Err(ReplError::Usage {
                message: "no file to reload".into(),
                span: cmd,
                label: "nothing was loaded".into(),
                help: Some("`:load FILE` first".into()),
            }
            .into());
        };
        let text = crate::files::read_source(&path).map_err(|e| ReplError::Io {
            action: "cannot read",
            path: path.display().to_string(),
            message: e.to_string(),
            span: cmd,
        })?;
        self.change(":reload", |this| {
            let source = Source {
                path: Some(path.clone()),
                base: text,
                typed: this.doc.source.typed.clone(),
            };
            let (model, warnings) = this.evaluate(&source)?;
            this.doc.model = model;
            this.doc.source = source;
            this.doc.reconcile();
            this.bake_takes()?;
            let mut out = format!("reloaded {}: {}", path.display(), this.summary());
            for w in warnings {
                out.push('\n');
                out.push_str(w.trim_end());
            }
            Ok(out)
        })
    }

    /// One line: how many skeletons, poses and animations, and the current skeleton.
    pub(super) fn summary(&self) -> String {
        let m = &self.doc.model;
        let mut s = format!(
            "{}, {}, {}",
            count(m.skeletons.len(), "skeleton"),
            count(m.poses.len(), "pose"),
            count(m.animations.len(), "animation"),
        );
        if let Some((_, sk, _)) = self.doc.current() {
            s.push_str(&format!(
                "; current skeleton `{}` ({}, {} DOF)",
                sk.name(),
                count(sk.len(), "joint"),
                sk.q_len()
            ));
        }
        s
    }

    /// The session as a `.kin` script: the source (file and typed statements), then the
    /// working pose as `pose current` (or `current_2`, ... if taken) and every take as an
    /// animation with its keys. Formatted by the language's formatter.
    ///
    /// # Errors
    /// [`EmitError`] when a pose or key holds a number that is not finite.
    pub fn save_text(&self) -> Result<String, EmitError> {
        let mut text = self.doc.source.text();
        if !text.is_empty() && !text.ends_with("\n\n") {
            text.push('\n');
        }
        if let Some((_, skeleton, current)) = self.doc.current() {
            let name = self.current_pose_name();
            text.push_str("// the REPL's working pose\n");
            text.push_str(&super::save::pose_text(&name, skeleton, &current.pose)?);
        }
        for take in &self.doc.takes {
            let Some(skeleton) = self.doc.model.skeleton_named(&take.skeleton) else {
                continue;
            };
            text.push('\n');
            text.push_str(&super::save::animation_text(
                &take.name,
                skeleton,
                take.fps,
                &take.keys,
                &take.balance,
            )?);
        }
        Ok(self.format_source(&text).unwrap_or(text))
    }

    /// The name `:save` gives the working pose: `current`, or `current_N` if the script
    /// already has a pose of that name.
    #[must_use]
    pub fn current_pose_name(&self) -> String {
        let taken = |n: &str| self.doc.model.find_pose(n).is_some();
        if !taken("current") {
            return "current".into();
        }
        (2..)
            .map(|i| format!("current_{i}"))
            .find(|n| !taken(n))
            .unwrap_or_default()
    }

    pub(super) fn save_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (args, args_at, cmd) = (line.args, line.args_at, line.cmd);
        let (path, start, end) = need_path(args, args_at, cmd, ":save", "session.kin")?;
        let text = self.save_text().map_err(|e| ReplError::Failed {
            message: e.to_string(),
            span: cmd,
            label: "nothing was written".into(),
        })?;
        let help = "name the file `.kin`; `:export FILE` writes glTF (`.glb`, `.gltf`) and BVH";
        let what = (":save", FileKind::Script, help);
        write_file(self, (&path, &text), what, (start, end), false)?;
        Ok(format!(
            "wrote {} ({}; `:load` it and `:pose {}` to continue)",
            path.display(),
            count(text.lines().count(), "line"),
            self.current_pose_name()
        ))
    }

    /// The current pose as SVG, with the last IK targets marked.
    ///
    /// # Errors
    /// When the session has no skeleton.
    pub fn show_svg(&self) -> Result<String, String> {
        let (_, skeleton, current) = self.doc.current().ok_or("no skeleton in the session")?;
        let options = RenderOptions {
            targets: self.doc.targets.clone(),
            title: Some(match &current.from {
                Some(p) => format!("{}: {p}", skeleton.name()),
                None => format!("{}: working pose", skeleton.name()),
            }),
            ..RenderOptions::default()
        };
        Ok(svg(skeleton, &current.pose, &options))
    }

    pub(super) fn show_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (args, args_at, cmd) = (line.args, line.args_at, line.cmd);
        let (_, skeleton, _) = self.need_current(cmd)?;
        let summary = format!(
            "{}, {}",
            count(skeleton.len(), "joint"),
            count(skeleton.effectors().len(), "effector")
        );
        let text = self
            .show_svg()
            .map_err(|_| ReplError::NoSkeleton { span: cmd })?;
        let (path, start, end) = path_arg(args, args_at).unwrap_or((
            self.show_path.clone(),
            cmd.offset(),
            cmd.offset() + cmd.len(),
        ));
        let what = (
            ":show",
            FileKind::Svg,
            "name the file `.svg`, e.g. `:show pose.svg`",
        );
        write_file(self, (&path, &text), what, (start, end), true)?;
        Ok(format!(
            "wrote {}: front, side and top views ({summary}); open it in a browser, hover for names",
            path.display()
        ))
    }

    /// The session's model as `:export` writes it: the model with the working pose added as
    /// the pose `:save` names it (`current`), so `:export F` writes what `kinema run` writes
    /// from the saved script, and `--pose current` exports the working pose.
    #[must_use]
    pub fn export_model(&self) -> crate::model::Model {
        let mut model = self.doc.model.clone();
        if let Some((index, _, current)) = self.doc.current() {
            model.poses.push(crate::model::NamedPose {
                name: self.current_pose_name(),
                skeleton: index,
                pose: current.pose.clone(),
                solve: None,
            });
        }
        model
    }

    /// `:export FILE [--anim NAME] [--pose NAME] [--bake FPS]`: the CLI's `run -o` export
    /// (the same flags and the same function, [`crate::export::export_model`]).
    pub(super) fn export_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (args, args_at, cmd) = (line.args, line.args_at, line.cmd);
        self.need_current(cmd)?;
        let mut request = export_args(args, args_at, cmd)?;
        request.options.cancel = self.cancel.clone();
        let model = self.export_model();
        let written = crate::export::export_model(&model, &request.path, &request.options)
            .map_err(|e| ReplError::Failed {
                message: format!("nothing was written: {e}"),
                span: span(request.path_span.0, request.path_span.1),
                label: "this export".into(),
            })?;
        // How each exported animation's balance held, as `kinema run` reports it.
        let mut out = written.to_string();
        for a in &model.animations {
            if request
                .options
                .animation
                .as_ref()
                .is_none_or(|n| *n == a.name)
            {
                for l in super::take_balance::held_lines(a) {
                    out.push_str(&format!("\nanimation {}: {l}", a.name));
                }
            }
        }
        Ok(out)
    }
}

/// A parsed `:export` line.
struct ExportLine {
    path: PathBuf,
    path_span: (usize, usize),
    options: crate::export::ExportOptions,
}

/// Words of `args` with their byte ranges; `"..."` keeps spaces in one word.
fn words(args: &str, args_at: usize) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    let bytes = args.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let word = if bytes[i] == b'"' {
            let close = args[i + 1..].find('"').map_or(args.len(), |c| i + 1 + c);
            let w = args[i + 1..close].to_string();
            i = (close + 1).min(args.len());
            w
        } else {
            let end = args[i..]
                .find(char::is_whitespace)
                .map_or(args.len(), |e| i + e);
            let w = args[i..end].to_string();
            i = end;
            w
        };
        out.push((word, args_at + start, args_at + i));
    }
    out
}

/// What `:export` help shows when nothing more specific applies.
const EXPORT_EXAMPLE: &str = "e.g. `:export arm.glb`, `:export walk.bvh --anim take --bake 30`";

/// A usage error of `:export` at bytes `start..end`, with `help` or an example.
fn usage(message: String, start: usize, end: usize, help: Option<String>) -> ReplError {
    let help = help.or_else(|| Some(EXPORT_EXAMPLE.into()));
    ReplError::usage(message, span(start, end), help)
}

/// The rate of `--bake FPS`: frames per second from `MIN_FPS` to `MAX_FPS`.
fn bake_fps(value: &str, start: usize, end: usize) -> Result<f64, ReplError> {
    use crate::export::{FLAG_BAKE, MAX_FPS, fps_fits};
    value
        .parse::<f64>()
        .ok()
        .filter(|f| fps_fits(*f))
        .ok_or_else(|| {
            usage(
                format!("`--{FLAG_BAKE}` needs frames per second, got `{value}`"),
                start,
                end,
                Some(format!("e.g. `--{FLAG_BAKE} 30` (up to {MAX_FPS})")),
            )
        })
}

/// Parses `:export FILE [--anim NAME | --pose NAME] [--bake FPS]`.
fn export_args(
    args: &str,
    args_at: usize,
    cmd: miette::SourceSpan,
) -> Result<ExportLine, ReplError> {
    use crate::export::{FLAG_ANIM, FLAG_BAKE, FLAG_POSE};
    let mut path = None;
    let mut options = crate::export::ExportOptions::default();
    let mut it = words(args, args_at).into_iter();
    while let Some((word, start, end)) = it.next() {
        let Some(flag) = word.strip_prefix("--") else {
            if path.is_some() {
                return Err(usage("`:export` writes one file".into(), start, end, None));
            }
            path = Some((PathBuf::from(word), (start, end)));
            continue;
        };
        let (flag, inline) = match flag.split_once('=') {
            Some((f, v)) => (f.to_string(), Some(v.to_string())),
            None => (flag.to_string(), None),
        };
        if ![FLAG_ANIM, FLAG_POSE, FLAG_BAKE].contains(&flag.as_str()) {
            let known = [FLAG_ANIM, FLAG_POSE, FLAG_BAKE].map(|f| format!("--{f}"));
            return Err(usage(
                format!("`:export` has no flag `--{flag}`"),
                start,
                end,
                did_you_mean(&format!("--{flag}"), known.iter().map(String::as_str))
                    .or_else(|| Some(format!("flags: {}", known.join(", ")))),
            ));
        }
        let (value, v_start, v_end) = match inline {
            Some(v) => (v, start, end),
            None => it
                .next()
                .ok_or_else(|| usage(format!("`--{flag}` needs a value"), start, end, None))?,
        };
        match flag.as_str() {
            f if f == FLAG_ANIM => options.animation = Some(value),
            f if f == FLAG_POSE => options.pose = Some(value),
            _ => options.bake_fps = Some(bake_fps(&value, v_start, v_end)?),
        }
    }
    let (path, path_span) = path.ok_or_else(|| {
        ReplError::usage(
            "`:export` needs a file (.glb, .gltf or .bvh)".into(),
            cmd,
            Some(EXPORT_EXAMPLE.into()),
        )
    })?;
    if crate::export::Format::from_path(&path).is_none() {
        return Err(usage(
            format!("`{}`: the file's extension names no format", path.display()),
            path_span.0,
            path_span.1,
            Some("`.glb` (binary glTF), `.gltf` (+ `.bin`) or `.bvh`".into()),
        ));
    }
    Ok(ExportLine {
        path,
        path_span,
        options,
    })
}
