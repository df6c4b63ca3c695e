//! Evaluation: takes a checked [`Program`] and hands on a [`Model`] (skeletons, poses,
//! solves, sampled animations), through a [`Backend`] that does the kinematics.
//!
//! The evaluator: lowers a checked [`Program`] into the core's types, a [`Model`]
//! (skeletons through [`SkeletonBuilder`], poses through [`Pose`]'s checked setters), and
//! hands solves and animations to a [`Backend`].
//!
//! Root values: `pelvis.position` is the root's position in the world and
//! `pelvis.orientation` its world orientation; with `L = T(offset) R(rest) T(p) R(q)`
//! (CONVENTIONS.md) the stored coordinates are `p = rest⁻¹ (position - offset)` and
//! `q = rest⁻¹ orientation`. Values outside a joint's limits are clamped (the checker
//! has warned with `kinema::limit`).

pub mod backend;
pub mod core_backend;
pub mod priority_solve;
mod warn;

pub(crate) use warn::eval_warnings;

use crate::fk::WorldTransforms;
use crate::lang::check::program::{
    AnimationDef, Assigned, GoalDef, JointKindDef, JointValue, KeyValueDef, Origin, PoseDef,
    Program, SkeletonDef, TargetDef,
};
use crate::lang::diag::LangError;
use crate::lang::eval::backend::{
    AutoPinRequest, Backend, BakeRequest, GoalRequest, IkTrackRequest, KeyRequest, KeyframeRequest,
    SolveRequest, TargetRequest,
};
use crate::lang::report::{Diagnostic, Diagnostics};
use crate::model::{Model, NamedPose, SkeletonIndex};
use crate::pose::Pose;
use crate::report::{first_unfit, unfit_message};
use crate::skeleton::{
    DraftId, JointDef, JointId, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, SwingTwist,
};

/// The error of the item a cancelled evaluation stopped at (the REPL's Ctrl-C).
pub const CANCELLED: &str = "cancelled (Ctrl-C): the evaluation stopped here";

/// Lowers `program` into a model.
///
/// # Errors
/// Every item the core refuses, as `kinema::eval` (or `kinema::unsupported` from the
/// backend) diagnostics; evaluation goes on past a failed item where it can.
pub fn evaluate(program: &Program, backend: &dyn Backend) -> Result<Model, Diagnostics> {
    let mut low = Lowering {
        program,
        backend,
        model: Model::default(),
        errors: Vec::new(),
        skeletons: Vec::with_capacity(program.skeletons.len()),
        poses: Vec::with_capacity(program.poses.len()),
    };
    for s in &program.skeletons {
        low.skeleton(s);
    }
    for p in &program.poses {
        let lowered = low.pose(p);
        low.poses.push(lowered);
        if backend.is_cancelled() {
            low.fail(p.origin, CANCELLED.to_owned(), false);
            break;
        }
    }
    for a in &program.animations {
        if backend.is_cancelled() {
            if low.errors.is_empty() {
                low.fail(a.origin, CANCELLED.to_owned(), false);
            }
            break;
        }
        low.animation(a);
    }
    if low.errors.is_empty() {
        Ok(low.model)
    } else {
        Err(Diagnostics { items: low.errors })
    }
}

/// The state of one evaluation: the model so far, the errors, and where each program item
/// went in the model.
struct Lowering<'a> {
    program: &'a Program,
    backend: &'a dyn Backend,
    model: Model,
    errors: Vec<Diagnostic>,
    /// Lowered skeletons by program index (None when the core refused one).
    skeletons: Vec<Option<usize>>,
    /// Lowered poses by program index (None when one failed or its skeleton did).
    poses: Vec<Option<usize>>,
}

impl Lowering<'_> {
    /// Reports a refusal at `o`: `kinema::unsupported` from the backend, else `kinema::eval`.
    fn fail(&mut self, o: Origin, message: String, unsupported: bool) {
        let Some(file) = self.program.files.get(o.file) else {
            return;
        };
        let error = if unsupported {
            LangError::Unsupported {
                message,
                span: o.span.into(),
                help: None,
            }
        } else {
            LangError::Eval {
                message,
                span: o.span.into(),
            }
        };
        self.errors.push(Diagnostic::new(error, file.clone()));
    }

    fn skeleton(&mut self, s: &SkeletonDef) {
        let built = build_skeleton(s).and_then(|sk| {
            let rest = Pose::rest(&sk);
            match first_unfit(&sk, &rest, &mut WorldTransforms::new(&sk), true) {
                None => Ok(sk),
                Some((at, why)) => Err((s.origin, unfit_message(&sk, at, why))),
            }
        });
        match built {
            Ok(sk) => {
                let index = SkeletonIndex(self.model.skeletons.len());
                let segments = segment_masses(&sk, s);
                if !segments.is_empty() {
                    self.model.masses.push(crate::model::SkeletonMasses {
                        skeleton: index,
                        segments,
                    });
                }
                self.skeletons.push(Some(index.0));
                self.model.skeletons.push(sk);
            }
            Err((o, m)) => {
                self.fail(o, m, false);
                self.skeletons.push(None);
            }
        }
    }

    /// A pose: its base (rest or another pose), its assignments clamped to the limits, then
    /// its solve; returns its index in the model.
    fn pose(&mut self, p: &PoseDef) -> Option<usize> {
        let si = self.skeletons.get(p.skeleton).copied().flatten()?;
        let program = self.program;
        let sdef = &program.skeletons[p.skeleton];
        let pose = match p.base {
            Some(b) => self.model_pose(b)?,
            None => Pose::rest(&self.model.skeletons[si]),
        };
        let (posed, refused) = posed(&self.model.skeletons[si], sdef, pose, &p.values);
        let mut pose = posed;
        let mut ok = refused.is_empty();
        for (origin, m) in refused {
            self.fail(origin, m, false);
        }
        let sk = &self.model.skeletons[si];
        let mut summary = None;
        if let Some(solve) = &p.solve {
            let goals: Vec<GoalRequest> = solve
                .goals
                .iter()
                .map(|g| goal_request(sk, sdef, g))
                .collect();
            let req = SolveRequest {
                name: &p.name,
                skeleton: sk,
                start: &pose,
                method: solve.method.as_ref(),
                goals,
                balance: solve.balance.as_ref().map(|b| balance_request(sk, sdef, b)),
                prioritized: solve.is_prioritized(),
            };
            match self.backend.solve(&req) {
                Ok((solved, report)) => {
                    pose = solved;
                    summary = Some(report);
                }
                Err(m) => {
                    self.fail(p.origin, m, true);
                    ok = false;
                }
            }
        }
        if !ok {
            return None;
        }
        // The checker refuses a pose whose values overflow; a solve's result is only known
        // here (a slide that IK pushes past what a file holds).
        let sk = &self.model.skeletons[si];
        if let Some((at, why)) = first_unfit(sk, &pose, &mut WorldTransforms::new(sk), false) {
            let what = unfit_message(sk, at, why);
            let m = if p.solve.is_some() {
                format!(
                    "solve `{}` ends in a pose the files cannot hold: {what}",
                    p.name
                )
            } else {
                format!("pose `{}` is a pose the files cannot hold: {what}", p.name)
            };
            self.fail(p.origin, m, false);
            return None;
        }
        self.model.poses.push(NamedPose {
            name: p.name.clone(),
            skeleton: SkeletonIndex(si),
            pose,
            solve: summary,
        });
        Some(self.model.poses.len() - 1)
    }

    /// A copy of program pose `p` as lowered, or None when it failed.
    fn model_pose(&self, p: usize) -> Option<Pose> {
        let mi = self.poses.get(p).copied().flatten()?;
        Some(self.model.poses[mi].pose.clone())
    }

    /// An animation: its keys as poses, its tracks as requests, baked by the backend.
    fn animation(&mut self, a: &AnimationDef) {
        let Some(si) = self.skeletons.get(a.skeleton).copied().flatten() else {
            return;
        };
        let Some(keys) = self.keys(a, si) else {
            return;
        };
        let sk = &self.model.skeletons[si];
        let sdef = &self.program.skeletons[a.skeleton];
        let req = BakeRequest {
            name: &a.name,
            skeleton_index: SkeletonIndex(si),
            skeleton: sk,
            fps: a.fps,
            looping: a.looping,
            keys,
            default_interp: a.default_interp,
            interp: a
                .interp
                .iter()
                .filter_map(|&(j, m)| joint_id(sk, sdef, j).ok().map(|id| (id, m)))
                .collect(),
            ik: a
                .ik
                .iter()
                .map(|t| {
                    t.lower(|t| IkTrackRequest {
                        goal: goal_request(sk, sdef, &t.goal),
                        method: t.method.as_ref(),
                    })
                })
                .collect(),
            pins: a
                .pins
                .iter()
                .map(|p| p.lower(|p| point(sk, sdef, p.effector)))
                .collect(),
            auto_pins: a
                .auto_pins
                .iter()
                .map(|p| AutoPinRequest {
                    effectors: p.effectors.iter().map(|&e| point(sk, sdef, e)).collect(),
                    params: p.params,
                })
                .collect(),
            balance: a
                .balance
                .iter()
                .map(|b| b.lower(|b| balance_request(sk, sdef, b)))
                .collect(),
        };
        match self.backend.bake(&req) {
            Ok(baked) => match unfit_frame(sk, &baked) {
                None => self.model.animations.push(baked),
                Some(m) => {
                    let m = format!(
                        "animation `{}` samples a frame the files cannot hold: {m}",
                        a.name
                    );
                    self.fail(a.origin, m, false);
                }
            },
            Err(m) => self.fail(a.origin, m, true),
        }
    }

    /// The keys of animation `a` on model skeleton `si`, or None when one refers to a failed
    /// pose or holds a value the core refuses (reported).
    fn keys(&mut self, a: &AnimationDef, si: usize) -> Option<Vec<KeyframeRequest>> {
        let program = self.program;
        let sdef = &program.skeletons[a.skeleton];
        let mut keys = Vec::with_capacity(a.keys.len());
        let mut ok = true;
        for k in &a.keys {
            let value = match &k.value {
                KeyValueDef::Pose(p) => match self.model_pose(*p) {
                    Some(pose) => KeyRequest::Pose(pose),
                    None => {
                        ok = false;
                        continue;
                    }
                },
                KeyValueDef::Rest => KeyRequest::Pose(Pose::rest(&self.model.skeletons[si])),
                KeyValueDef::Partial(values) => {
                    let mut out = Vec::with_capacity(values.len());
                    for v in values {
                        match partial(&self.model.skeletons[si], sdef, v) {
                            Ok(x) => out.push(x),
                            Err(m) => {
                                self.fail(v.origin, m, false);
                                ok = false;
                            }
                        }
                    }
                    KeyRequest::Partial(out)
                }
            };
            keys.push(KeyframeRequest {
                time: k.time,
                value,
                ease: k.ease,
                interp: k.interp,
            });
        }
        ok.then_some(keys)
    }
}

/// The first baked frame of `baked` with a point unfit to print or write, said as "at
/// 0.5 s: joint `a`: ...", or `None`. The checker refuses keys that overflow on their own;
/// what interpolation and IK make of them is only known here.
fn unfit_frame(sk: &Skeleton, baked: &crate::model::BakedAnimation) -> Option<String> {
    let mut world = WorldTransforms::new(sk);
    baked.frames.iter().enumerate().find_map(|(k, pose)| {
        let (at, why) = first_unfit(sk, pose, &mut world, false)?;
        let t = baked.times.get(k).copied().unwrap_or(f64::NAN);
        Some(format!("at {t} s, {}", unfit_message(sk, at, why)))
    })
}

/// `base` with `values` set (each as [`apply`] sets it) and clamped to the skeleton's
/// limits: a `pose` item before its solve, and what the checker computes of one (its
/// world transforms must fit, [`crate::report::first_unfit`]). The values the core refuses
/// come back with where they are written and why.
pub(crate) fn posed(
    sk: &Skeleton,
    sdef: &SkeletonDef,
    mut pose: Pose,
    values: &[Assigned],
) -> (Pose, Vec<(Origin, String)>) {
    let mut refused = Vec::new();
    for a in values {
        if let Err(m) = apply(sk, sdef, &mut pose, a) {
            refused.push((a.origin, m));
        }
    }
    pose.clamp_to_limits(sk);
    (pose, refused)
}

/// Builds one skeleton; the error names the joint the core refused.
pub(crate) fn build_skeleton(s: &SkeletonDef) -> Result<Skeleton, (Origin, String)> {
    let mut b = SkeletonBuilder::new(s.name.clone());
    let mut drafts: Vec<Option<DraftId>> = Vec::with_capacity(s.joints.len());
    for j in &s.joints {
        let err = |e: crate::skeleton::SkeletonError| (j.origin, e.to_string());
        let parent = j.parent.and_then(|p| drafts.get(p).copied().flatten());
        let kind = match &j.kind {
            JointKindDef::Root => None,
            JointKindDef::Effector => {
                let Some(parent) = parent else {
                    return Err((j.origin, "an effector needs a parent joint".to_owned()));
                };
                b.add_effector(parent, j.name.clone(), j.offset_parent)
                    .map_err(err)?;
                drafts.push(None);
                continue;
            }
            JointKindDef::Translational(axes) => Some(JointKind::translational(axes)),
            JointKindDef::Hinge(axis) => Some(JointKind::Hinge { axis: *axis }),
            JointKindDef::Universal(a, c) => Some(JointKind::Universal {
                axis1: *a,
                axis2: *c,
            }),
            JointKindDef::Gimbal(o) => {
                let Some(order) = crate::math::EulerOrder::from_axes(o.axes.map(usize::from))
                else {
                    return Err((
                        j.origin,
                        format!("gimbal order {} is not supported by the core", o.name()),
                    ));
                };
                Some(JointKind::Gimbal { order })
            }
            JointKindDef::Free => Some(JointKind::Free),
        };
        let limits: Vec<Option<Limit>> = j
            .limits
            .iter()
            // An unbounded coordinate before a bounded one (generated skeletons) is unlimited.
            .map(|&(lo, hi)| (lo.is_finite() || hi.is_finite()).then(|| Limit::new(lo, hi)))
            .collect();
        let id = match (kind, parent) {
            (None, _) => b.add_root_def(
                JointDef::new(j.name.clone(), JointKind::Root, j.offset_parent).with_rest(j.rest),
            ),
            (Some(kind), Some(parent)) => {
                let mut def = JointDef::new(j.name.clone(), kind, j.offset_parent)
                    .with_rest(j.rest)
                    .with_limits(limits);
                if j.swing.is_some() || j.twist.is_some() {
                    def = def.with_swing_twist(SwingTwist {
                        swing: j.swing,
                        twist: j.twist.map(|(lo, hi)| Limit::new(lo, hi)),
                    });
                }
                b.add_joint(parent, def)
            }
            (Some(_), None) => return Err((j.origin, "a joint needs a parent".to_owned())),
        }
        .map_err(err)?;
        drafts.push(Some(id));
    }
    b.build().map_err(|e| (s.origin, e.to_string()))
}

/// The core point of program joint `j` (a joint or an effector).
fn point(sk: &Skeleton, sdef: &SkeletonDef, j: usize) -> PointId {
    let name = sdef.joints.get(j).map_or("", |d| d.name.as_str());
    sk.find_point(name).unwrap_or(PointId::Joint(JointId::ROOT))
}

fn joint_id(sk: &Skeleton, sdef: &SkeletonDef, j: usize) -> Result<JointId, String> {
    match point(sk, sdef, j) {
        PointId::Joint(id) => Ok(id),
        PointId::Effector(_) => Err("an effector has no coordinates".to_owned()),
    }
}

fn goal_request(sk: &Skeleton, sdef: &SkeletonDef, g: &GoalDef) -> GoalRequest {
    GoalRequest {
        effector: point(sk, sdef, g.effector),
        target: match &g.target {
            TargetDef::Point(p) => TargetRequest::Point(*p),
            TargetDef::Path { mode, keys } => TargetRequest::Path(*mode, keys.clone()),
        },
        orient: g.orient,
        weight: g.weight,
        tolerance: g.tolerance,
        chain_from: g.chain_from.and_then(|c| joint_id(sk, sdef, c).ok()),
        priority: g.priority,
    }
}

/// The `mass` attributes of `sdef`'s joints on the lowered skeleton `sk`.
fn segment_masses(sk: &Skeleton, sdef: &SkeletonDef) -> Vec<(JointId, f64, Option<glam::DVec3>)> {
    sdef.joints
        .iter()
        .enumerate()
        .filter_map(|(i, j)| {
            let (kg, com) = j.mass?;
            Some((joint_id(sk, sdef, i).ok()?, kg, com))
        })
        .collect()
}

/// A balance statement with the skeleton's masses (`mass` on its joints).
fn balance_request(
    sk: &Skeleton,
    sdef: &SkeletonDef,
    b: &crate::lang::check::program::BalanceDef,
) -> crate::lang::eval::backend::BalanceRequest {
    use crate::ik::balance::Support;
    use crate::lang::check::program::SupportDef;
    let masses = segment_masses(sk, sdef);
    let support = match &b.support {
        SupportDef::Points(points) => {
            Support::Polygon(points.iter().map(|&i| point(sk, sdef, i)).collect())
        }
        SupportDef::Point(p) => Support::Point(*p),
    };
    crate::lang::eval::backend::BalanceRequest {
        masses,
        support,
        weight: b.weight,
        tolerance: b.tolerance,
        priority: b.priority,
    }
}

/// Root values converted into the stored coordinates (module docs).
fn root_coords(
    sk: &Skeleton,
    id: JointId,
    v: &JointValue,
) -> Option<(Vec<f64>, Option<glam::DQuat>)> {
    let j = sk.get(id)?;
    match v {
        JointValue::RootPosition(p) => {
            let local = j.rest().inverse() * (*p - j.offset());
            Some((local.to_array().to_vec(), None))
        }
        JointValue::RootOrientation(q) => Some((Vec::new(), Some(j.rest().inverse() * *q))),
        _ => None,
    }
}

fn apply(sk: &Skeleton, sdef: &SkeletonDef, pose: &mut Pose, a: &Assigned) -> Result<(), String> {
    let id = joint_id(sk, sdef, a.joint)?;
    let (coords, rot) = match &a.value {
        JointValue::Coords(c) => (c.clone(), None),
        JointValue::Rotation(q) => (Vec::new(), Some(*q)),
        v => root_coords(sk, id, v).ok_or_else(|| "not a root".to_owned())?,
    };
    if !coords.is_empty() {
        pose.set_coords(sk, id, &coords)
            .map_err(|e| e.to_string())?;
    }
    if let Some(q) = rot {
        pose.set_rotation(sk, id, q).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A key's value of one joint, clamped into the joint's limits as a pose's values are
/// ([`posed`]; the checker's `kinema::limit` warning says so).
fn partial(
    sk: &Skeleton,
    sdef: &SkeletonDef,
    a: &Assigned,
) -> Result<(JointId, Vec<f64>, Option<glam::DQuat>), String> {
    let id = joint_id(sk, sdef, a.joint)?;
    let (mut coords, mut rot) = match &a.value {
        JointValue::Coords(c) => (c.clone(), None),
        JointValue::Rotation(q) => (Vec::new(), Some(*q)),
        v => root_coords(sk, id, v).ok_or_else(|| "not a root".to_owned())?,
    };
    let j = sk.joint(id);
    let start = j.coord_range().start;
    for (i, c) in coords.iter_mut().enumerate() {
        if let (Some(lo), Some(hi)) = (sk.coord_lo().get(start + i), sk.coord_hi().get(start + i)) {
            *c = c.max(*lo).min(*hi);
        }
    }
    if let (Some(st), Some(q)) = (j.swing_twist(), rot.as_mut()) {
        *q = st.project(*q);
    }
    Ok((id, coords, rot))
}
