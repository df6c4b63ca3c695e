//! The JSON the page needs beside the `.glb`: each skeleton's joints, effectors and rest
//! pose, the script's poses as local TRS per joint (the page poses the glTF nodes with
//! them), and each animation's timing, pins and IK goals (the markers, with their ranges).
//!
//! Schema: `{"skeletons": [{"name", "root", "joints": [J], "effectors": [E], "rest": POSE}],
//! "poses": [{"name", "skeleton", "joints": POSE}], "animations": [{"name", "skeleton",
//! "fps", "start", "end", "frames", "pins": [{"effector", "range", "position",
//! "drift_max"}], "goals": [{"effector", "range", "error_max"}]}]}` where `POSE` is
//! `{J: {"t": [x, y, z], "r": [x, y, z, w]}}`: translation in metres in the parent's frame,
//! rotation as glTF and three.js store it (x, y, z, w). Times in seconds, lengths in metres.

use serde_json::{Map, Value, json};

use crate::export::local_trs;
use crate::fk::WorldTransforms;
use crate::model::{BakedAnimation, Model};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

fn pose_json(s: &Skeleton, pose: &Pose) -> Value {
    let mut out = Map::new();
    for joint in s.joints() {
        let (t, r) = local_trs(joint, pose);
        out.insert(
            joint.name().to_string(),
            json!({"t": [t.x, t.y, t.z], "r": [r.x, r.y, r.z, r.w]}),
        );
    }
    Value::Object(out)
}

/// The frame of `a` nearest to time `t` (s).
fn frame_at(a: &BakedAnimation, t: f64) -> Option<&Pose> {
    let k = a
        .times
        .iter()
        .enumerate()
        .min_by(|(_, x), (_, y)| (*x - t).abs().total_cmp(&(*y - t).abs()))?;
    a.frames.get(k.0)
}

fn animation_json(s: &Skeleton, a: &BakedAnimation) -> Value {
    let pins: Vec<Value> = a
        .pins
        .iter()
        .map(|p| &p.held)
        .map(|p| {
            // The pinned spot: where the effector is when the pin reaches full weight.
            let position = s.find_point(&p.measured.effector_name).ok().and_then(|id| {
                let pose = frame_at(a, p.measured.range[0])?;
                let w = WorldTransforms::compute(s, pose).position(id);
                Some([w.x, w.y, w.z])
            });
            json!({"effector": p.measured.effector_name, "range": p.measured.range, "position": position,
                   "drift_max": p.drift_max})
        })
        .collect();
    let goals: Vec<Value> = a
        .goals
        .iter()
        .map(|g| &g.reached)
        .map(|g| json!({"effector": g.measured.effector_name, "range": g.measured.range, "error_max": g.error_max}))
        .collect();
    json!({
        "name": a.name,
        "skeleton": s.name(),
        "fps": a.fps,
        "start": a.times.first().copied().unwrap_or(0.0),
        "end": a.times.last().copied().unwrap_or(0.0),
        "frames": a.frames.len(),
        "pins": pins,
        "goals": goals,
    })
}

/// The scene document of `model`.
#[must_use]
pub fn scene_json(model: &Model) -> Value {
    let skeletons: Vec<Value> = model
        .skeletons
        .iter()
        .map(|s| {
            json!({
                "name": s.name(),
                "root": s.joints().first().map(|j| j.name()),
                "joints": s.joints().iter().map(|j| j.name()).collect::<Vec<_>>(),
                "effectors": s.effectors().iter().map(|e| e.name()).collect::<Vec<_>>(),
                "rest": pose_json(s, &Pose::rest(s)),
            })
        })
        .collect();
    let poses: Vec<Value> = model
        .poses
        .iter()
        .filter_map(|p| {
            let s = model.skeleton(p.skeleton)?;
            Some(json!({"name": p.name, "skeleton": s.name(), "joints": pose_json(s, &p.pose)}))
        })
        .collect();
    let animations: Vec<Value> = model
        .animations
        .iter()
        .filter_map(|a| Some(animation_json(model.skeleton(a.skeleton)?, a)))
        .collect();
    json!({"skeletons": skeletons, "poses": poses, "animations": animations})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walk_lists_its_poses_animation_and_pins() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin");
        let (model, _) = crate::lang::load_file(&path).unwrap();
        let v = scene_json(&model);
        assert_eq!(v["skeletons"][0]["name"], "human");
        assert_eq!(v["skeletons"][0]["root"], "hips");
        let poses: Vec<&str> = v["poses"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert!(
            poses.contains(&"contact_l") && poses.contains(&"r_passing"),
            "{poses:?}"
        );
        let walk = &v["animations"][0];
        assert_eq!(walk["name"], "walk");
        assert_eq!(walk["fps"], 60.0);
        assert_eq!(walk["end"], 1.0);
        let pins = walk["pins"].as_array().unwrap();
        assert_eq!(pins.len(), 6);
        assert_eq!(pins[0]["effector"], "l_sole");
        assert_eq!(pins[0]["range"][1], 0.55);
        // The left sole is on the ground (y near 0) when its pin holds.
        let y = pins[0]["position"][1].as_f64().unwrap();
        assert!(y.abs() < 0.05, "{y}");
        // contact_l puts the hips at (0, 0.94, 0).
        let contact = v["poses"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == "contact_l")
            .unwrap();
        assert_eq!(contact["joints"]["hips"]["t"][1], 0.94);
    }
}
