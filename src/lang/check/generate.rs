//! Checking `skeleton NAME = generate "FILE.rhai" (name: value, ...)`: the arguments are
//! evaluated like any constant, the loader runs the script, and the skeleton it returns
//! joins the program as if it had been written out (every joint's origin is the item's
//! name, so later diagnostics point at the `generate` line).

use foldhash::{HashMap, HashMapExt as _};
use std::path::Path;

use crate::lang::ast::{Generate, RotOrder};
use crate::lang::check::expr::{Env, Sink, eval};
use crate::lang::check::program::{JointDef, JointKindDef, Origin, SkeletonDef};
use crate::lang::check::value::Value;
use crate::lang::check::{Checker, dup};
use crate::lang::diag::LangError;
use crate::lang::source::{GenArg, resolve};
use crate::skeleton::{JointKind, Skeleton};

impl Checker<'_> {
    pub(crate) fn generated(&mut self, g: &Generate, file: usize, from: &Path, sink: &mut Sink) {
        let claimed = self.claim_skeleton(&g.name, file, sink);
        let origin = Origin {
            file,
            span: g.name.span,
        };
        let args = self.generator_args(g, file, sink);
        let skeleton = args.and_then(|args| {
            let path = resolve(from, &g.path);
            self.loader
                .generate(&path, &args, &self.scope)
                .map_err(|e| {
                    sink.errors.push(LangError::Generate {
                        path: g.path.clone(),
                        message: e.message,
                        span: g.path_span.into(),
                        help: e.help,
                    });
                })
                .ok()
        });
        let Some(skeleton) = skeleton else {
            // Later items on this skeleton would only repeat that it is missing.
            self.failed_skeletons.insert(g.name.name.clone());
            return;
        };
        let mut def = skeleton_def(&g.name.name, &skeleton.skeleton, origin);
        with_masses(&mut def, &skeleton.masses);
        let core = crate::lang::check::fits::rest(
            &def,
            crate::lang::check::fits::RestSpans::Generated(g.path_span),
            sink,
        );
        self.add_skeleton(def, core, claimed);
    }

    /// Evaluates the arguments: numbers (with or without a unit), each name once.
    fn generator_args(&self, g: &Generate, file: usize, sink: &mut Sink) -> Option<Vec<GenArg>> {
        let env = Env {
            lets: &self.lets,
            failed_lets: &self.failed_lets,
            fps: None,
        };
        let mut args: Vec<GenArg> = Vec::with_capacity(g.args.len());
        let mut seen: HashMap<&str, Origin> = HashMap::new();
        let mut ok = true;
        for (name, e) in &g.args {
            if let Some(first) = seen.get(name.name.as_str()) {
                sink.errors.push(dup("argument", name, *first, file));
                ok = false;
                continue;
            }
            seen.insert(
                &name.name,
                Origin {
                    file,
                    span: name.span,
                },
            );
            match eval(e, &env, sink) {
                Ok(Value::Num(value, dim)) => args.push(GenArg {
                    name: name.name.clone(),
                    value,
                    dim,
                }),
                Ok(other) => {
                    sink.errors.push(LangError::TypeMismatch {
                        expected: "a number".to_owned(),
                        found: other.describe(),
                        span: e.span.into(),
                        help: Some(
                            "generator arguments are numbers, e.g. `(legs: 12, spacing: 20cm)`"
                                .to_owned(),
                        ),
                    });
                    ok = false;
                }
                Err(_) => ok = false,
            }
        }
        ok.then_some(args)
    }
}

/// Sets the `mass` of `def`'s joints from `masses` (`(joint, kg, centre)` of the skeleton
/// `def` was made from by [`skeleton_def`], whose joint indices are the [`JointId`]s).
///
/// [`JointId`]: crate::skeleton::JointId
pub(crate) fn with_masses(
    def: &mut SkeletonDef,
    masses: &[(crate::skeleton::JointId, f64, Option<glam::DVec3>)],
) {
    for &(j, kg, com) in masses {
        if let Some(joint) = def.joints.get_mut(j.index()) {
            joint.mass = Some((kg, com));
        }
    }
}

/// The program's view of a built skeleton: joints in its depth-first order, then the
/// effectors (after every joint, so each parent comes first).
pub(crate) fn skeleton_def(name: &str, s: &Skeleton, origin: Origin) -> SkeletonDef {
    let mut joints: Vec<JointDef> = Vec::with_capacity(s.len() + s.effectors().len());
    for j in s.joints() {
        let kind = match *j.kind() {
            JointKind::Root => JointKindDef::Root,
            JointKind::Translational { axes, count } => {
                JointKindDef::Translational(axes.iter().take(count).copied().collect())
            }
            JointKind::Hinge { axis } => JointKindDef::Hinge(axis),
            JointKind::Universal { axis1, axis2 } => JointKindDef::Universal(axis1, axis2),
            JointKind::Gimbal { order } => {
                // Tait-Bryan axes are a permutation of 0..3: the casts are exact.
                let [a, b, c] = order.axes();
                JointKindDef::Gimbal(RotOrder {
                    axes: [a as u8, b as u8, c as u8],
                })
            }
            JointKind::Free => JointKindDef::Free,
        };
        let coords = if matches!(kind, JointKindDef::Root | JointKindDef::Free) {
            0
        } else {
            kind.dof()
        };
        let mut limits: Vec<(f64, f64)> = (0..coords)
            .map(|k| {
                j.limit(k)
                    .map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.lo, l.hi))
            })
            .collect();
        // Trailing unlimited coordinates need no entry.
        while limits.last().is_some_and(|l| !l.0.is_finite()) {
            limits.pop();
        }
        joints.push(JointDef {
            name: j.name().to_owned(),
            parent: j.parent().map(|p| p.index()),
            kind,
            offset_parent: j.offset(),
            rest: j.rest(),
            limits,
            swing: j.swing_twist().and_then(|st| st.swing),
            twist: j
                .swing_twist()
                .and_then(|st| st.twist)
                .map(|t| (t.lo, t.hi)),
            mass: None,
            origin,
        });
    }
    for e in s.effectors() {
        joints.push(JointDef {
            name: e.name().to_owned(),
            parent: Some(e.joint().index()),
            kind: JointKindDef::Effector,
            offset_parent: e.offset(),
            rest: glam::DQuat::IDENTITY,
            limits: Vec::new(),
            swing: None,
            twist: None,
            mass: None,
            origin,
        });
    }
    let by_name = crate::skeleton::name_index::NameIndex::build(&joints, |j| j.name.as_str());
    SkeletonDef {
        name: name.to_owned(),
        joints,
        by_name,
        origin,
    }
}
