//! Poses from Rhai: `let p = pose(sk); p.set("elbow", deg(-45)); save_pose("reach", p);`
//! plus world-space queries by forward kinematics (`p.position("hand")`).
//!
//! A pose is a value, like a Rhai array: `p.set(...)` changes the variable it is called
//! on; a function that changes a pose returns it.

use std::sync::Arc;

use glam::{DQuat, DVec3};
use rhai::{Array, Dynamic, Engine, INT, Map};

use super::api_error::{RhaiResult, api, from_skeleton, type_error};
use super::api_skeleton::SkeletonHandle;
use super::sink::{SharedSink, lock};
use super::value::{Angle, describe, to_angle, to_f64, to_quat, to_str, to_vec3};
use crate::fk::WorldTransforms;
use crate::math::quat_to_euler;
use crate::model::NamedPose;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind};

/// A pose of one built skeleton.
#[derive(Debug, Clone)]
pub struct PoseValue {
    /// The skeleton posed.
    pub skeleton: SkeletonHandle,
    /// Its coordinates.
    pub pose: Pose,
}

impl PoseValue {
    /// The rest pose of `skeleton`.
    #[must_use]
    pub fn rest(skeleton: SkeletonHandle) -> Self {
        let pose = Pose::rest(&skeleton.skeleton);
        Self { skeleton, pose }
    }

    /// Sets joint `name` from a script value whose shape depends on the joint's type.
    pub(crate) fn set(&mut self, name: &str, value: &Dynamic) -> RhaiResult<()> {
        let id = self.skeleton.joint_id(name)?;
        let kind = *self.skeleton.skeleton.joint(id).kind();
        match kind {
            JointKind::Root => self.set_root(id, name, value),
            JointKind::Free => {
                let q = to_quat(value, &format!("free joint `{name}`'s value"))?;
                self.set_rotation(id, q)
            }
            JointKind::Hinge { .. } => {
                let a = to_angle(value, &format!("hinge `{name}`'s value"))?;
                self.set_coords(id, &[a])
            }
            JointKind::Universal { .. } => {
                let v = angles(value, 2, name, "universal")?;
                self.set_coords(id, &v)
            }
            JointKind::Gimbal { order } => {
                if value.is::<DQuat>() {
                    let q = to_quat(value, "the rotation")?;
                    self.set_coords(id, &quat_to_euler(order, q))
                } else {
                    let v = angles(value, 3, name, "gimbal")?;
                    self.set_coords(id, &v)
                }
            }
            JointKind::Translational { count, .. } => {
                let v = slides(value, count, name)?;
                self.set_coords(id, &v)
            }
        }
    }

    /// Sets the root from a vec3 (position), a quat (orientation) or a map of both.
    fn set_root(&mut self, id: JointId, name: &str, value: &Dynamic) -> RhaiResult<()> {
        if value.is::<DVec3>() {
            let p = to_vec3(value, "the root position")?;
            return self.set_coords(id, &p.to_array());
        }
        if value.is::<DQuat>() {
            let q = to_quat(value, "the root orientation")?;
            return self.set_rotation(id, q);
        }
        let Some(m) = value.clone().try_cast::<Map>() else {
            return type_error(
                format!(
                    "the root `{name}` takes a vector or a quaternion, got {}",
                    describe(value)
                ),
                "a vec3 sets its position, a quat its orientation",
            );
        };
        for (k, v) in &m {
            match k.as_str() {
                "position" => {
                    let p = to_vec3(v, "the root position")?;
                    self.set_coords(id, &p.to_array())?;
                }
                "rotation" => self.set_rotation(id, to_quat(v, "the root orientation")?)?,
                other => {
                    return api(
                        format!("a root takes `position` and `rotation`, not `{other}`"),
                        "write #{ position: vec3(x, y, z), rotation: quat(w, x, y, z) }",
                    );
                }
            }
        }
        Ok(())
    }

    fn set_coords(&mut self, id: JointId, v: &[f64]) -> RhaiResult<()> {
        self.pose
            .set_coords(&self.skeleton.skeleton, id, v)
            .map_err(|e| from_skeleton(&e))
    }

    fn set_rotation(&mut self, id: JointId, q: DQuat) -> RhaiResult<()> {
        self.pose
            .set_rotation(&self.skeleton.skeleton, id, q)
            .map_err(|e| from_skeleton(&e))
    }

    /// Joint `name`'s value in the shape [`set`](Self::set) takes.
    pub(crate) fn get(&self, name: &str) -> RhaiResult<Dynamic> {
        let sk = &self.skeleton.skeleton;
        let id = self.skeleton.joint_id(name)?;
        let coords = self.pose.coords(sk, id);
        let angles_of = || -> Array { coords.iter().map(|a| Dynamic::from(Angle(*a))).collect() };
        Ok(match sk.joint(id).kind() {
            JointKind::Root => {
                let mut m = Map::new();
                let p = DVec3::new(
                    coords.first().copied().unwrap_or(0.0),
                    coords.get(1).copied().unwrap_or(0.0),
                    coords.get(2).copied().unwrap_or(0.0),
                );
                m.insert("position".into(), Dynamic::from(p));
                m.insert("rotation".into(), Dynamic::from(self.pose.rotation(sk, id)));
                Dynamic::from_map(m)
            }
            JointKind::Free => Dynamic::from(self.pose.rotation(sk, id)),
            JointKind::Hinge { .. } => Dynamic::from(Angle(coords.first().copied().unwrap_or(0.0))),
            JointKind::Universal { .. } | JointKind::Gimbal { .. } => {
                Dynamic::from_array(angles_of())
            }
            JointKind::Translational { count: 1, .. } => {
                Dynamic::from(coords.first().copied().unwrap_or(0.0))
            }
            JointKind::Translational { .. } => {
                Dynamic::from_array(coords.iter().map(|c| Dynamic::from(*c)).collect())
            }
        })
    }

    pub(crate) fn world(&self) -> WorldTransforms {
        WorldTransforms::compute(&self.skeleton.skeleton, &self.pose)
    }

    pub(crate) fn point(&self, name: &str) -> RhaiResult<crate::skeleton::PointId> {
        self.skeleton
            .skeleton
            .find_point(name)
            .map_err(|e| from_skeleton(&e))
    }
}

fn angles(value: &Dynamic, n: usize, name: &str, ty: &str) -> RhaiResult<Vec<f64>> {
    let Some(a) = value.clone().try_cast::<Array>() else {
        return type_error(
            format!(
                "{ty} `{name}` takes an array of {n} angles, got {}",
                describe(value)
            ),
            if n == 2 {
                "write [deg(10), deg(-5)]"
            } else {
                "write [deg(10), deg(0), deg(-5)] (in the joint's order) or a quat"
            },
        );
    };
    if a.len() != n {
        return api(
            format!("{ty} `{name}` takes {n} angles, got {}", a.len()),
            "give one angle per axis, in the joint's order",
        );
    }
    a.iter().map(|x| to_angle(x, "an angle")).collect()
}

/// The slides (metres) of translational joint `name` with `count` axes: a number, or an
/// array of one per axis.
fn slides(value: &Dynamic, count: usize, name: &str) -> RhaiResult<Vec<f64>> {
    let v: Vec<f64> = match value.clone().try_cast::<Array>() {
        Some(a) => a
            .iter()
            .map(|x| to_f64(x, "a slide"))
            .collect::<RhaiResult<_>>()?,
        None => vec![to_f64(value, &format!("translational `{name}`'s value"))?],
    };
    if v.len() != count {
        return api(
            format!(
                "translational `{name}` has {count} axes, got {} numbers",
                v.len()
            ),
            "give one slide (metres) per axis",
        );
    }
    Ok(v)
}

/// Registers poses, their setters and getters, FK queries and `save_pose`.
pub(crate) fn register(engine: &mut Engine, sink: &SharedSink) {
    engine.register_type_with_name::<PoseValue>("Pose");
    engine.register_fn("pose", |s: SkeletonHandle| PoseValue::rest(s));
    engine.register_fn("rest_pose", |s: &mut SkeletonHandle| {
        PoseValue::rest(s.clone())
    });
    engine.register_fn("set", |p: &mut PoseValue, name: Dynamic, v: Dynamic| {
        p.set(&to_str(&name, "the joint name")?, &v)
    });
    engine.register_fn(
        "with_joint",
        |p: &mut PoseValue, name: Dynamic, v: Dynamic| -> RhaiResult<PoseValue> {
            let mut out = p.clone();
            out.set(&to_str(&name, "the joint name")?, &v)?;
            Ok(out)
        },
    );
    engine.register_fn("get", |p: &mut PoseValue, name: Dynamic| {
        p.get(&to_str(&name, "the joint name")?)
    });
    engine.register_get("skeleton", |p: &mut PoseValue| p.skeleton.clone());
    engine.register_fn("q", |p: &mut PoseValue| -> Array {
        p.pose
            .to_q(&p.skeleton.skeleton)
            .into_iter()
            .map(Dynamic::from)
            .collect()
    });
    engine.register_fn("set_q", |p: &mut PoseValue, q: Array| -> RhaiResult<()> {
        let q: Vec<f64> = q
            .iter()
            .map(|x| to_f64(x, "an entry of q"))
            .collect::<RhaiResult<_>>()?;
        let sk = Arc::clone(&p.skeleton.skeleton);
        p.pose.set_q(&sk, &q).map_err(|e| from_skeleton(&e))
    });
    engine.register_fn("clamp", |p: &mut PoseValue| {
        let sk = Arc::clone(&p.skeleton.skeleton);
        p.pose.clamp_to_limits(&sk);
    });
    engine.register_fn("violations", |p: &mut PoseValue| -> Array {
        let sk = &p.skeleton.skeleton;
        p.pose
            .limit_violations(sk, 1e-9)
            .into_iter()
            .map(|v| Dynamic::from(format!("{}[{}]", sk.joint(v.joint).name(), v.coord)))
            .collect()
    });
    register_fk(engine);
    engine.register_fn("to_string", |p: &mut PoseValue| {
        format!("pose of `{}`", p.skeleton.skeleton.name())
    });
    engine.register_get("dof", |p: &mut PoseValue| {
        p.skeleton.skeleton.q_len() as INT
    });
    let s = Arc::clone(sink);
    engine.register_fn(
        "save_pose",
        move |name: Dynamic, p: PoseValue| -> RhaiResult<()> {
            let name = to_str(&name, "the pose name")?;
            lock(&s).add_pose(NamedPose {
                name,
                skeleton: p.skeleton.index,
                pose: p.pose,
                solve: None,
            })
        },
    );
}

/// The world-space queries by forward kinematics: `p.position(name)`, `p.rotation(name)`
/// and `p.fk()`.
fn register_fk(engine: &mut Engine) {
    engine.register_fn(
        "position",
        |p: &mut PoseValue, name: &str| -> RhaiResult<DVec3> {
            let point = p.point(name)?;
            Ok(p.world().position(point))
        },
    );
    engine.register_fn(
        "rotation",
        |p: &mut PoseValue, name: &str| -> RhaiResult<DQuat> {
            let point = p.point(name)?;
            Ok(p.world().rotation(point))
        },
    );
    engine.register_fn("fk", fk);
}

/// `p.fk()`: every joint's and effector's world position and rotation, by name.
fn fk(p: &mut PoseValue) -> Map {
    let sk = &p.skeleton.skeleton;
    let world = p.world();
    let mut out = Map::new();
    let mut add = |name: &str, point| {
        let mut m = Map::new();
        m.insert("position".into(), Dynamic::from(world.position(point)));
        m.insert("rotation".into(), Dynamic::from(world.rotation(point)));
        out.insert(name.into(), Dynamic::from_map(m));
    };
    for id in sk.joint_ids() {
        add(sk.joint(id).name(), crate::skeleton::PointId::Joint(id));
    }
    for (i, e) in sk.effectors().iter().enumerate() {
        add(
            e.name(),
            crate::skeleton::PointId::Effector(crate::skeleton::EffectorId::from_index(i)),
        );
    }
    out
}
