//! Skeletons from Rhai: joint specs (`hinge("x").limit(deg(-90), deg(0))`), the builder
//! handle (`let b = skeleton("arm"); b.joint(...)`), joint handles and built skeletons.
//!
//! Every check runs at the call, so an error points at the script line that caused it:
//! a zero axis at `hinge(...)`, an unknown parent or a duplicate name at `b.joint(...)`.
//! The builder is a handle: copies (passing it to a function) share one skeleton under
//! construction, the way an `Engine` or a file would.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use glam::{DQuat, DVec3};
use rhai::{Array, Dynamic, Engine, ImmutableString};

use super::ScriptErrorKind;
use super::api_error::{ApiError, RhaiResult, api, from_skeleton, limit, type_error};
use super::api_math::{fmt_quat, parse_order};
use super::sink::{SharedSink, lock};
use super::value::{describe, to_angle, to_axis, to_f64, to_quat, to_str, to_vec3};
use crate::model::SkeletonIndex;
use crate::skeleton::{
    DraftId, JointDef, JointKind, Limit, Skeleton, SkeletonBuilder, SwingTwist, closest_names,
    validate_name,
};

/// A joint's motion, rest orientation and limits, before it has a name and a place.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// The motion.
    pub kind: JointKind,
    /// Rest orientation relative to the parent (`R(rest)` in `L = T(offset) R(rest) M(q)`).
    pub rest: DQuat,
    /// Limits of the plain coordinates, in order; `None` is unlimited.
    pub limits: Vec<Option<Limit>>,
    /// Swing-twist limits of a free joint (`.swing(..)`, `.twist(..)`).
    pub swing_twist: Option<SwingTwist>,
    /// The segment's mass (kg) and centre in the joint's frame (`None`: the midpoint), as
    /// `mass M [com at C]` on a `.kin` joint (`.mass(kg)`, `.mass(kg, com)`).
    pub mass: Option<(f64, Option<DVec3>)>,
}

impl JointSpec {
    fn new(kind: JointKind) -> Self {
        Self {
            kind,
            rest: DQuat::IDENTITY,
            limits: Vec::new(),
            swing_twist: None,
            mass: None,
        }
    }

    /// The spec with swing-twist limits changed by `f`; free joints only.
    fn with_swing_twist(&self, f: impl FnOnce(&mut SwingTwist)) -> RhaiResult<JointSpec> {
        if !matches!(self.kind, JointKind::Free) {
            return api(
                format!(
                    "a {} joint takes no swing or twist limit",
                    self.kind.type_name()
                ),
                "swing and twist limit free joints: free().swing(deg(60)).twist(deg(-45), deg(45))",
            );
        }
        let mut out = self.clone();
        let mut st = out.swing_twist.unwrap_or(SwingTwist {
            swing: None,
            twist: None,
        });
        f(&mut st);
        out.swing_twist = Some(st);
        Ok(out)
    }

    /// How many coordinates may carry a limit (free joints and the root: none).
    fn limitable(&self) -> usize {
        if self.kind.has_rotation() {
            0
        } else {
            self.kind.coord_count()
        }
    }

    fn limit_value(&self, d: &Dynamic, what: &str) -> RhaiResult<f64> {
        if self.kind.coord_is_angle() {
            to_angle(d, what)
        } else {
            to_f64(d, what)
        }
    }

    fn push_limit(&mut self, lo: &Dynamic, hi: &Dynamic) -> RhaiResult<()> {
        if self.limits.len() >= self.limitable() {
            return api(
                format!(
                    "a {} joint takes {}; this would be limit {}",
                    self.kind.type_name(),
                    crate::plural::count(self.limitable(), "limit"),
                    self.limits.len() + 1
                ),
                "give one limit per coordinate: hinge 1, universal 2, gimbal 3, translational 1-3, free and root none",
            );
        }
        let (lo, hi) = (
            self.limit_value(lo, "the lower limit")?,
            self.limit_value(hi, "the upper limit")?,
        );
        if !(lo.is_finite() && hi.is_finite()) {
            return api(
                "a limit is not a finite number",
                "limits are finite numbers",
            );
        }
        if lo > hi {
            return api(
                format!("limit {} has lo > hi", self.limits.len() + 1),
                "write a limit as (lo, hi) with lo <= hi",
            );
        }
        self.limits.push(Some(Limit::new(lo, hi)));
        Ok(())
    }
}

/// A joint added to a builder: which builder, its draft handle and its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointHandle {
    builder: u64,
    draft: DraftId,
    name: ImmutableString,
}

#[derive(Debug)]
struct BuilderState {
    id: u64,
    name: String,
    builder: Option<SkeletonBuilder>,
    joints: HashMap<String, DraftId>,
    effectors: Vec<String>,
    /// Segment masses by joint name: `(name, kg, centre)`, the last one given per joint.
    masses: Vec<(String, f64, Option<DVec3>)>,
}

/// A skeleton under construction, shared by its copies.
#[derive(Debug, Clone)]
pub struct BuilderHandle(Arc<Mutex<BuilderState>>);

/// A built skeleton of the model: its index there and the immutable skeleton.
#[derive(Debug, Clone)]
pub struct SkeletonHandle {
    /// Index in the model's skeletons.
    pub index: SkeletonIndex,
    /// The skeleton.
    pub skeleton: Arc<Skeleton>,
}

impl SkeletonHandle {
    /// The id of joint `name`, with "did you mean" suggestions when absent.
    pub(crate) fn joint_id(&self, name: &str) -> RhaiResult<crate::skeleton::JointId> {
        self.skeleton.find(name).map_err(|e| from_skeleton(&e))
    }
}

static NEXT_BUILDER: AtomicU64 = AtomicU64::new(1);

impl BuilderState {
    fn builder(&mut self) -> RhaiResult<&mut SkeletonBuilder> {
        let name = self.name.clone();
        self.builder.as_mut().map_or_else(
            || {
                api(
                    format!("skeleton `{name}` is already built"),
                    "add every joint before calling build()",
                )
            },
            Ok,
        )
    }

    fn parent(&self, d: &Dynamic) -> RhaiResult<DraftId> {
        if let Some(j) = d.clone().try_cast::<JointHandle>() {
            if j.builder != self.id {
                return api(
                    format!(
                        "joint `{}` belongs to another skeleton than `{}`",
                        j.name, self.name
                    ),
                    "a parent must come from the same builder",
                );
            }
            return Ok(j.draft);
        }
        if !d.is_string() {
            return type_error(
                format!(
                    "the parent must be a joint or a joint's name, got {}",
                    describe(d)
                ),
                "pass the handle returned by b.root(...) / b.joint(...), or the joint's name",
            );
        }
        let name = to_str(d, "the parent")?;
        if let Some(id) = self.joints.get(&name) {
            return Ok(*id);
        }
        if self.effectors.contains(&name) {
            return api(
                format!("`{name}` is an effector; an effector cannot have children"),
                "attach the joint to the effector's joint instead",
            );
        }
        let suggestions = closest_names(&name, self.joints.keys().map(String::as_str));
        let help = match suggestions.as_slice() {
            [] => "a parent must be added before its children".to_string(),
            [one] => format!("did you mean `{one}`?"),
            many => format!("did you mean one of {}?", quoted(many)),
        };
        api(
            format!("skeleton `{}` has no joint named `{name}`", self.name),
            help,
        )
    }
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl BuilderHandle {
    fn add(
        &self,
        sink: &SharedSink,
        name: &Dynamic,
        parent: Option<&Dynamic>,
        spec: JointSpec,
        offset: &Dynamic,
    ) -> RhaiResult<JointHandle> {
        let name = to_str(name, "the joint name")?;
        let offset = to_vec3(offset, "the offset")?;
        let max_joints = lock(sink).limits.max_joints;
        let mut st = lock(&self.0);
        let parent = parent.map(|p| st.parent(p)).transpose()?;
        let id = st.id;
        let b = st.builder()?;
        if b.joint_count() >= max_joints {
            return limit(
                format!("a skeleton has at most {max_joints} joints"),
                "build a smaller rig, or raise Limits::max_joints",
            );
        }
        let mut def = JointDef::new(name.clone(), spec.kind, offset)
            .with_rest(spec.rest)
            .with_limits(spec.limits);
        def.swing_twist = spec.swing_twist;
        let draft = match parent {
            None => b.add_root_def(def),
            Some(p) => b.add_joint(p, def),
        }
        .map_err(|e| from_skeleton(&e))?;
        st.joints.insert(name.clone(), draft);
        if let Some((kg, com)) = spec.mass {
            st.masses.push((name.clone(), kg, com));
        }
        Ok(JointHandle {
            builder: id,
            draft,
            name: name.into(),
        })
    }
}

/// The masses given by joint name as `(joint, kg, centre)` of the built skeleton, the last
/// one given for a joint winning.
fn segments_of(
    skeleton: &Skeleton,
    masses: &[(String, f64, Option<DVec3>)],
) -> Vec<(crate::skeleton::JointId, f64, Option<DVec3>)> {
    let mut out: Vec<(crate::skeleton::JointId, f64, Option<DVec3>)> = Vec::new();
    for (name, kg, com) in masses {
        let Ok(j) = skeleton.find(name) else { continue };
        out.retain(|s| s.0 != j);
        out.push((j, *kg, *com));
    }
    out
}

impl BuilderHandle {
    /// `b.mass(joint, kg [, com])`: the mass of `joint`'s segment (a handle or a name; the
    /// root's too), checked at the call as [`crate::ik::balance::MassModel::new`] checks it.
    pub(crate) fn set_mass(&self, joint: &Dynamic, kg: f64, com: Option<DVec3>) -> RhaiResult<()> {
        check_mass(kg, com)?;
        let mut st = lock(&self.0);
        st.builder()?;
        let draft = st.parent(joint)?;
        let Some(name) = st
            .joints
            .iter()
            .find(|(_, d)| **d == draft)
            .map(|(n, _)| n.clone())
        else {
            return api(
                "the joint is not in this skeleton",
                "pass a joint of this builder",
            );
        };
        st.masses.push((name, kg, com));
        Ok(())
    }
}

/// A segment mass as the balance layer takes it ([`crate::ik::balance::SegmentMass::check`]).
pub(crate) fn check_mass(kg: f64, com: Option<DVec3>) -> RhaiResult<()> {
    crate::ik::balance::SegmentMass::check(kg, com).or_else(|why| {
        api(
            why,
            "masses are positive numbers of kilograms: free().mass(2.1) or .mass(2.1, vec3(0, -0.15, 0))",
        )
    })
}

fn spec_to_string(s: &JointSpec) -> String {
    let mut out = s.kind.type_name().to_string();
    if s.rest != DQuat::IDENTITY {
        out.push_str(&format!(" rest {}", fmt_quat(s.rest)));
    }
    if !s.limits.is_empty() {
        out.push_str(&format!(
            " with {}",
            crate::plural::count(s.limits.len(), "limit")
        ));
    }
    out
}

fn validated_kind(kind: JointKind) -> RhaiResult<JointKind> {
    use crate::skeleton::SkeletonError as E;
    let ty = kind.type_name();
    kind.validated(ty).map_err(|e| {
        let (message, help) = match &e {
            E::ZeroAxis { index, .. } if kind.dof() == 1 => (
                format!("the {ty} axis has zero length"),
                "give a non-zero axis, e.g. \"x\" or vec3(1, 0, 0)",
            ),
            E::ZeroAxis { index, .. } => (
                format!("{ty} axis {index} has zero length"),
                "give a non-zero axis, e.g. \"x\" or vec3(1, 0, 0)",
            ),
            E::NotPerpendicular {
                first, second, cos, ..
            } => (
                format!("{ty} axes {first} and {second} are not perpendicular (cos = {cos:.3})"),
                "use perpendicular axes, e.g. universal(\"x\", \"z\")",
            ),
            other => return from_skeleton(other),
        };
        ApiError::new(ScriptErrorKind::Api, message, help).into_rhai()
    })
}

/// Registers the joint-spec constructors, the builder, joints and skeletons.
pub(crate) fn register(engine: &mut Engine, sink: &SharedSink) {
    register_specs(engine);
    engine.register_type_with_name::<BuilderHandle>("SkeletonBuilder");
    engine.register_type_with_name::<JointHandle>("Joint");
    engine.register_type_with_name::<SkeletonHandle>("Skeleton");
    register_builder(engine, sink);
    engine.register_get("name", |b: &mut BuilderHandle| lock(&b.0).name.clone());
    engine.register_get("joint_count", |b: &mut BuilderHandle| {
        lock(&b.0).joints.len() as rhai::INT
    });
    engine.register_fn("has", |b: &mut BuilderHandle, name: &str| {
        lock(&b.0).joints.contains_key(name)
    });
    engine.register_fn("to_string", |b: &mut BuilderHandle| {
        format!("skeleton builder `{}`", lock(&b.0).name)
    });

    engine.register_get("name", |j: &mut JointHandle| j.name.clone());
    engine.register_fn("to_string", |j: &mut JointHandle| {
        format!("joint `{}`", j.name)
    });
    engine.register_fn("to_debug", |j: &mut JointHandle| {
        format!("joint `{}`", j.name)
    });

    register_skeleton_queries(engine);
}

/// The builder's steps: `skeleton(name)`, then `root`, `joint` and `effector`, then
/// `build()`, which hands the skeleton to the run's sink.
fn register_builder(engine: &mut Engine, sink: &SharedSink) {
    engine.register_fn("skeleton", new_builder);
    let s = Arc::clone(sink);
    engine.register_fn(
        "root",
        move |b: &mut BuilderHandle, name: Dynamic, offset: Dynamic| {
            b.add(&s, &name, None, JointSpec::new(JointKind::Root), &offset)
        },
    );
    let s = Arc::clone(sink);
    engine.register_fn(
        "root",
        move |b: &mut BuilderHandle, name: Dynamic, offset: Dynamic, rest: Dynamic| {
            let mut spec = JointSpec::new(JointKind::Root);
            spec.rest = to_quat(&rest, "the rest orientation")?;
            b.add(&s, &name, None, spec, &offset)
        },
    );
    let s = Arc::clone(sink);
    engine.register_fn(
        "joint",
        move |b: &mut BuilderHandle, name: Dynamic, parent: Dynamic, spec: Dynamic, offset: Dynamic| {
            let Some(spec) = spec.clone().try_cast::<JointSpec>() else {
                return type_error(
                    format!("the joint type must be a joint spec, got {}", describe(&spec)),
                    "write hinge(axis), universal(a1, a2), gimbal(\"XYZ\"), free() or translational(axis)",
                );
            };
            b.add(&s, &name, Some(&parent), spec, &offset)
        },
    );
    engine.register_fn("effector", add_effector);
    let s = Arc::clone(sink);
    engine.register_fn(
        "build",
        move |b: &mut BuilderHandle| -> RhaiResult<SkeletonHandle> {
            let (builder, masses) = {
                let mut st = lock(&b.0);
                st.builder()?;
                (st.builder.take(), std::mem::take(&mut st.masses))
            };
            let Some(builder) = builder else {
                return api("the skeleton is already built", "call build() once");
            };
            let skeleton = builder.build().map_err(|e| from_skeleton(&e))?;
            let arc = Arc::new(skeleton.clone());
            let segments = segments_of(&skeleton, &masses);
            let mut sink = lock(&s);
            let index = sink.add_skeleton(skeleton)?;
            if !segments.is_empty() {
                sink.model.masses.push(crate::model::SkeletonMasses {
                    skeleton: index,
                    segments,
                });
            }
            Ok(SkeletonHandle {
                index,
                skeleton: arc,
            })
        },
    );
}

fn register_specs(engine: &mut Engine) {
    engine.register_type_with_name::<JointSpec>("JointSpec");
    engine.register_fn("hinge", |axis: Dynamic| -> RhaiResult<JointSpec> {
        let axis = to_axis(&axis, "the hinge axis")?;
        Ok(JointSpec::new(validated_kind(JointKind::Hinge { axis })?))
    });
    engine.register_fn(
        "universal",
        |a1: Dynamic, a2: Dynamic| -> RhaiResult<JointSpec> {
            let kind = JointKind::Universal {
                axis1: to_axis(&a1, "the first axis")?,
                axis2: to_axis(&a2, "the second axis")?,
            };
            Ok(JointSpec::new(validated_kind(kind)?))
        },
    );
    engine.register_fn("gimbal", |order: Dynamic| -> RhaiResult<JointSpec> {
        Ok(JointSpec::new(JointKind::Gimbal {
            order: parse_order(&order)?,
        }))
    });
    engine.register_fn("free", || JointSpec::new(JointKind::Free));
    engine.register_fn("translational", translational);
    engine.register_fn(
        "limit",
        |s: &mut JointSpec, lo: Dynamic, hi: Dynamic| -> RhaiResult<JointSpec> {
            let mut out = s.clone();
            out.push_limit(&lo, &hi)?;
            Ok(out)
        },
    );
    engine.register_fn(
        "swing",
        |s: &mut JointSpec, a: Dynamic| -> RhaiResult<JointSpec> {
            let a = to_angle(&a, "the swing half-angle")?;
            s.with_swing_twist(|st| st.swing = Some((a, a)))
        },
    );
    engine.register_fn(
        "swing",
        |s: &mut JointSpec, ax: Dynamic, az: Dynamic| -> RhaiResult<JointSpec> {
            let ax = to_angle(&ax, "the swing half-angle about x")?;
            let az = to_angle(&az, "the swing half-angle about z")?;
            s.with_swing_twist(|st| st.swing = Some((ax, az)))
        },
    );
    engine.register_fn(
        "twist",
        |s: &mut JointSpec, lo: Dynamic, hi: Dynamic| -> RhaiResult<JointSpec> {
            let lo = to_angle(&lo, "the lower twist limit")?;
            let hi = to_angle(&hi, "the upper twist limit")?;
            s.with_swing_twist(|st| st.twist = Some(Limit::new(lo, hi)))
        },
    );
    engine.register_fn("limits", with_limits);
    engine.register_fn(
        "rest",
        |s: &mut JointSpec, q: Dynamic| -> RhaiResult<JointSpec> {
            let mut out = s.clone();
            out.rest = to_quat(&q, "the rest orientation")?;
            Ok(out)
        },
    );
    engine.register_get("dof", |s: &mut JointSpec| s.kind.dof() as rhai::INT);
    engine.register_get("type", |s: &mut JointSpec| s.kind.type_name().to_string());
    engine.register_fn("to_string", |s: &mut JointSpec| spec_to_string(s));
    engine.register_fn("to_debug", |s: &mut JointSpec| spec_to_string(s));
}

/// `skeleton(name)`: a builder for a skeleton with a valid name.
fn new_builder(name: Dynamic) -> RhaiResult<BuilderHandle> {
    let name = to_str(&name, "the skeleton name")?;
    if let Err(reason) = validate_name(&name) {
        return api(
            format!("invalid skeleton name `{name}`: {reason}"),
            "names are 1 to 63 bytes, without spaces or `[ ] . : /`",
        );
    }
    Ok(BuilderHandle(Arc::new(Mutex::new(BuilderState {
        id: NEXT_BUILDER.fetch_add(1, Ordering::Relaxed),
        builder: Some(SkeletonBuilder::new(name.clone())),
        name,
        joints: HashMap::new(),
        effectors: Vec::new(),
        masses: Vec::new(),
    }))))
}

/// `b.effector(name, joint, offset)`: a point fixed to `joint` at `offset` (metres, in the
/// joint's frame).
fn add_effector(
    b: &mut BuilderHandle,
    name: Dynamic,
    joint: Dynamic,
    offset: Dynamic,
) -> RhaiResult<()> {
    let name = to_str(&name, "the effector name")?;
    let offset = to_vec3(&offset, "the offset")?;
    let mut st = lock(&b.0);
    let joint = st.parent(&joint)?;
    st.builder()?
        .add_effector(joint, name.clone(), offset)
        .map_err(|e| from_skeleton(&e))?;
    st.effectors.push(name);
    Ok(())
}

/// `translational(axis)` or `translational([a1, a2, a3])`: a joint sliding along 1 to 3
/// orthonormal axes.
fn translational(axes: Dynamic) -> RhaiResult<JointSpec> {
    let list: Vec<DVec3> = match axes.clone().try_cast::<Array>() {
        Some(a)
            if a.iter()
                .all(|x| x.is_string() || x.is::<DVec3>() || x.is_array()) =>
        {
            a.iter()
                .map(|x| to_axis(x, "a slide axis"))
                .collect::<RhaiResult<_>>()?
        }
        _ => vec![to_axis(&axes, "the slide axis")?],
    };
    if list.is_empty() || list.len() > 3 {
        return api(
            format!(
                "a translational joint takes 1 to 3 axes, got {}",
                list.len()
            ),
            "write translational(\"y\") or translational([\"x\", \"z\"])",
        );
    }
    Ok(JointSpec::new(validated_kind(JointKind::translational(
        &list,
    ))?))
}

/// `spec.limits([[lo, hi], (), ...])`: one limit or `()` (unlimited) per coordinate.
fn with_limits(s: &mut JointSpec, list: Array) -> RhaiResult<JointSpec> {
    let mut out = s.clone();
    out.limits.clear();
    for item in &list {
        if item.is_unit() {
            if out.limits.len() >= out.limitable() {
                return api("too many limits for the joint", "give one per coordinate");
            }
            out.limits.push(None);
            continue;
        }
        match item.clone().try_cast::<Array>() {
            Some(pair) if pair.len() == 2 => out.push_limit(&pair[0], &pair[1])?,
            _ => {
                return type_error(
                    format!(
                        "a limit must be a pair [lo, hi] or (), got {}",
                        describe(item)
                    ),
                    "write limits([[deg(-90), deg(90)], ()])",
                );
            }
        }
    }
    Ok(out)
}

/// Names as a Rhai array of strings.
fn names<'a>(names: impl Iterator<Item = &'a str>) -> Array {
    names.map(|n| Dynamic::from(n.to_string())).collect()
}

fn register_skeleton_queries(engine: &mut Engine) {
    engine.register_get("name", |s: &mut SkeletonHandle| {
        s.skeleton.name().to_string()
    });
    engine.register_get("joint_count", |s: &mut SkeletonHandle| {
        s.skeleton.len() as rhai::INT
    });
    engine.register_get("effector_count", |s: &mut SkeletonHandle| {
        s.skeleton.effectors().len() as rhai::INT
    });
    engine.register_get("dof", |s: &mut SkeletonHandle| {
        s.skeleton.q_len() as rhai::INT
    });
    engine.register_fn("joint_names", |s: &mut SkeletonHandle| {
        names(s.skeleton.joints().iter().map(|j| j.name()))
    });
    engine.register_fn("effector_names", |s: &mut SkeletonHandle| {
        names(s.skeleton.effectors().iter().map(|e| e.name()))
    });
    engine.register_fn("has", |s: &mut SkeletonHandle, name: &str| {
        s.skeleton.find_point(name).is_ok()
    });
    engine.register_fn("type_of_joint", |s: &mut SkeletonHandle, name: &str| {
        let id = s.joint_id(name)?;
        RhaiResult::Ok(s.skeleton.joint(id).kind().type_name().to_string())
    });
    engine.register_fn("parent", |s: &mut SkeletonHandle, name: &str| {
        let id = s.joint_id(name)?;
        RhaiResult::Ok(s.skeleton.joint(id).parent().map_or(Dynamic::UNIT, |p| {
            s.skeleton.joint(p).name().to_string().into()
        }))
    });
    engine.register_fn("layout", |s: &mut SkeletonHandle| -> Array {
        crate::pose::q_layout(&s.skeleton)
            .into_iter()
            .map(|e| Dynamic::from(e.label))
            .collect()
    });
    engine.register_fn("to_string", |s: &mut SkeletonHandle| {
        format!(
            "skeleton `{}` ({} joints, {} DOF)",
            s.skeleton.name(),
            s.skeleton.len(),
            s.skeleton.q_len()
        )
    });
}
