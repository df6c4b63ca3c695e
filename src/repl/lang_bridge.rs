//! Where the REPL meets the language: evaluating the session's source into a model, reading a
//! `:set` value exactly as a pose block would, formatting saved scripts, and re-anchoring the
//! language's diagnostics on the typed entry.
//!
//! The session is a script: the loaded file (or a model written as source), then every
//! statement typed and accepted. A new statement is evaluated by evaluating that script with
//! the statement appended; IK solves and animation bakes go through a memoising backend, so
//! re-evaluating costs only the parse, check and FK of the script, not its solves.

use std::collections::HashMap;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Mutex;

use super::diag::{Shifted, render_diagnostic};
use super::session::Source;
use super::state::{CmdResult, Fail, ReplState};
use crate::lang::eval::backend::{Backend, BakeRequest, CoreBackend, SolveRequest};
use crate::lang::{Diagnostic, Diagnostics};
use crate::model::{BakedAnimation, Model, SolveSummary};
use crate::pose::Pose;

/// The name of the pose block a `:set` value is read in.
const VALUE_POSE: &str = "__repl_value";

/// The language's [`CoreBackend`] with a cache: the same request (same skeleton, start pose,
/// goals, keys) gives the same answer, so it is computed once per session.
#[derive(Debug, Default)]
pub struct MemoBackend {
    inner: CoreBackend,
    solves: Mutex<HashMap<u64, SolveResult>>,
    bakes: Mutex<HashMap<u64, Result<BakedAnimation, String>>>,
}

impl MemoBackend {
    /// An empty cache over a backend whose solves and bakes stop when `cancel` fires.
    #[must_use]
    pub fn with_cancel(cancel: crate::ik::Cancel) -> Self {
        Self {
            inner: CoreBackend::default().with_cancel(cancel),
            ..Self::default()
        }
    }

    /// The backend under the cache (with its cancel).
    #[must_use]
    pub fn core(&self) -> CoreBackend {
        self.inner.clone()
    }

    /// Whether an answer may be kept: not when the work was cancelled (a cancelled solve
    /// stops early, and asking again must solve again).
    fn keeps(&self) -> bool {
        !self.inner.cancel.is_cancelled()
    }
}

/// What a solve request answers (cached per request).
type SolveResult = Result<(Pose, SolveSummary), String>;

fn key(debug: &str) -> u64 {
    let mut h = DefaultHasher::new();
    debug.hash(&mut h);
    h.finish()
}

/// The answer cached in `cache` for the request printed as `debug`, or `compute`'s, cached;
/// a poisoned lock only loses the cache; an answer `keeps` refuses (cancelled work) is
/// not cached.
fn memo<T: Clone>(
    cache: &Mutex<HashMap<u64, T>>,
    debug: &str,
    compute: impl FnOnce() -> T,
    keeps: impl FnOnce() -> bool,
) -> T {
    let k = key(debug);
    if let Some(hit) = cache.lock().ok().and_then(|m| m.get(&k).cloned()) {
        return hit;
    }
    let out = compute();
    if !keeps() {
        return out;
    }
    if let Ok(mut m) = cache.lock() {
        if m.len() >= MEMO_LIMIT {
            m.clear();
        }
        m.insert(k, out.clone());
    }
    out
}

/// Most cached results kept per kind (the cache is cleared past it).
const MEMO_LIMIT: usize = 512;

impl Backend for MemoBackend {
    fn is_cancelled(&self) -> bool {
        self.inner.is_cancelled()
    }

    fn solve(&self, req: &SolveRequest<'_>) -> Result<(Pose, SolveSummary), String> {
        memo(
            &self.solves,
            &format!("{req:?}"),
            || self.inner.solve(req),
            || self.keeps(),
        )
    }

    fn bake(&self, req: &BakeRequest<'_>) -> Result<BakedAnimation, String> {
        memo(
            &self.bakes,
            &format!("{req:?}"),
            || self.inner.bake(req),
            || self.keeps(),
        )
    }
}

/// A `:set` value read by the language: a pose from rest with only that joint set, and the
/// rendered warnings about the value (a value outside a limit, say).
#[derive(Debug, Clone)]
pub struct JointSet {
    /// The pose from rest with the joint set.
    pub pose: Pose,
    /// Rendered warnings.
    pub warnings: Vec<String>,
}

impl ReplState {
    fn source_name(source: &Source) -> String {
        source
            .path
            .as_ref()
            .map_or_else(|| "<repl>".to_string(), |p| p.display().to_string())
    }

    fn eval_raw(&self, source: &Source) -> Result<(Model, Vec<Diagnostic>), Diagnostics> {
        crate::lang::eval_source_with(
            &Self::source_name(source),
            &source.text(),
            &*self.loader,
            &*self.memo,
        )
    }

    /// Renders diagnostics; those of the session's own file that point at or after byte
    /// `shift` are shown against `entry` (the typed text) instead of the whole script.
    fn render_lang<'a>(
        &self,
        items: impl IntoIterator<Item = &'a Diagnostic>,
        source: &Source,
        shift: Option<(usize, &str)>,
    ) -> Vec<String> {
        let name = Self::source_name(source);
        items
            .into_iter()
            .map(|d| {
                if let Some((shift, entry)) = shift
                    && d.file.name() == name
                {
                    let shifted = Shifted::new(d, shift, entry);
                    if shifted.has_labels() {
                        return render_diagnostic(&shifted, self.style);
                    }
                }
                render_diagnostic(d, self.style)
            })
            .collect()
    }

    /// Evaluates `source` into a model and its rendered warnings.
    pub(super) fn evaluate(&self, source: &Source) -> Result<(Model, Vec<String>), Fail> {
        match self.eval_raw(source) {
            Ok((model, warnings)) => Ok((model, self.render_lang(&warnings, source, None))),
            Err(d) => Err(Fail::Rendered(
                self.render_lang(&d.items, source, None).concat(),
            )),
        }
    }

    /// A language statement typed at the prompt: evaluated after the session's script; on
    /// success it becomes part of the session (undoable), and what it defined is listed.
    pub(super) fn statement(&mut self, entry: &str) -> CmdResult {
        let label = entry.trim().lines().next().unwrap_or("").to_string();
        self.change(&label, |this| {
            let mut source = this.doc.source.clone();
            source.typed.push(entry.to_string());
            let shift = source.text().len() - entry.len() - 1;
            let (model, warnings) = match this.eval_raw(&source) {
                Ok(ok) => ok,
                Err(d) => {
                    return Err(Fail::Rendered(
                        this.render_lang(&d.items, &source, Some((shift, entry)))
                            .concat(),
                    ));
                }
            };
            let old = std::mem::replace(&mut this.doc.model, model);
            this.doc.source = source.clone();
            let mut out = defined(&old, &this.doc.model);
            let new_skeleton = this
                .doc
                .model
                .skeletons
                .iter()
                .find(|s| old.find_skeleton(s.name()).is_none())
                .map(|s| (s.name().to_string(), s.len(), s.q_len()));
            this.doc.reconcile();
            if let Some((name, joints, dof)) = new_skeleton {
                this.make_current(&name);
                out.insert(
                    0,
                    format!(
                        "defined skeleton `{name}` ({}, {dof} DOF); it is now current",
                        crate::plural::count(joints, "joint")
                    ),
                );
            }
            this.bake_takes()?;
            let name = Self::source_name(&source);
            let mine: Vec<&Diagnostic> = warnings
                .iter()
                .filter(|w| w.file.name() == name && w.error.offset() >= shift)
                .collect();
            out.extend(
                this.render_lang(mine, &source, Some((shift, entry)))
                    .into_iter()
                    .map(|w| w.trim_end().to_string()),
            );
            if out.is_empty() {
                out.push("ok".into());
            }
            Ok(out.join("\n"))
        })
    }

    /// Makes the rest pose of skeleton `name` the current pose.
    fn make_current(&mut self, name: &str) {
        let model = &self.doc.model;
        if let Some(s) = model.skeleton_named(name) {
            self.doc.current = Some(super::session::Current {
                skeleton: name.to_string(),
                pose: Pose::rest(s),
                from: Some("rest".into()),
            });
            self.doc.targets.clear();
        }
    }

    /// Formats a script with the language's formatter (`None` if it does not parse).
    pub(super) fn format_source(&self, text: &str) -> Option<String> {
        crate::lang::format_source(text).ok()
    }

    /// Evaluates the session's script followed by `head`, the command's arguments `args`
    /// (typed at byte `args_at` of `entry`) and `tail`, with `backend` (and `prelude`, an
    /// item of the REPL's own, between the script and the statement): the language's own
    /// parser, checker and evaluator read the arguments, and their diagnostics are shown
    /// against the typed entry. Returns the model and the rendered warnings about the
    /// arguments (not the script's own).
    pub(super) fn eval_embedded(
        &self,
        (head, tail): (&str, &str),
        prelude: Option<&str>,
        entry: &str,
        (args, args_at): (&str, usize),
        backend: &dyn Backend,
    ) -> Result<(Model, Vec<String>), Fail> {
        let stmt = format!("{head}{args}{tail}");
        let mut source = self.doc.source.clone();
        source.typed.extend(prelude.map(str::to_string));
        source.typed.push(stmt.clone());
        let stmt_at = source.text().len() - stmt.len() - 1;
        let shift = stmt_at + head.len() - args_at;
        let result = crate::lang::eval_source_with(
            &Self::source_name(&source),
            &source.text(),
            &*self.loader,
            backend,
        );
        let (model, warnings) = match result {
            Ok(ok) => ok,
            Err(d) => {
                return Err(Fail::Rendered(
                    self.render_lang(&d.items, &source, Some((shift, entry)))
                        .concat(),
                ));
            }
        };
        let mine: Vec<&Diagnostic> = warnings
            .iter()
            .filter(|w| w.file.name() == Self::source_name(&source) && w.error.offset() >= stmt_at)
            .collect();
        let rendered = self.render_lang(mine, &source, Some((shift, entry)));
        Ok((model, rendered))
    }

    /// Reads the `:set` arguments `args` (`JOINT = VALUE`, typed at byte `args_at` of
    /// `entry`) as the body of a pose block on `skeleton`, from rest, after the session's
    /// script: the same parser, checker and evaluator as a script, so the same diagnostics.
    pub(super) fn joint_value(
        &self,
        skeleton: &str,
        entry: &str,
        args: &str,
        args_at: usize,
    ) -> Result<JointSet, Fail> {
        let head = format!("pose {VALUE_POSE} on {skeleton} from rest {{ ");
        let (model, warnings) =
            self.eval_embedded((&head, " }"), None, entry, (args, args_at), &*self.memo)?;
        let pose = model
            .find_pose(VALUE_POSE)
            .map(|p| p.pose.clone())
            .ok_or_else(|| {
                Fail::Rendered("error: the value did not evaluate to a pose\n".into())
            })?;
        Ok(JointSet { pose, warnings })
    }

    /// Bakes every take into the model's animations (replacing earlier bakes of takes) with
    /// the language: each take is written as the `animation` item `:save` writes for it
    /// (every joint in every key, linear), appended to the session's script and evaluated.
    /// So a saved session re-evaluates to the same frames as the session shows and exports.
    ///
    /// # Errors
    /// The language's diagnostics when a take cannot be baked (rendered).
    pub(super) fn bake_takes(&mut self) -> Result<(), Fail> {
        let takes = self.doc.takes.clone();
        self.doc
            .model
            .animations
            .retain(|a| !takes.iter().any(|t| t.name == a.name));
        let mut source = self.doc.source.clone();
        for take in &takes {
            if let Some(skeleton) = self.doc.model.skeleton_named(&take.skeleton)
                && !take.keys.is_empty()
            {
                source.typed.push(
                    super::save::animation_text(
                        &take.name,
                        skeleton,
                        take.fps,
                        &take.keys,
                        &take.balance,
                    )
                    .map_err(|e| Fail::Rendered(format!("error: {e}\n")))?,
                );
            }
        }
        if source.typed.len() == self.doc.source.typed.len() {
            return Ok(());
        }
        let (model, _) = self.evaluate(&source)?;
        for take in &takes {
            if let Some(baked) = model.find_animation(&take.name) {
                self.doc.model.animations.push(baked.clone());
            }
        }
        Ok(())
    }
}

/// One line for each pose and animation that `model` defines and `old` did not.
fn defined(old: &Model, model: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for p in &model.poses {
        if old.find_pose(&p.name).is_none() {
            out.push(format!(
                "defined pose `{}` (`:pose {}` makes it current)",
                p.name, p.name
            ));
        }
    }
    for a in &model.animations {
        if old.find_animation(&a.name).is_none() {
            out.push(format!(
                "defined animation `{}`: {} at {} fps",
                a.name,
                crate::plural::count(a.frames.len(), "frame"),
                a.fps
            ));
        }
    }
    out
}
