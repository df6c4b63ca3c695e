//! Checking: takes the syntax tree of a file (and of what it imports) and hands on a
//! [`program::Program`], every name resolved, every value in SI units, or the
//! diagnostics of every mistake found.
//!
//! The checker's driver: files and imports, namespaces, and the order of the passes.
//!
//! Items are checked in source order: a name must be declared before it is used, and an
//! `import` makes everything its file declares visible from that point on. Every
//! diagnostic of every file is collected; nothing stops at the first error.
//!
//! | file | checks |
//! | --- | --- |
//! | `expr.rs` | constant expressions, their dimensions, the "expect a ..." helpers |
//! | `call.rs` | the built-in functions (`sin`, `min`, ...): their one table and their calls |
//! | `skeleton.rs` | skeletons: joints, types, axes, limits |
//! | `fits.rs` | rests, poses and keys whose world transforms `eval` could not print nor `run` write |
//! | `pose.rs` | poses and solves: joint values by type, limit and gimbal-lock warnings |
//! | `goal.rs` | IK goals and `using METHOD(params)` against the one table of methods |
//! | `anim.rs` | animations: options, keys in time order, interpolations, IK and pin tracks |
//! | `anim_times.rs` | key times and sampled frames a glTF file holds (f32, from 0 s) |
//! | `anim_tracks.rs` | warnings on overlapping tracks and tracks outside the keys |
//! | `generate.rs` | `skeleton NAME = generate "FILE.rhai"` |
//! | `retarget.rs` | `animation NAME on S = retarget "FILE.bvh" (..)`: options, files, the keys |

mod anim;
mod anim_times;
mod anim_tracks;
mod balance;
mod call;
mod contact;
mod expr;
mod fits;
mod generate;
mod goal;
mod pose;
pub mod program;
mod retarget;
mod skeleton;
pub mod value;

/// The expression functions and their arity (`call.rs`), for the language reference.
#[cfg(test)]
pub(crate) use call::FUNCTIONS;
pub(crate) use generate::skeleton_def as built_skeleton_def;
pub(crate) use generate::with_masses;
pub(crate) use pose::REST as REST_POSE;

use foldhash::{HashMap, HashMapExt as _, HashSet, HashSetExt as _};
use std::path::{Path, PathBuf};

use crate::lang::ast::{Ident, Item, Span};
use crate::lang::check::expr::{Env, Sink, eval};
use crate::lang::check::program::{Origin, Program};
use crate::lang::check::value::Value;
use crate::lang::diag::LangError;
use crate::lang::report::{Diagnostic, Diagnostics, source_file};
use crate::lang::source::{Loader, normalize, resolve};
use crate::lang::suggest::did_you_mean;

/// Longest name file formats keep unchanged (CONVENTIONS.md).
pub(crate) const MAX_NAME_BYTES: usize = 63;

/// Checker state shared by all files of one run.
pub(crate) struct Checker<'l> {
    pub(crate) loader: &'l dyn Loader,
    pub(crate) program: Program,
    pub(crate) diags: Vec<Diagnostic>,
    pub(crate) lets: HashMap<String, Value>,
    pub(crate) let_origin: HashMap<String, Origin>,
    pub(crate) skeleton_names: HashMap<String, usize>,
    /// Skeletons whose generator failed (already reported; uses stay quiet).
    pub(crate) failed_skeletons: HashSet<String>,
    pub(crate) pose_names: HashMap<String, usize>,
    /// Poses and solves that did not parse (already reported; uses stay quiet).
    pub(crate) failed_poses: HashSet<String>,
    /// Constants that did not parse or whose value failed (already reported).
    pub(crate) failed_lets: HashSet<String>,
    /// An import failed (reported): what it declared is unknown, so unknown skeleton and
    /// pose names stay quiet from then on.
    pub(crate) failed_import: bool,
    pub(crate) anim_names: HashMap<String, usize>,
    /// The core skeleton of each program skeleton (by index), when it builds and its rest
    /// fits what the files hold (`fits.rs`); poses on the others are not computed.
    pub(crate) cores: Vec<Option<crate::skeleton::Skeleton>>,
    /// Each program pose (by index) as the evaluator will make it, when that is known
    /// without solving (not a solve, nor a pose from one) and it fits (`fits.rs`).
    pub(crate) static_poses: Vec<Option<crate::pose::Pose>>,
    loading: Vec<PathBuf>,
    loaded: HashSet<PathBuf>,
    /// What imports and generators may read: the main script's folder and the loader's
    /// allowed folders.
    pub(crate) scope: crate::files::ReadScope,
}

/// Checks `src` (named `path`, which anchors relative imports) and every file it
/// imports through `loader`.
pub(crate) fn check_program(path: &Path, src: &str, loader: &dyn Loader) -> (Program, Diagnostics) {
    let mut c = Checker {
        loader,
        program: Program::default(),
        diags: Vec::new(),
        lets: HashMap::new(),
        let_origin: HashMap::new(),
        skeleton_names: HashMap::new(),
        failed_skeletons: HashSet::new(),
        pose_names: HashMap::new(),
        failed_poses: HashSet::new(),
        failed_lets: HashSet::new(),
        failed_import: false,
        anim_names: HashMap::new(),
        cores: Vec::new(),
        static_poses: Vec::new(),
        loading: Vec::new(),
        loaded: HashSet::new(),
        scope: crate::files::ReadScope::for_script(path, loader.allowed_folders()),
    };
    let key = normalize(path);
    c.loaded.insert(key.clone());
    c.file(&key, src);
    let diags = Diagnostics {
        items: std::mem::take(&mut c.diags),
    };
    (c.program, diags)
}

impl Checker<'_> {
    /// Parses and checks one file; its diagnostics are appended in source order.
    fn file(&mut self, path: &Path, src: &str) {
        let file = self.program.files.len();
        let sf = source_file(&path.display().to_string(), src);
        self.program.files.push(sf.clone());
        let mut sink = Sink::default();
        let items = match crate::lang::syntax::parse(src) {
            Ok(ast) => ast.items,
            Err(e) => {
                // Every syntax error, and the items that parse are checked still; the
                // names broken items declare are poisoned: declared, but unknown.
                let r = crate::lang::syntax::recover::recover(src);
                if r.errors.is_empty() {
                    sink.errors.push(*e);
                }
                sink.errors.extend(r.errors);
                for (kind, name) in r.broken {
                    match kind {
                        "skeleton" => self.failed_skeletons.insert(name),
                        "pose" | "solve" => self.failed_poses.insert(name),
                        "let" => self.failed_lets.insert(name),
                        _ => false,
                    };
                }
                r.items
            }
        };
        self.loading.push(path.to_path_buf());
        for item in &items {
            self.item(item, file, path, &mut sink);
        }
        self.loading.pop();
        sink.errors.sort_by_key(LangError::offset);
        // Imported files' diagnostics were appended while checking; keep this file's
        // after them only when the import came first: insert in one batch here.
        self.diags.extend(
            sink.errors
                .into_iter()
                .map(|e| Diagnostic::new(e, sf.clone())),
        );
    }

    fn item(&mut self, item: &Item, file: usize, path: &Path, sink: &mut Sink) {
        match item {
            Item::Import(i) => self.import(&i.path, i.path_span, path, sink),
            Item::Let(l) => {
                if self.name_ok(&l.name, "constant", sink) {
                    let env = Env {
                        lets: &self.lets,
                        failed_lets: &self.failed_lets,
                        fps: None,
                    };
                    let v = eval(&l.value, &env, sink);
                    let origin = Origin {
                        file,
                        span: l.name.span,
                    };
                    if let Some(first) = self.let_origin.get(&l.name.name) {
                        sink.errors.push(dup("constant", &l.name, *first, file));
                    } else if let Ok(v) = v {
                        self.lets.insert(l.name.name.clone(), v);
                        self.let_origin.insert(l.name.name.clone(), origin);
                    } else {
                        // Reported already: its uses stay quiet.
                        self.failed_lets.insert(l.name.name.clone());
                    }
                }
            }
            Item::Skeleton(s) => self.skeleton(s, file, sink),
            Item::Generate(g) => self.generated(g, file, path, sink),
            Item::Pose(p) => self.pose(p, file, sink),
            Item::Solve(s) => self.solve(s, file, sink),
            Item::Animation(a) => self.animation(a, file, path, sink),
        }
    }

    fn import(&mut self, rel: &str, span: Span, from: &Path, sink: &mut Sink) {
        let target = resolve(from, rel);
        if let Some(pos) = self.loading.iter().position(|p| *p == target) {
            let mut chain: Vec<String> = self.loading[pos..]
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            chain.push(target.display().to_string());
            sink.errors.push(LangError::ImportCycle {
                chain: chain.join(" -> "),
                span: span.into(),
            });
            return;
        }
        if !self.loaded.insert(target.clone()) {
            return; // Already imported (a diamond): its names are visible.
        }
        match self.loader.load(&target, &self.scope) {
            Ok(text) => self.file(&target, &text),
            Err(e) => {
                self.failed_import = true;
                sink.errors.push(LangError::import(rel, &e, span));
            }
        }
    }

    /// Checks a declared name's length; false when it is unusable.
    pub(crate) fn name_ok(&self, id: &Ident, _kind: &str, sink: &mut Sink) -> bool {
        if id.name.len() > MAX_NAME_BYTES {
            sink.errors.push(LangError::Name {
                name: id.name.clone(),
                len: id.name.len(),
                span: id.span.into(),
            });
            return false;
        }
        true
    }

    /// Resolves a skeleton name.
    pub(crate) fn find_skeleton(&self, id: &Ident, sink: &mut Sink) -> Option<usize> {
        let err = |name, span, help| LangError::UnknownSkeleton { name, span, help };
        self.find_named(&self.skeleton_names, &self.failed_skeletons, id, err, sink)
    }

    /// Resolves a pose name (poses and solves share a namespace).
    pub(crate) fn find_pose(&self, id: &Ident, sink: &mut Sink) -> Option<usize> {
        let err = |name, span, help| LangError::UnknownPose { name, span, help };
        self.find_named(&self.pose_names, &self.failed_poses, id, err, sink)
    }

    /// Resolves `id` in `names`; quiet when it failed where it was declared (`failed`) or
    /// an import failed, else the error `unknown` makes, with the closest name.
    fn find_named(
        &self,
        names: &HashMap<String, usize>,
        failed: &HashSet<String>,
        id: &Ident,
        unknown: impl FnOnce(String, miette::SourceSpan, Option<String>) -> LangError,
        sink: &mut Sink,
    ) -> Option<usize> {
        if let Some(&i) = names.get(&id.name) {
            return Some(i);
        }
        if self.failed_import || failed.contains(&id.name) {
            return None;
        }
        let mut known: Vec<&str> = names.keys().map(String::as_str).collect();
        known.sort_unstable();
        let help = did_you_mean(&id.name, known);
        sink.errors
            .push(unknown(id.name.clone(), id.span.into(), help));
        None
    }

    /// A `kinema::duplicate_name` when `id` is taken among the items of `ns` (the first
    /// declaration labelled); true when it is free.
    pub(crate) fn claim(&self, ns: Namespace, id: &Ident, file: usize, sink: &mut Sink) -> bool {
        let p = &self.program;
        let (names, kind): (_, &'static str) = match ns {
            Namespace::Skeleton => (&self.skeleton_names, "skeleton"),
            Namespace::Pose => (&self.pose_names, "pose"),
            Namespace::Animation => (&self.anim_names, "animation"),
        };
        let Some(&i) = names.get(&id.name) else {
            return true;
        };
        let first = match ns {
            Namespace::Skeleton => p.skeletons[i].origin,
            Namespace::Pose => p.poses[i].origin,
            Namespace::Animation => p.animations[i].origin,
        };
        sink.errors.push(dup(kind, id, first, file));
        false
    }
}

/// The kinds of item whose names must be unique among their own kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Namespace {
    /// `skeleton NAME`.
    Skeleton,
    /// `pose NAME` and `solve NAME` (a solve declares a pose).
    Pose,
    /// `animation NAME`.
    Animation,
}

/// A duplicate-name diagnostic; the first declaration is labelled when it is in the
/// same file.
pub(crate) fn dup(kind: &'static str, id: &Ident, first: Origin, file: usize) -> LangError {
    LangError::DuplicateName {
        kind,
        name: id.name.clone(),
        span: id.span.into(),
        first: (first.file == file).then(|| first.span.into()),
    }
}
