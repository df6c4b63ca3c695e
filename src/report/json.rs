//! The `eval --json` document: world-space results of a [`Model`].
//!
//! Schema (language issue): `{"skeletons": {S: {"joints": [{"name", "parent", "type",
//! "dof"}]}}, "poses": {P: {"skeleton": S, "joints": {J: {"position": [x,y,z], "rotation":
//! [w,x,y,z]}}, "solve"?: {...}}}, "animations": {A: {"skeleton": S, "fps": F, "frames":
//! [{"t": sec, "joints": {J: {...}}}]}}}`, plus `"metrics"` on request (`pins`, `goals`,
//! `contacts`, and `balance`: each balanced solve's CoM and its distance from the support). Joints include
//! effectors (type `effector`, dof 0). Rotations are written `(w, x, y, z)`.

use serde_json::{Map, Value, json};

use crate::fk::{WorldTransforms, forward};
use crate::math::quat_to_wxyz;
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

/// Rounds away float noise below 1e-12 so that outputs are stable across platforms, and
/// maps non-finite numbers (which the model never holds) to `null` rather than invalid JSON.
fn num(x: f64) -> Value {
    if !x.is_finite() {
        return Value::Null;
    }
    let r = if x.abs() < 1e-12 { 0.0 } else { x };
    json!(r)
}

fn skeleton_json(s: &Skeleton) -> Value {
    let mut joints: Vec<Value> = s
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name(),
                "parent": j.parent().map(|p| s.joint(p).name()),
                "type": j.kind().type_name(),
                "dof": j.dof(),
            })
        })
        .collect();
    for e in s.effectors() {
        joints.push(json!({"name": e.name(), "parent": s.joint(e.joint()).name(), "type": "effector", "dof": 0}));
    }
    json!({ "joints": joints })
}

/// World position and rotation of every joint and effector of `pose`, keyed by name.
fn joints_json(s: &Skeleton, pose: &Pose, world: &mut WorldTransforms) -> Value {
    forward(s, pose, world);
    let mut out = Map::new();
    let mut put = |name: &str, p: PointId| {
        let pos = world.position(p);
        let rot = quat_to_wxyz(world.rotation(p));
        out.insert(
            name.to_string(),
            json!({
                "position": [num(pos.x), num(pos.y), num(pos.z)],
                "rotation": rot.iter().map(|&c| num(c)).collect::<Vec<_>>(),
            }),
        );
    };
    for id in s.joint_ids() {
        put(s.joint(id).name(), PointId::Joint(id));
    }
    for (k, e) in s.effectors().iter().enumerate() {
        if let Some(id) = s.effector_id(k) {
            put(e.name(), PointId::Effector(id));
        }
    }
    Value::Object(out)
}

/// The whole `eval --json` document for `model`; `metrics` adds the pin/goal metrics.
#[must_use]
pub fn model_json(model: &Model, metrics: bool) -> Value {
    let mut skeletons = Map::new();
    for s in &model.skeletons {
        skeletons.insert(s.name().to_string(), skeleton_json(s));
    }
    let mut m = Metrics::default();
    let poses = poses_json(model, &mut m.balances);
    let mut animations = Map::new();
    for a in &model.animations {
        let Some(s) = model.skeleton(a.skeleton) else {
            continue;
        };
        let mut world = WorldTransforms::new(s);
        let frames: Vec<Value> = a
            .times
            .iter()
            .zip(&a.frames)
            .map(|(t, pose)| json!({"t": num(*t), "joints": joints_json(s, pose, &mut world)}))
            .collect();
        animations.insert(
            a.name.clone(),
            json!({"skeleton": s.name(), "fps": num(a.fps), "frames": frames}),
        );
        m.add_animation(a);
    }
    let mut doc = Map::new();
    doc.insert("skeletons".into(), Value::Object(skeletons));
    doc.insert("poses".into(), Value::Object(poses));
    doc.insert("animations".into(), Value::Object(animations));
    if metrics {
        doc.insert(
            "metrics".into(),
            json!({"pins": m.pins, "goals": m.goals, "contacts": m.contacts, "balance": m.balances}),
        );
    }
    Value::Object(doc)
}

/// The `poses` object: each pose's skeleton, joints and solve report; a solve with a balance
/// adds its entry to `balances`.
fn poses_json(model: &Model, balances: &mut Vec<Value>) -> Map<String, Value> {
    let mut poses = Map::new();
    for p in &model.poses {
        let Some(s) = model.skeleton(p.skeleton) else {
            continue;
        };
        let mut world = WorldTransforms::new(s);
        let mut entry = Map::new();
        entry.insert("skeleton".into(), json!(s.name()));
        entry.insert("joints".into(), joints_json(s, &p.pose, &mut world));
        if let Some(r) = &p.solve {
            entry.insert(
                "solve".into(),
                json!({
                    "method": r.method,
                    "converged": r.converged,
                    "iterations": r.iterations,
                    "position_error": num(r.position_error),
                    "orientation_error": num(r.orientation_error),
                    "stop_reason": r.stop_reason,
                }),
            );
            if let Some(b) = &r.balance {
                balances.push(json!({
                    "pose": p.name, "frames": 1, "unit": "m",
                    "com": [num(b.com.x), num(b.com.y), num(b.com.z)],
                    "distance_max": num(b.distance), "met": b.met,
                }));
            }
        }
        poses.insert(p.name.clone(), Value::Object(entry));
    }
    poses
}

/// The lists of the `metrics` object, filled pose by pose, then animation by animation.
#[derive(Default)]
struct Metrics {
    pins: Vec<Value>,
    goals: Vec<Value>,
    contacts: Vec<Value>,
    balances: Vec<Value>,
}

impl Metrics {
    /// The pins, contacts, balance spans and goals of animation `a`.
    fn add_animation(&mut self, a: &crate::model::BakedAnimation) {
        for (animation, p) in a.pins.iter().map(|p| (&p.animation, &p.held)) {
            self.pins.push(json!({
                "animation": animation, "effector": p.measured.effector_name,
                "range": [num(p.measured.range[0]), num(p.measured.range[1])], "blend": num(p.measured.blend),
                "frames": p.measured.frames, "unit": "m",
                "drift_max": num(p.drift_max), "drift_max_without": num(p.drift_max_without),
            }));
        }
        for c in &a.contacts {
            self.contacts.push(json!({
                "animation": c.animation, "effector": c.effector,
                "range": [num(c.range[0]), num(c.range[1])], "frames": c.frames,
            }));
        }
        for (animation, b) in a.balance.iter().map(|b| (&b.animation, &b.held)) {
            self.balances.push(json!({
                "animation": animation, "support": b.support,
                "range": [num(b.range[0]), num(b.range[1])], "frames": b.frames, "unit": "m",
                "tolerance": num(b.tolerance), "distance_max": num(b.distance_max),
                "worst_time": num(b.worst_time), "frames_outside": b.frames_outside,
                "distance_max_without": num(b.distance_max_without),
            }));
        }
        for (animation, g) in a.goals.iter().map(|g| (&g.animation, &g.reached)) {
            self.goals.push(json!({
                "animation": animation, "effector": g.measured.effector_name,
                "range": [num(g.measured.range[0]), num(g.measured.range[1])], "blend": num(g.measured.blend),
                "frames": g.measured.frames, "unit": "m", "error_max": num(g.error_max),
                "worst_time": num(g.worst_time), "frames_missed": g.frames_missed,
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{NamedPose, SkeletonIndex};

    #[test]
    fn arm_pose_positions() {
        let s = crate::rigs::hinge_chain(2, 0.5).unwrap();
        let mut pose = Pose::rest(&s);
        pose.set_coords(&s, s.find("j0").unwrap(), &[std::f64::consts::FRAC_PI_2])
            .unwrap();
        let model = Model {
            skeletons: vec![s],
            poses: vec![NamedPose {
                name: "bent".into(),
                skeleton: SkeletonIndex(0),
                pose,
                solve: None,
            }],
            animations: vec![],
            masses: vec![],
        };
        let doc = model_json(&model, true);
        // j0 at y = 0.5 rotates +90° about X: the rest of the chain points along +Z.
        let tip = &doc["poses"]["bent"]["joints"]["tip"]["position"];
        assert!((tip[1].as_f64().unwrap() - 0.5).abs() < 1e-12);
        assert!((tip[2].as_f64().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(doc["skeletons"]["chain2"]["joints"][3]["type"], "effector");
        assert!(doc["metrics"]["pins"].as_array().unwrap().is_empty());
    }
}
