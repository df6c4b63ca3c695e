//! A checked skeleton ([`SkeletonDef`]) as a `skeleton NAME { root ... }` item.
//!
//! The tree is built without recursion (a chain of 100,000 joints is a valid skeleton):
//! the joints are put in depth-first order with an explicit stack, each joint's comment
//! lines and span are laid out in that order, and the nodes are assembled from the leaves
//! up. Only joints whose parents come first are reachable; the checker and the
//! [`SkeletonBuilder`](crate::skeleton::SkeletonBuilder) guarantee that.

use std::fmt::Write as _;

use glam::{DQuat, DVec3};

use super::layout::{Layout, quoted_name};
use super::number::Numbers;
use crate::lang::ast::{
    self, Axis, Expr, Ident, JointType, JointTypeKind, LimitItem, Limits, Range, Span,
};
use crate::lang::check::program::{JointDef, JointKindDef, SkeletonDef};

/// What the skeleton writer needs besides the definition.
pub(super) struct SkeletonNames<'a> {
    /// The skeleton's identifier.
    pub ident: &'a str,
    /// Each joint's identifier, by index in the definition.
    pub joints: &'a [String],
    /// Comment lines to write above a joint, by index (importer notes).
    pub notes: &'a [Vec<String>],
    /// A joint's name in the file it was imported from and why the importer changed it, by
    /// index, where it did.
    pub file_names: &'a [Option<(String, String)>],
}

/// Depth-first order of the joints (children in index order), without recursion.
pub(super) fn depth_first(def: &SkeletonDef) -> Vec<usize> {
    let n = def.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for (i, j) in def.joints.iter().enumerate() {
        match j.parent {
            Some(p) if p < n && p != i => children[p].push(i),
            _ => roots.push(i),
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = roots.into_iter().take(1).collect();
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    order
}

/// The `skeleton` item. Comments about renamed joints go above them.
pub(super) fn skeleton(
    def: &SkeletonDef,
    names: &SkeletonNames<'_>,
    nums: &mut Numbers,
    layout: &mut Layout,
) -> ast::Skeleton {
    if names.ident != def.name {
        layout.comment(&format!(
            "Skeleton `{}` in the file.",
            quoted_name(&def.name)
        ));
    }
    let start = layout.mark();
    let order = depth_first(def);
    // Subtree sizes, from the leaves up: a subtree is contiguous in depth-first order.
    let mut position = vec![usize::MAX; def.joints.len()];
    for (k, &i) in order.iter().enumerate() {
        position[i] = k;
    }
    let mut size = vec![1usize; order.len()];
    for k in (0..order.len()).rev() {
        if let Some(p) = def.joints[order[k]].parent
            && let Some(&pk) = position.get(p)
            && pk < k
        {
            size[pk] += size[k];
        }
    }
    let mut starts = Vec::with_capacity(order.len());
    for &i in &order {
        joint_comments(def, names, i, layout);
        starts.push(layout.mark());
    }
    // Assemble from the leaves up: each node takes its finished children, in a vector of
    // their number (pushed one by one from empty, every joint of a chain held room for
    // four: 2.5 KB a joint, a quarter of it used).
    let mut built: Vec<Option<ast::Joint>> = vec![None; 0];
    built.resize_with(order.len(), || None);
    let mut child_count = vec![0usize; order.len()];
    for k in 0..order.len() {
        if let Some(pk) = def.joints[order[k]]
            .parent
            .and_then(|p| position.get(p).copied())
            && pk < k
        {
            child_count[pk] += 1;
        }
    }
    let mut kids: Vec<Vec<ast::Joint>> = child_count.into_iter().map(Vec::with_capacity).collect();
    for k in (0..order.len()).rev() {
        let i = order[k];
        let j = &def.joints[i];
        nums.here.clear();
        let _ = write!(nums.here, "skeleton {}, joint {}", def.name, j.name);
        let end = starts[k + size[k] - 1] + 1;
        let mut node = joint(j, &names.joints[i], Span::new(starts[k], end), nums);
        let mut children = std::mem::take(&mut kids[k]);
        children.reverse();
        node.has_body = !children.is_empty();
        node.children = children;
        match j.parent.and_then(|p| position.get(p).copied()) {
            Some(pk) if pk < k => kids[pk].push(node),
            _ => built[k] = Some(node),
        }
    }
    let root =
        built.into_iter().flatten().next().unwrap_or_else(|| {
            ast::Joint::new(ident("root"), ast::JointKind::Root, Span::default())
        });
    ast::Skeleton {
        name: ident(names.ident),
        root,
        span: layout.since(start),
    }
}

/// The comment lines above joint `i`: its notes, then the name the file gives it when
/// the script's identifier differs.
fn joint_comments(def: &SkeletonDef, names: &SkeletonNames<'_>, i: usize, layout: &mut Layout) {
    for note in names.notes.get(i).into_iter().flatten() {
        layout.comment(note);
    }
    let ident = &names.joints[i];
    let j = &def.joints[i];
    match names.file_names.get(i).and_then(Option::as_ref) {
        // The one sentence of the change, with the identifier written here: the importer's
        // own name may not be an identifier (`é.x` read as `é_x`, written `__x`), and a
        // comment naming it would name a joint the script does not have.
        Some((file, why)) if ident != file => {
            layout.comment(&format!(
                "`{ident}` is `{}` in the file ({why})",
                quoted_name(file)
            ));
        }
        _ if *ident != j.name => {
            layout.comment(&format!("Named `{}` in the file.", quoted_name(&j.name)));
        }
        _ => {}
    }
}

/// An identifier node.
pub(super) fn ident(name: &str) -> Ident {
    Ident {
        name: name.to_owned(),
        span: Span::default(),
    }
}

/// One declaration without its children.
fn joint(j: &JointDef, name: &str, span: Span, nums: &mut Numbers) -> ast::Joint {
    let kind = match &j.kind {
        JointKindDef::Root => ast::JointKind::Root,
        JointKindDef::Effector => ast::JointKind::Effector,
        other => ast::JointKind::Joint(JointType {
            kind: joint_type(other, nums),
            span: Span::default(),
        }),
    };
    let mut node = ast::Joint::new(ident(name), kind, span);
    if j.offset_parent != DVec3::ZERO {
        node.offset = Some(nums.vec3(j.offset_parent));
    }
    if j.rest != DQuat::IDENTITY {
        node.rest = Some(nums.quat(j.rest));
    }
    node.limits = limits(j, nums);
    node.mass = j.mass.map(|(kg, com)| ast::Mass {
        value: nums.kg(kg),
        com: com.map(|c| nums.vec3(c)),
        span: Span::default(),
    });
    node
}

fn joint_type(kind: &JointKindDef, nums: &mut Numbers) -> JointTypeKind {
    match kind {
        JointKindDef::Translational(axes) => {
            JointTypeKind::Translational(axes.iter().map(|a| axis(*a, nums)).collect())
        }
        JointKindDef::Hinge(a) => JointTypeKind::Hinge(axis(*a, nums)),
        JointKindDef::Universal(a, b) => JointTypeKind::Universal(axis(*a, nums), axis(*b, nums)),
        JointKindDef::Gimbal(order) => JointTypeKind::Gimbal(*order, Span::default()),
        JointKindDef::Free | JointKindDef::Root | JointKindDef::Effector => JointTypeKind::Free,
    }
}

/// `x`, `-z`, or the vector itself.
pub(super) fn axis(a: DVec3, nums: &mut Numbers) -> Axis {
    for (index, unit) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
        for negative in [false, true] {
            if a == if negative { -unit } else { unit } {
                return Axis::Named {
                    index: index as u8,
                    negative,
                    span: Span::default(),
                };
            }
        }
    }
    Axis::Vector(nums.vec3(a))
}

/// `limits(lo..hi, ...)` with the coordinate's unit, then `swing:` and `twist:`.
fn limits(j: &JointDef, nums: &mut Numbers) -> Option<Limits> {
    let angles = !matches!(j.kind, JointKindDef::Translational(_));
    let value = |nums: &mut Numbers, v: f64| -> Expr {
        if angles {
            nums.angle(v)
        } else {
            nums.scalar(v)
        }
    };
    // An unlimited coordinate among limited ones (generated skeletons) has no literal: it
    // is written as the widest finite range, which limits nothing.
    let widest = |v: f64| v.clamp(-f64::MAX, f64::MAX);
    let unlimited = j
        .limits
        .iter()
        .all(|&(lo, hi)| lo == f64::NEG_INFINITY && hi == f64::INFINITY);
    // One range per coordinate: the trailing unlimited ones that a definition may leave
    // out are written too (the checker wants them all).
    let mut ranges = if unlimited {
        Vec::new()
    } else {
        j.limits.clone()
    };
    if !ranges.is_empty() {
        ranges.resize(j.kind.dof(), (f64::NEG_INFINITY, f64::INFINITY));
    }
    let mut items: Vec<LimitItem> = ranges
        .iter()
        .map(|&(lo, hi)| (widest(lo), widest(hi)))
        .map(|(lo, hi)| {
            LimitItem::Range(Range {
                lo: value(nums, lo),
                hi: value(nums, hi),
                span: Span::default(),
            })
        })
        .collect();
    if let Some((ax, az)) = j.swing {
        // One half-angle for a circular cone, `(about X, about Z)` for an elliptical one.
        let cone = if ax == az {
            nums.angle(ax)
        } else {
            super::number::tuple(vec![nums.angle(ax), nums.angle(az)])
        };
        items.push(LimitItem::Swing(cone, Span::default()));
    }
    if let Some((lo, hi)) = j.twist {
        let range = Range {
            lo: nums.angle(lo),
            hi: nums.angle(hi),
            span: Span::default(),
        };
        items.push(LimitItem::Twist(range, Span::default()));
    }
    (!items.is_empty()).then_some(Limits {
        items,
        span: Span::default(),
    })
}
