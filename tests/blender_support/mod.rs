//! Test support for tests/blender_import.rs: Blender's own evaluation (rig_eval.json) and an
//! evaluator of a glTF file's node tree written from the glTF 2.0 specification alone
//! (§3.11 animation samplers, Appendix C spline interpolation), independent of Kinema's
//! reader, to tell where Blender's file is itself right.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DMat4, DQuat, DVec3};
use serde_json::Value;

/// The fixtures' folder.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blender")
}

/// One time of Blender's evaluation: bone heads, +Y up, metres.
pub struct Sample {
    pub time: f64,
    pub frame: f64,
    /// Armature space (whole frames only).
    pub armature: Option<HashMap<String, DVec3>>,
    /// World space (the armature object's motion included).
    pub world: HashMap<String, DVec3>,
}

/// Blender's evaluation: fps, key frames and the samples.
pub struct Eval {
    pub fps: f64,
    pub key_frames: Vec<f64>,
    pub samples: Vec<Sample>,
}

fn points(v: &Value) -> HashMap<String, DVec3> {
    v.as_object()
        .unwrap()
        .iter()
        .map(|(k, p)| {
            let a: Vec<f64> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            (k.clone(), DVec3::new(a[0], a[1], a[2]))
        })
        .collect()
}

pub fn blender_eval() -> Eval {
    let text = std::fs::read_to_string(fixtures().join("rig_eval.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    Eval {
        fps: v["fps"].as_f64().unwrap(),
        key_frames: v["key_frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect(),
        samples: v["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| Sample {
                time: s["time"].as_f64().unwrap(),
                frame: s["frame"].as_f64().unwrap(),
                armature: (!s["armature"].is_null()).then(|| points(&s["armature"])),
                world: points(&s["world"]),
            })
            .collect(),
    }
}

/// A glTF file's nodes and animation, evaluated from the specification.
pub struct GltfFile {
    names: Vec<String>,
    parent: Vec<Option<usize>>,
    rest: Vec<(DVec3, DQuat, DVec3)>,
    channels: Vec<Channel>,
}

struct Channel {
    node: usize,
    path: String,
    interpolation: String,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
}

fn base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    } as u32;
    let s = s.trim_end_matches('=').as_bytes();
    let mut out = Vec::new();
    for chunk in s.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= val(c) << (18 - 6 * k);
        }
        let b = acc.to_be_bytes();
        out.extend_from_slice(&b[1..chunk.len()]);
    }
    out
}

impl GltfFile {
    pub fn open(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        let uri = v["buffers"][0]["uri"].as_str().unwrap();
        let buffer = base64(uri.split_once(";base64,").unwrap().1);
        let accessor = |i: usize| -> Vec<Vec<f64>> {
            let a = &v["accessors"][i];
            let view = &v["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
            assert_eq!(
                a["componentType"].as_u64(),
                Some(5126),
                "float accessors only"
            );
            let width = match a["type"].as_str().unwrap() {
                "SCALAR" => 1,
                "VEC3" => 3,
                "VEC4" => 4,
                t => panic!("type {t}"),
            };
            let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
                + a["byteOffset"].as_u64().unwrap_or(0) as usize;
            let stride = view["byteStride"]
                .as_u64()
                .map_or(4 * width, |s| s as usize);
            (0..a["count"].as_u64().unwrap() as usize)
                .map(|e| {
                    (0..width)
                        .map(|c| {
                            let o = start + e * stride + 4 * c;
                            f64::from(f32::from_le_bytes(buffer[o..o + 4].try_into().unwrap()))
                        })
                        .collect()
                })
                .collect()
        };
        let nodes = v["nodes"].as_array().unwrap();
        let mut parent = vec![None; nodes.len()];
        let f = |x: &Value, d: &[f64]| -> Vec<f64> {
            x.as_array().map_or(d.to_vec(), |a| {
                a.iter().map(|y| y.as_f64().unwrap()).collect()
            })
        };
        let mut rest = Vec::new();
        for (i, n) in nodes.iter().enumerate() {
            for c in n["children"].as_array().into_iter().flatten() {
                parent[c.as_u64().unwrap() as usize] = Some(i);
            }
            let t = f(&n["translation"], &[0.0; 3]);
            let r = f(&n["rotation"], &[0.0, 0.0, 0.0, 1.0]);
            let s = f(&n["scale"], &[1.0; 3]);
            rest.push((
                DVec3::new(t[0], t[1], t[2]),
                DQuat::from_xyzw(r[0], r[1], r[2], r[3]),
                DVec3::new(s[0], s[1], s[2]),
            ));
        }
        let anim = &v["animations"][0];
        let channels = anim["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                let s = &anim["samplers"][c["sampler"].as_u64().unwrap() as usize];
                Channel {
                    node: c["target"]["node"].as_u64().unwrap() as usize,
                    path: c["target"]["path"].as_str().unwrap().into(),
                    interpolation: s["interpolation"].as_str().unwrap_or("LINEAR").into(),
                    times: accessor(s["input"].as_u64().unwrap() as usize)
                        .into_iter()
                        .map(|x| x[0])
                        .collect(),
                    values: accessor(s["output"].as_u64().unwrap() as usize),
                }
            })
            .collect();
        Self {
            names: nodes
                .iter()
                .map(|n| n["name"].as_str().unwrap_or("").to_string())
                .collect(),
            parent,
            rest,
            channels,
        }
    }

    /// The sampler of `c` at `t` (glTF 2.0 §3.11 and Appendix C).
    fn sample(c: &Channel, t: f64) -> Vec<f64> {
        let cubic = c.interpolation == "CUBICSPLINE";
        let value = |k: usize| c.values[if cubic { 3 * k + 1 } else { k }].clone();
        let n = c.times.len();
        if t <= c.times[0] {
            return value(0);
        }
        if t >= c.times[n - 1] {
            return value(n - 1);
        }
        let k = c.times.iter().rposition(|x| *x <= t).unwrap();
        let (t0, t1) = (c.times[k], c.times[k + 1]);
        let (dt, u) = (t1 - t0, (t - t0) / (t1 - t0));
        let (a, b) = (value(k), value(k + 1));
        match c.interpolation.as_str() {
            "STEP" => a,
            "LINEAR" if a.len() == 4 => {
                let qa = DQuat::from_xyzw(a[0], a[1], a[2], a[3]);
                let qb = DQuat::from_xyzw(b[0], b[1], b[2], b[3]);
                let q = qa.slerp(qb, u);
                vec![q.x, q.y, q.z, q.w]
            }
            "LINEAR" => a.iter().zip(&b).map(|(x, y)| x + (y - x) * u).collect(),
            _ => {
                let (bk, ak1) = (&c.values[3 * k + 2], &c.values[3 * (k + 1)]);
                let (u2, u3) = (u * u, u * u * u);
                (0..a.len())
                    .map(|i| {
                        (2.0 * u3 - 3.0 * u2 + 1.0) * a[i]
                            + (u3 - 2.0 * u2 + u) * dt * bk[i]
                            + (-2.0 * u3 + 3.0 * u2) * b[i]
                            + (u3 - u2) * dt * ak1[i]
                    })
                    .collect()
            }
        }
    }

    /// The world position of every named node at time `t`.
    pub fn world_positions(&self, t: f64) -> HashMap<String, DVec3> {
        let mut local = self.rest.clone();
        for c in &self.channels {
            let v = Self::sample(c, t);
            let l = &mut local[c.node];
            match c.path.as_str() {
                "translation" => l.0 = DVec3::new(v[0], v[1], v[2]),
                "rotation" => l.1 = DQuat::from_xyzw(v[0], v[1], v[2], v[3]).normalize(),
                "scale" => l.2 = DVec3::new(v[0], v[1], v[2]),
                _ => {}
            }
        }
        let world = |mut i: usize| {
            let mut m = DMat4::IDENTITY;
            loop {
                let (t, r, s) = local[i];
                m = DMat4::from_scale_rotation_translation(s, r, t) * m;
                match self.parent[i] {
                    Some(p) => i = p,
                    None => return m,
                }
            }
        };
        (0..self.names.len())
            .map(|i| (self.names[i].clone(), world(i).w_axis.truncate()))
            .collect()
    }
}
