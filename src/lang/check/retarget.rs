//! Checking `animation A on S = retarget "FILE" (name: value, ...)`: each option a row of
//! the one table ([`crate::retarget::RETARGET_OPTIONS`] and [`crate::anim::CONTACT_PARAMS`],
//! which `kinema retarget`'s flags read too), given once, of its kind; then the motion file
//! is read through the loader (confined like an import, relative to this file), the map file
//! likewise, and the motion is moved onto the skeleton ([`crate::retarget::retarget`]): the
//! keys of the animation are the result's frames, one linear key per frame, so that the
//! body can pin and solve on top of them and `kinema run` samples exactly what
//! `kinema retarget` writes.
//!
//! The retarget runs while checking (as `generate` does): a file that cannot be read or
//! moved is a diagnostic of `kinema check`, at the string that names it.

use std::path::Path;

use crate::lang::ast::{Expr, ExprKind, Ident, InterpMode, Retarget, RetargetValue, Span};
use crate::lang::check::contact::contact_params;
use crate::lang::check::expr::{Env, Poison, Sink, V, scalar};
use crate::lang::check::goal::{positive, table_params};
use crate::lang::check::program::{KeyDef, KeyValueDef, SkeletonDef};
use crate::lang::check::{Checker, Origin};
use crate::lang::diag::LangError;
use crate::lang::source::{MotionRead, resolve};
use crate::lang::suggest::did_you_mean_then;
use crate::retarget::{
    JointMap, RetargetOptionKind, RetargetOptions, option_list, option_names, option_spec,
};
use crate::skeleton::{JointId, Skeleton};

/// The keys and rate of a retargeted animation.
pub(crate) struct RetargetedKeys {
    /// One linear key per frame of the result.
    pub(crate) keys: Vec<KeyDef>,
    /// The source's sampling rate (frames per second).
    pub(crate) fps: f64,
}

/// The options as checked: the values, and where the map file is written.
struct Checked {
    options: RetargetOptions,
    /// The map file as written and its span.
    map: Option<(String, Span)>,
}

impl Checker<'_> {
    /// The keys of `= retarget "FILE" (..)` on program skeleton `si`, written in `from`
    /// (file index `file`); `None` after reporting why there are none. The steps: the
    /// options, the target skeleton, the motion file, the map file, the retarget, the keys.
    pub(crate) fn retargeted(
        &self,
        r: &Retarget,
        si: usize,
        file: usize,
        from: &Path,
        sink: &mut Sink,
    ) -> Option<RetargetedKeys> {
        let env = Env {
            lets: &self.lets,
            failed_lets: &self.failed_lets,
            fps: None,
        };
        let checked = options(r, from, &env, sink).ok()?;
        // The checker built this skeleton's definition: the core refuses it only where the
        // evaluator reports it too.
        let sdef = &self.program.skeletons[si];
        let target = crate::lang::eval::build_skeleton(sdef).ok()?;
        let o = &checked.options;
        let read = MotionRead {
            anim: o.anim.clone(),
            scale: o.scale,
            z_up: o.z_up,
        };
        let motion = self
            .loader
            .read_motion(&resolve(from, &r.path), &read, &self.scope)
            .map_err(|e| {
                let err = retarget_error(&r.path, e.message, r.path_span, "this file", e.help);
                sink.errors.push(err);
            })
            .ok()?;
        let explicit = match (&o.map, &checked.map) {
            (Some(path), Some((rel, span))) => {
                self.map_file(path, (rel, *span), (&motion.skeleton, &target), sink)?
            }
            _ => Vec::new(),
        };
        let map = JointMap::by_names(&motion.skeleton, &target, &explicit);
        let done = crate::retarget::retarget(
            &motion.skeleton,
            &motion.times,
            &motion.frames,
            motion.fps,
            &target,
            &map,
            &o.contacts,
        )
        .map_err(|e| {
            sink.errors.push(retarget_error(
                &r.path,
                format!("onto skeleton `{}`: {e}", target.name()),
                r.path_span,
                "this motion",
                Some(
                    "name the feet `l_ankle`/`r_ankle` (or `LeftFoot`, `foot.L`), or map the joints with `map: \"FILE.toml\"`"
                        .to_owned(),
                ),
            ));
        })
        .ok()?;
        let origin = Origin {
            file,
            span: r.path_span,
        };
        Some(RetargetedKeys {
            keys: keys_of(&done.baked, si, &target, sdef, origin),
            fps: done.baked.fps,
        })
    }

    /// The explicit pairs of the map file at `path` (written `rel` at `span`) between the
    /// skeletons `(source, target)`; `None` after reporting why it cannot be read or parsed.
    fn map_file(
        &self,
        path: &Path,
        (rel, span): (&str, Span),
        (source, target): (&Skeleton, &Skeleton),
        sink: &mut Sink,
    ) -> Option<Vec<(JointId, JointId)>> {
        let text = self
            .loader
            .load(path, &self.scope)
            .map_err(|e| {
                let help = crate::files::OutsideScope::is(&e)
                    .then(|| crate::files::ALLOW_PATH_HELP.to_owned())
                    .or_else(|| Some("map file paths are relative to the script".to_owned()));
                let message = format!("cannot read the map file: {e}");
                sink.errors
                    .push(retarget_error(rel, message, span, "this map file", help));
            })
            .ok()?;
        JointMap::parse_map(&text, source, target)
            .map_err(|e| {
                let help = "a map file holds `target_joint = \"source_joint\"` lines".to_owned();
                sink.errors.push(retarget_error(
                    rel,
                    e.to_string(),
                    span,
                    "this map file",
                    Some(help),
                ));
            })
            .ok()
    }
}

/// `kinema::retarget` at `span`, naming the file `path`.
fn retarget_error(
    path: &str,
    message: String,
    span: Span,
    label: &'static str,
    help: Option<String>,
) -> LangError {
    LangError::Retarget {
        path: path.to_owned(),
        message,
        label,
        span: span.into(),
        help,
    }
}

/// The retarget's frames `baked` on `target` as the program's keys of skeleton `si`
/// (definition `sdef`): one linear key per frame, every value at `origin`.
fn keys_of(
    baked: &crate::anim::Baked,
    si: usize,
    target: &Skeleton,
    sdef: &SkeletonDef,
    origin: Origin,
) -> Vec<KeyDef> {
    let frames: Vec<(f64, &crate::pose::Pose)> =
        baked.times.iter().copied().zip(&baked.frames).collect();
    let joints: Vec<_> = target.joint_ids().collect();
    let def = crate::lang::emit::keyed_animation(
        "",
        si,
        target,
        Some(baked.fps),
        &frames,
        InterpMode::Linear,
        &joints,
    );
    // `keyed_animation` numbers joints as the core does; the program numbers them as
    // declared, effectors among them.
    let index: Vec<Option<usize>> = target
        .joints()
        .iter()
        .map(|j| sdef.find(j.name()))
        .collect();
    def.keys
        .into_iter()
        .map(|mut k| {
            if let KeyValueDef::Partial(values) = &mut k.value {
                values.retain_mut(|v| {
                    v.origin = origin;
                    index
                        .get(v.joint)
                        .copied()
                        .flatten()
                        .map(|i| v.joint = i)
                        .is_some()
                });
            }
            KeyDef { origin, ..k }
        })
        .collect()
}

/// The options of `r` over the table's defaults, every bad one reported.
fn options(r: &Retarget, from: &Path, env: &Env<'_>, sink: &mut Sink) -> V<Checked> {
    let mut out = Checked {
        options: RetargetOptions::default(),
        map: None,
    };
    let mut contacts: Vec<(Ident, Expr)> = Vec::new();
    let checked = table_params(
        &r.options,
        sink,
        |name| {
            if option_names().any(|n| n == name.name) {
                Ok(name)
            } else {
                Err(unknown_option(name))
            }
        },
        |name, value, sink| {
            if option_spec(&name.name).is_some() {
                return set(name, value, from, env, &mut out, sink);
            }
            // A contact parameter: checked by its own table below.
            match value {
                RetargetValue::Expr(e) => {
                    contacts.push((name.clone(), e.clone()));
                    Ok(())
                }
                RetargetValue::Text(..) => {
                    mismatch(name, value, "a number with its unit (`2cm`)", sink);
                    Err(Poison)
                }
            }
        },
    );
    let mut bad = checked.is_err();
    if !contacts.is_empty() {
        match contact_params(&contacts, env, sink) {
            Ok(p) => out.options.contacts = p,
            Err(Poison) => bad = true,
        }
    }
    if bad { Err(Poison) } else { Ok(out) }
}

/// `kinema::unknown_option` with the nearest name and the list.
fn unknown_option(name: &Ident) -> LangError {
    let help = did_you_mean_then(
        &name.name,
        option_names(),
        format!("`retarget` takes: {}", option_list()),
    );
    LangError::UnknownRetargetOption {
        name: name.name.clone(),
        span: name.span.into(),
        help: Some(help),
    }
}

/// Sets retargeting's own option `name` (a row of the table) to `value` in `out`.
fn set(
    name: &Ident,
    value: &RetargetValue,
    from: &Path,
    env: &Env<'_>,
    out: &mut Checked,
    sink: &mut Sink,
) -> V<()> {
    let Some(spec) = option_spec(&name.name) else {
        return Err(Poison);
    };
    match (spec.kind, value) {
        (RetargetOptionKind::File, RetargetValue::Text(text, span)) => {
            out.options.map = Some(resolve(from, text));
            out.map = Some((text.clone(), *span));
        }
        (RetargetOptionKind::Name, RetargetValue::Text(text, _)) => {
            out.options.anim = Some(text.clone());
        }
        (RetargetOptionKind::Positive, RetargetValue::Expr(e)) => {
            let what = format!("`{}`", spec.name);
            out.options.scale = positive(scalar(e, env, sink), &what, e.span, sink)?;
        }
        (RetargetOptionKind::Switch, RetargetValue::Expr(e)) if switch(e).is_some() => {
            out.options.z_up = switch(e) == Some(true);
        }
        _ => {
            mismatch(name, value, spec.kind.describe(), sink);
            return Err(Poison);
        }
    }
    Ok(())
}

/// `true` or `false` written as a bare word.
fn switch(e: &Expr) -> Option<bool> {
    match &e.kind {
        ExprKind::Var(id) if id.name == "true" => Some(true),
        ExprKind::Var(id) if id.name == "false" => Some(false),
        _ => None,
    }
}

/// `kinema::type_mismatch` for option `name` whose value is not `expected`.
fn mismatch(name: &Ident, value: &RetargetValue, expected: &str, sink: &mut Sink) {
    let found = match value {
        RetargetValue::Text(..) => "a string",
        RetargetValue::Expr(_) => "an expression",
    };
    sink.errors.push(LangError::TypeMismatch {
        expected: expected.to_owned(),
        found: found.to_owned(),
        span: value.span().into(),
        help: Some(format!("`{}` takes {expected}", name.name)),
    });
}
