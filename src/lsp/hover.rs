//! Hover: what the name under the cursor stands for, from the checked program (a joint's
//! type, DOF, limits, indices in `q`, parent chain and rest world position), and for
//! solves and animations from the evaluated model (method, convergence, error; duration,
//! rate, pins' drift); a number with a unit in SI units.

use std::fmt::Write as _;

use glam::{DQuat, DVec3};

use crate::lang::ast::Unit;
use crate::lang::check::program::{JointKindDef, Program, SkeletonDef};
use crate::lang::index::{NumberLit, Symbol, SymbolKind};
use crate::lsp::analysis::Analysis;

/// The hover text at byte `offset` of the document, with the span it describes.
#[must_use]
pub fn hover(a: &Analysis, offset: usize) -> Option<(String, crate::lang::ast::Span)> {
    if let Some(o) = a.index.at(0, offset) {
        let s = &a.index.symbols[o.symbol];
        return Some((symbol_text(a, s), o.span));
    }
    let n = a.index.number_at(0, offset)?;
    Some((number_text(n)?, n.span))
}

fn symbol_text(a: &Analysis, s: &Symbol) -> String {
    let p = &a.program;
    match (s.kind, s.target) {
        (SymbolKind::Joint | SymbolKind::Effector, Some((sk, j))) => joint_text(p, sk, j),
        (SymbolKind::Skeleton, Some((i, _))) => skeleton_text(&p.skeletons[i]),
        (SymbolKind::Pose, Some((i, _))) => pose_text(p, i),
        (SymbolKind::Solve, Some((i, _))) => solve_text(a, i),
        (SymbolKind::Animation, Some((i, _))) => animation_text(a, i),
        (SymbolKind::Constant, _) => constant_text(a, s),
        (SymbolKind::File, _) => format!(
            "**file** `{}`",
            s.path
                .as_ref()
                .map_or(s.name.clone(), |p| p.display().to_string())
        ),
        _ => format!("**{}** `{}`", s.kind.word(), s.name),
    }
}

/// A length or angle for people: up to 4 decimals, trailing zeros cut.
#[must_use]
pub fn num(x: f64) -> String {
    crate::lang::check::value::decimals(x, 4)
}

/// The index of each joint's first coordinate in `q` (CONVENTIONS.md: depth-first, the
/// root's 6 first).
#[must_use]
pub fn q_starts(s: &SkeletonDef) -> Vec<usize> {
    let mut at = 0;
    s.joints
        .iter()
        .map(|j| {
            let here = at;
            at += j.kind.dof();
            here
        })
        .collect()
}

/// Rest world transforms: `W_child = W_parent * T(offset) * R(rest)` (CONVENTIONS.md).
fn rest_world(s: &SkeletonDef) -> Vec<(DVec3, DQuat)> {
    let mut out: Vec<(DVec3, DQuat)> = Vec::with_capacity(s.joints.len());
    for j in &s.joints {
        let (pp, pr) = j
            .parent
            .and_then(|p| out.get(p).copied())
            .unwrap_or((DVec3::ZERO, DQuat::IDENTITY));
        out.push((pp + pr * j.offset_parent, pr * j.rest));
    }
    out
}

fn type_text(k: &JointKindDef) -> String {
    let axis = |v: &DVec3| {
        let named = [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")];
        for (a, n) in named {
            if v.abs_diff_eq(a, 1e-12) {
                return n.to_owned();
            }
            if v.abs_diff_eq(-a, 1e-12) {
                return format!("-{n}");
            }
        }
        format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
    };
    match k {
        JointKindDef::Hinge(a) => format!("hinge({})", axis(a)),
        JointKindDef::Universal(a, b) => format!("universal({}, {})", axis(a), axis(b)),
        JointKindDef::Gimbal(o) => format!("gimbal({})", o.name()),
        JointKindDef::Translational(v) => {
            let axes: Vec<String> = v.iter().map(axis).collect();
            format!("translational({})", axes.join(", "))
        }
        other => other.name().to_owned(),
    }
}

fn joint_text(p: &Program, sk: usize, j: usize) -> String {
    let s = &p.skeletons[sk];
    let d = &s.joints[j];
    let mut out = String::new();
    let word = if d.kind == JointKindDef::Effector {
        "effector"
    } else {
        "joint"
    };
    let _ = write!(out, "**{word}** `{}` of skeleton `{}`", d.name, s.name);
    let dof = d.kind.dof();
    let _ = write!(out, "\n\n{}, {dof} DOF", type_text(&d.kind));
    let q = q_starts(s)[j];
    match dof {
        0 => {}
        1 => {
            let _ = write!(out, ", `q[{q}]`");
        }
        n => {
            let _ = write!(out, ", `q[{q}..{}]`", q + n);
        }
    }
    let angular = !matches!(d.kind, JointKindDef::Translational(_));
    if !d.limits.is_empty() {
        let ranges: Vec<String> = d
            .limits
            .iter()
            .map(|&(lo, hi)| {
                if angular {
                    format!("{}°..{}°", num(lo.to_degrees()), num(hi.to_degrees()))
                } else {
                    format!("{}..{} m", num(lo), num(hi))
                }
            })
            .collect();
        let _ = write!(out, "\n\nlimits: {}", ranges.join(", "));
    }
    if let Some((ax, az)) = d.swing {
        if ax == az {
            let _ = write!(out, "\n\nswing: {}°", num(ax.to_degrees()));
        } else {
            let _ = write!(
                out,
                "\n\nswing: {}° about x, {}° about z",
                num(ax.to_degrees()),
                num(az.to_degrees())
            );
        }
    }
    if let Some((lo, hi)) = d.twist {
        let _ = write!(
            out,
            "\n\ntwist: {}°..{}°",
            num(lo.to_degrees()),
            num(hi.to_degrees())
        );
    }
    let mut chain = vec![d.name.as_str()];
    let mut at = d.parent;
    while let Some(i) = at {
        chain.push(s.joints[i].name.as_str());
        at = s.joints[i].parent;
    }
    let label = if d.kind == JointKindDef::Effector {
        "chain"
    } else {
        "parent chain"
    };
    let _ = write!(out, "\n\n{label}: {}", chain.join(" ← "));
    let (w, _) = rest_world(s)[j];
    let _ = write!(
        out,
        "\n\nrest world position: ({}, {}, {}) m",
        num(w.x),
        num(w.y),
        num(w.z)
    );
    out
}

fn skeleton_text(s: &SkeletonDef) -> String {
    let effectors = s
        .joints
        .iter()
        .filter(|j| j.kind == JointKindDef::Effector)
        .count();
    let dof: usize = s.joints.iter().map(|j| j.kind.dof()).sum();
    format!(
        "**skeleton** `{}`\n\n{} joints, {} effectors, {dof} DOF (`q` has {dof} numbers)",
        s.name,
        s.joints.len() - effectors,
        effectors
    )
}

fn pose_text(p: &Program, i: usize) -> String {
    let d = &p.poses[i];
    let base = d
        .base
        .and_then(|b| p.poses.get(b))
        .map_or("rest".to_owned(), |b| format!("`{}`", b.name));
    format!(
        "**pose** `{}` on `{}` from {base}: {} set",
        d.name,
        p.skeletons.get(d.skeleton).map_or("?", |s| s.name.as_str()),
        crate::plural::count(d.values.len(), "joint")
    )
}

fn solve_text(a: &Analysis, i: usize) -> String {
    let d = &a.program.poses[i];
    let goals = d.solve.as_ref().map_or(0, |s| s.goals.len());
    let mut out = format!(
        "**solve** `{}` on `{}`: {}",
        d.name,
        a.program
            .skeletons
            .get(d.skeleton)
            .map_or("?", |s| s.name.as_str()),
        crate::plural::count(goals, "goal")
    );
    let summary = a
        .model()
        .and_then(|m| m.poses.iter().find(|p| p.name == d.name))
        .and_then(|p| p.solve.as_ref());
    match summary {
        Some(s) => {
            let _ = write!(
                out,
                "\n\n{}: {}, {} iterations, position error {} mm, orientation error {}° ({})",
                s.method,
                if s.converged {
                    "converged"
                } else {
                    "not converged"
                },
                s.iterations,
                num(s.position_error * 1000.0),
                num(s.orientation_error.to_degrees()),
                s.stop_reason
            );
        }
        None => out.push_str("\n\nnot solved: the program has errors"),
    }
    out
}

fn animation_text(a: &Analysis, i: usize) -> String {
    let d = &a.program.animations[i];
    let (t0, t1) = (
        d.keys.first().map_or(0.0, |k| k.time),
        d.keys.last().map_or(0.0, |k| k.time),
    );
    let mut out = format!(
        "**animation** `{}` on `{}`: {}, {} s ({}..{} s), {}",
        d.name,
        a.program
            .skeletons
            .get(d.skeleton)
            .map_or("?", |s| s.name.as_str()),
        crate::plural::count(d.keys.len(), "key"),
        num(t1 - t0),
        num(t0),
        num(t1),
        if d.looping { "looping" } else { "clamped" }
    );
    let baked = a
        .model()
        .and_then(|m| m.animations.iter().find(|b| b.name == d.name));
    match baked {
        Some(b) => {
            let _ = write!(out, "\n\n{} fps, {} frames", num(b.fps), b.frames.len());
            for pin in b.pins.iter().map(|p| &p.held) {
                let _ = write!(
                    out,
                    "\n\npin `{}` {}..{} s: drift at most {} mm ({} mm without the pin, {} frames)",
                    pin.measured.effector_name,
                    num(pin.measured.range[0]),
                    num(pin.measured.range[1]),
                    num(pin.drift_max * 1000.0),
                    num(pin.drift_max_without * 1000.0),
                    pin.measured.frames
                );
            }
            for bal in b.balance.iter().map(|b| &b.held) {
                let _ = write!(
                    out,
                    "\n\nbalance over {} {}..{} s: centre of mass at most {} mm outside the \
                     support ({} mm without the balance, {} frames)",
                    bal.support.join(", "),
                    num(bal.range[0]),
                    num(bal.range[1]),
                    num(bal.distance_max * 1000.0),
                    num(bal.distance_max_without * 1000.0),
                    bal.frames
                );
            }
        }
        None => {
            if let Some(fps) = d.fps {
                let _ = write!(out, "\n\n{} fps", num(fps));
            }
            out.push_str("\n\nnot baked: the program has errors");
        }
    }
    out
}

fn constant_text(a: &Analysis, s: &Symbol) -> String {
    let written = s.def.and_then(|o| {
        let items = a.index.items.get(o.file)?;
        let src = a.program.files.get(o.file)?.inner();
        items.iter().find_map(|it| match it {
            crate::lang::ast::Item::Let(l) if l.name.span == o.span => {
                src.get(l.span.start..l.span.end)
            }
            _ => None,
        })
    });
    match written {
        Some(t) => format!("**constant** `{}`\n\n```kinema\n{t}\n```", s.name),
        None => format!("**constant** `{}`", s.name),
    }
}

/// A number with a unit in SI units: `30deg` is 0.5236 rad, `12f` at 30 fps is 0.4 s.
fn number_text(n: &NumberLit) -> Option<String> {
    let v = n.value;
    let unit = n.unit?;
    let written = format!("{}{}", num(v), unit.as_str());
    Some(match unit {
        Unit::Deg => format!("{written} = {} rad", num(v.to_radians())),
        Unit::Rad => format!("{written} = {}°", num(v.to_degrees())),
        Unit::S => format!("{written} = {} s", num(v)),
        Unit::Ms => format!("{written} = {} s", num(v / 1000.0)),
        Unit::F => match n.fps {
            Some(fps) => format!("{written} = {} s at {} fps", num(v / fps), num(fps)),
            None => format!("{written}: frames at the animation's fps"),
        },
        Unit::M => format!("{written} = {} m", num(v)),
        Unit::Cm => format!("{written} = {} m", num(v / 100.0)),
        Unit::Mm => format!("{written} = {} m", num(v / 1000.0)),
        Unit::MPerS => format!("{written} = {} m/s", num(v)),
        Unit::CmPerS => format!("{written} = {} m/s", num(v / 100.0)),
        Unit::Kg => format!("{written} = {} kg", num(v)),
        Unit::G => format!("{written} = {} kg", num(v / 1000.0)),
    })
}
