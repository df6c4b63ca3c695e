//! The `.kin` writer of `kinema import`: turns an [`Imported`] result (skeletons and keyed
//! poses, from the export layer) into the source text of a script in the real language
//! syntax. The text is then formatted by [`crate::lang::format_source`] and checked before it
//! is written (see `import.rs`), so this file only has to produce valid, exact source.
//!
//! It lives in the CLI, above both `export` and `lang`: the export layer never uses the
//! language (STYLE.md, layering).
//!
//! Exactness: numbers are written in their shortest round-trip form, angles in `rad`,
//! lengths in metres, rotations as `quat(w, x, y, z)`, so evaluating the script gives back
//! the imported poses to rounding. The root is written as the language sets it: its world
//! position `offset + rest * p` and world orientation `rest * q` (see `lang/eval.rs`,
//! `root_coords`).

use std::collections::HashMap;
use std::fmt::Write as _;

use glam::{DQuat, DVec3};

use super::kin_names::Idents;
use crate::export::{Imported, ImportedAnimation, Interpolation, reduce_keys};
use crate::fk::{WorldTransforms, forward};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// How to write the script.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KinOptions {
    /// The imported file's name, for the header comment.
    pub source: String,
    /// Keep only the keys needed to reproduce every frame's world joint and effector
    /// positions within this many metres (`--reduce TOL`); `None`: one key per frame.
    pub reduce: Option<f64>,
}

/// What the script holds, for the command's summary line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KinSummary {
    /// Skeletons written.
    pub skeletons: usize,
    /// Joints written, over all skeletons.
    pub joints: usize,
    /// Effectors written, over all skeletons.
    pub effectors: usize,
    /// Animations written.
    pub animations: usize,
    /// Keys written, over all animations.
    pub keys: usize,
    /// Frames in the file, over all animations.
    pub frames: usize,
}

/// Why no script could be written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KinEmitError {
    /// The file holds no skeleton.
    #[error("the file holds no skeleton to import")]
    NoSkeleton,
    /// A number read from the file is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Where, e.g. `animation walk, key 3, joint knee`.
        what: String,
    },
    /// An animation refers to a skeleton the import does not have.
    #[error("animation `{name}` refers to a missing skeleton")]
    MissingSkeleton {
        /// The animation.
        name: String,
    },
}

/// Source text with a record of the first non-finite number written.
struct Out {
    text: String,
    bad: Option<String>,
}

impl Out {
    fn num(&mut self, v: f64, what: &dyn Fn() -> String) -> String {
        if !v.is_finite() {
            self.bad.get_or_insert_with(what);
            return "0".to_owned();
        }
        number(v)
    }
}

/// A number that parses back to the same `f64`: plain decimal in `[1e-6, 1e15)`, else
/// exponent form; the sign as a unary minus; `-0` as `0`.
#[must_use]
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    let a = v.abs();
    let digits = if (1e-6..1e15).contains(&a) {
        format!("{a}")
    } else {
        format!("{a:e}")
    };
    if v < 0.0 {
        format!("-{digits}")
    } else {
        digits
    }
}

fn vec3_text(out: &mut Out, v: DVec3, what: &dyn Fn() -> String) -> String {
    let [x, y, z] = v.to_array().map(|c| out.num(c, what));
    format!("({x}, {y}, {z})")
}

fn quat_text(out: &mut Out, q: DQuat, what: &dyn Fn() -> String) -> String {
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        q
    };
    let [w, x, y, z] = [q.w, q.x, q.y, q.z].map(|c| out.num(c, what));
    format!("quat({w}, {x}, {y}, {z})")
}

fn axis_text(out: &mut Out, a: DVec3, what: &dyn Fn() -> String) -> String {
    for (unit, name) in [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")] {
        if a == unit {
            return name.to_owned();
        }
        if a == -unit {
            return format!("-{name}");
        }
    }
    vec3_text(out, a, what)
}

/// The joint type as the grammar writes it (`free`, `gimbal(ZXY)`, `hinge(x)`, ...).
fn kind_text(out: &mut Out, kind: &JointKind, what: &dyn Fn() -> String) -> String {
    match *kind {
        JointKind::Root | JointKind::Free => "free".to_owned(),
        JointKind::Hinge { axis } => format!("hinge({})", axis_text(out, axis, what)),
        JointKind::Universal { axis1, axis2 } => format!(
            "universal({}, {})",
            axis_text(out, axis1, what),
            axis_text(out, axis2, what)
        ),
        JointKind::Gimbal { order } => format!("gimbal({})", order.name()),
        JointKind::Translational { axes, count } => {
            let list: Vec<String> = axes
                .iter()
                .take(count)
                .map(|a| axis_text(out, *a, what))
                .collect();
            format!("translational({})", list.join(", "))
        }
    }
}

/// Backticked names in an importer note (`` `Leg.L` is named `Leg_L` ``).
fn quoted_names(note: &str) -> Vec<&str> {
    note.split('`').skip(1).step_by(2).collect()
}

/// One line of comment text: no line breaks.
fn comment_line(text: &str) -> String {
    text.replace(['\n', '\r'], " ")
}

/// Identifiers of one skeleton's joints (by index) and effectors (by index).
struct Names {
    skeleton: String,
    joints: Vec<String>,
    effectors: Vec<String>,
}

fn claim_names(s: &Skeleton, skeletons: &mut Idents) -> Names {
    let mut ids = Idents::new();
    Names {
        skeleton: skeletons.claim(s.name()),
        joints: s.joints().iter().map(|j| ids.claim(j.name())).collect(),
        effectors: s.effectors().iter().map(|e| ids.claim(e.name())).collect(),
    }
}

/// Writes `imported` as `.kin` source (not yet formatted).
///
/// # Errors
/// [`KinEmitError`] when there is nothing to write or a number is not finite.
pub fn kin_source(
    imported: &Imported,
    options: &KinOptions,
) -> Result<(String, KinSummary), KinEmitError> {
    if imported.skeletons.is_empty() {
        return Err(KinEmitError::NoSkeleton);
    }
    let mut out = Out {
        text: String::new(),
        bad: None,
    };
    let mut summary = KinSummary::default();
    let mut skeleton_ids = Idents::new();
    let names: Vec<Names> = imported
        .skeletons
        .iter()
        .map(|s| claim_names(s, &mut skeleton_ids))
        .collect();

    // Notes that name a joint go above that joint; the others into the header.
    let mut joint_notes: HashMap<(usize, String), Vec<String>> = HashMap::new();
    let mut header_notes = Vec::new();
    for note in &imported.notes {
        let target = quoted_names(note).into_iter().find_map(|n| {
            imported
                .skeletons
                .iter()
                .position(|s| s.find_point(n).is_ok())
                .map(|si| (si, n.to_owned()))
        });
        match target {
            Some(key) => joint_notes.entry(key).or_default().push(comment_line(note)),
            None => header_notes.push(comment_line(note)),
        }
    }

    let _ = writeln!(
        out.text,
        "// Imported by `kinema import` from {}.",
        comment_line(&options.source)
    );
    let _ = writeln!(
        out.text,
        "// Lengths in metres, angles in radians, rotations quat(w, x, y, z) relative to each joint's rest."
    );
    for n in &header_notes {
        let _ = writeln!(out.text, "// Note: {n}");
    }
    for (si, s) in imported.skeletons.iter().enumerate() {
        out.text.push('\n');
        write_skeleton(&mut out, si, s, &names[si], &joint_notes);
        summary.skeletons += 1;
        summary.joints += s.len();
        summary.effectors += s.effectors().len();
    }
    let mut anim_ids = Idents::new();
    for a in &imported.animations {
        let Some(s) = imported.skeletons.get(a.skeleton.0) else {
            return Err(KinEmitError::MissingSkeleton {
                name: a.name.clone(),
            });
        };
        let name = anim_ids.claim(&a.name);
        out.text.push('\n');
        let keys = write_animation(&mut out, a, &name, s, &names[a.skeleton.0], options);
        summary.animations += 1;
        summary.keys += keys;
        summary.frames += a.times.len().min(a.frames.len());
    }
    match out.bad {
        Some(what) => Err(KinEmitError::NonFinite { what }),
        None => Ok((out.text, summary)),
    }
}

fn write_skeleton(
    out: &mut Out,
    si: usize,
    s: &Skeleton,
    names: &Names,
    notes: &HashMap<(usize, String), Vec<String>>,
) {
    if names.skeleton != s.name() {
        let _ = writeln!(out.text, "// Skeleton `{}` in the file.", s.name());
    }
    let _ = writeln!(out.text, "skeleton {} {{", names.skeleton);
    // Depth-first with an explicit stack (a joint chain can be thousands deep).
    enum Step {
        Open(JointId, usize),
        Close(usize),
    }
    let mut effectors_of: Vec<Vec<usize>> = vec![Vec::new(); s.len()];
    for (k, e) in s.effectors().iter().enumerate() {
        if let Some(list) = effectors_of.get_mut(e.joint().index()) {
            list.push(k);
        }
    }
    let Some(root) = s.joint_ids().next() else {
        let _ = writeln!(out.text, "}}");
        return;
    };
    let mut stack = vec![Step::Open(root, 1)];
    while let Some(step) = stack.pop() {
        let (id, depth) = match step {
            Step::Open(id, depth) => (id, depth),
            Step::Close(depth) => {
                let _ = writeln!(out.text, "{}}}", "  ".repeat(depth));
                continue;
            }
        };
        let j = s.joint(id);
        let pad = "  ".repeat(depth);
        let ident = &names.joints[id.index()];
        for n in notes.get(&(si, j.name().to_owned())).into_iter().flatten() {
            let _ = writeln!(out.text, "{pad}// {n}");
        }
        if ident != j.name() {
            let _ = writeln!(out.text, "{pad}// Named `{}` in the file.", j.name());
        }
        let what = || format!("skeleton {}, joint {}", s.name(), j.name());
        let mut line = if j.parent().is_none() {
            format!("{pad}root {ident}")
        } else {
            format!("{pad}joint {ident}: {}", kind_text(out, j.kind(), &what))
        };
        if j.offset() != DVec3::ZERO {
            line.push_str(&format!(" at {}", vec3_text(out, j.offset(), &what)));
        }
        if j.rest() != DQuat::IDENTITY {
            line.push_str(&format!(" rest {}", quat_text(out, j.rest(), &what)));
        }
        if let Some(limits) = limits_text(out, j, &what) {
            line.push_str(&format!(" limits({limits})"));
        }
        let children = s.children(id);
        let effectors = &effectors_of[id.index()];
        if children.is_empty() && effectors.is_empty() && j.parent().is_some() {
            let _ = writeln!(out.text, "{line}");
            continue;
        }
        let _ = writeln!(out.text, "{line} {{");
        for &k in effectors {
            let e = &s.effectors()[k];
            let eid = &names.effectors[k];
            if eid != e.name() {
                let _ = writeln!(out.text, "{pad}  // Named `{}` in the file.", e.name());
            }
            let what = || format!("skeleton {}, effector {}", s.name(), e.name());
            let at = if e.offset() == DVec3::ZERO {
                String::new()
            } else {
                format!(" at {}", vec3_text(out, e.offset(), &what))
            };
            let _ = writeln!(out.text, "{pad}  effector {eid}{at}");
        }
        stack.push(Step::Close(depth));
        for &c in children.iter().rev() {
            stack.push(Step::Open(c, depth + 1));
        }
    }
    let _ = writeln!(out.text, "}}");
}

/// `lo..hi` per coordinate when every coordinate of a non-free joint has a limit.
fn limits_text(
    out: &mut Out,
    j: &crate::skeleton::Joint,
    what: &dyn Fn() -> String,
) -> Option<String> {
    let kind = j.kind();
    if kind.has_rotation() || kind.dof() == 0 {
        return None;
    }
    let unit = if kind.coord_is_angle() { "rad" } else { "" };
    let mut parts = Vec::new();
    for i in 0..kind.dof() {
        let l = j.limit(i)?;
        parts.push(format!(
            "{}{unit}..{}{unit}",
            out.num(l.lo, what),
            out.num(l.hi, what)
        ));
    }
    Some(parts.join(", "))
}

/// The frames to key: all of them, or those [`reduce_keys`] keeps (LINEAR animations), or
/// those that differ from the last kept one by more than the tolerance (STEP animations,
/// which hold each key until the next).
fn kept_frames(s: &Skeleton, a: &ImportedAnimation, reduce: Option<f64>) -> Vec<usize> {
    let n = a.times.len().min(a.frames.len());
    let Some(tol) = reduce else {
        return (0..n).collect();
    };
    if a.interpolation != Interpolation::Step {
        return reduce_keys(s, &a.times[..n], &a.frames[..n], tol);
    }
    let mut world = WorldTransforms::new(s);
    let mut points = |p: &Pose| {
        forward(s, p, &mut world);
        world
            .joints()
            .iter()
            .chain(world.effectors())
            .map(|m| m.translation)
            .collect::<Vec<_>>()
    };
    let mut keep = Vec::new();
    let mut last: Option<Vec<DVec3>> = None;
    for (k, frame) in a.frames.iter().take(n).enumerate() {
        let p = points(frame);
        let moved = last
            .as_ref()
            .is_none_or(|l| l.iter().zip(&p).any(|(a, b)| (*a - *b).length() > tol));
        if moved {
            keep.push(k);
            last = Some(p);
        }
    }
    keep
}

/// Writes one animation; returns the number of keys written.
fn write_animation(
    out: &mut Out,
    a: &ImportedAnimation,
    ident: &str,
    s: &Skeleton,
    names: &Names,
    options: &KinOptions,
) -> usize {
    if ident != a.name {
        let _ = writeln!(out.text, "// Animation `{}` in the file.", a.name);
    }
    let _ = writeln!(out.text, "animation {ident} on {} {{", names.skeleton);
    let what = || format!("animation {}, fps", a.name);
    let fps = out.num(a.fps, &what);
    let _ = writeln!(out.text, "  fps {fps}");
    let mode = if a.interpolation == Interpolation::Step {
        "step"
    } else {
        "linear"
    };
    let _ = writeln!(out.text, "  interpolate * {mode}");
    let kept = kept_frames(s, a, options.reduce);
    // Joints that never leave their rest are not keyed: they stay at rest.
    let rest = Pose::rest(s);
    let moving: Vec<JointId> = s
        .joint_ids()
        .filter(|&id| {
            let j = s.joint(id);
            j.parent().is_none()
                || kept.iter().filter_map(|&k| a.frames.get(k)).any(|f| {
                    f.coords(s, id) != rest.coords(s, id)
                        || (j.kind().has_rotation() && f.rotation(s, id) != rest.rotation(s, id))
                })
        })
        .collect();
    for &k in &kept {
        let (Some(t), Some(frame)) = (a.times.get(k), a.frames.get(k)) else {
            continue;
        };
        let what = || format!("animation {}, key time {k}", a.name);
        let time = out.num(*t, &what);
        let _ = writeln!(out.text, "  {time}s: {{");
        for &id in &moving {
            write_value(out, s, id, frame, &names.joints[id.index()], &a.name, k);
        }
        let _ = writeln!(out.text, "  }}");
    }
    let _ = writeln!(out.text, "}}");
    kept.len()
}

/// One assignment (two for the root) of joint `id` in a key.
fn write_value(
    out: &mut Out,
    s: &Skeleton,
    id: JointId,
    frame: &Pose,
    ident: &str,
    anim: &str,
    key: usize,
) {
    let j = s.joint(id);
    let what = || format!("animation {anim}, frame {key}, joint {}", j.name());
    let coords = frame.coords(s, id);
    let c = |i: usize| coords.get(i).copied().unwrap_or(0.0);
    let value = match j.kind() {
        JointKind::Root => {
            let p = DVec3::new(c(0), c(1), c(2));
            let world_position = j.offset() + j.rest() * p;
            let world_rotation = j.rest() * frame.rotation(s, id);
            let pos = vec3_text(out, world_position, &what);
            let rot = quat_text(out, world_rotation, &what);
            let _ = writeln!(out.text, "    {ident}.position = {pos}");
            let _ = writeln!(out.text, "    {ident}.orientation = {rot}");
            return;
        }
        JointKind::Free => quat_text(out, frame.rotation(s, id), &what),
        kind => {
            let unit = if kind.coord_is_angle() { "rad" } else { "" };
            let parts: Vec<String> = (0..kind.coord_count())
                .map(|i| format!("{}{unit}", out.num(c(i), &what)))
                .collect();
            match parts.as_slice() {
                [one] => one.clone(),
                _ => format!("({})", parts.join(", ")),
            }
        }
    };
    let _ = writeln!(out.text, "    {ident} = {value}");
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -0.5,
            1e-7,
            -3.25e-9,
            1e20,
            0.1 + 0.2,
            std::f64::consts::PI,
        ] {
            let t = number(v);
            let back: f64 = t.trim_start_matches('-').parse().unwrap();
            let back = if t.starts_with('-') { -back } else { back };
            assert_eq!(back, if v == 0.0 { 0.0 } else { v }, "{t}");
            assert!(!t.contains('+'), "{t}");
        }
    }

    #[test]
    fn notes_name_their_joints() {
        assert_eq!(
            quoted_names("`Leg.L` is named `Leg_L` (rules)"),
            vec!["Leg.L", "Leg_L"]
        );
        assert!(quoted_names("no names").is_empty());
    }
}
