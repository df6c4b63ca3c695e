//! `kinema import` on glTF laid out the way Blender and three.js write it, built here by code
//! so that the expected world positions come from this file's own evaluation of the node
//! tree (glTF 2.0 spec §3.5 node transforms, §3.11 animation interpolation), not from the
//! importer:
//!
//! - an `Armature` node above the skin's joints with a rotation, a 0.01 scale (centimetres)
//!   and a translation;
//! - a node given by `matrix` instead of TRS; a non-joint leaf node (`Head_end`);
//! - the skin's joints listed out of hierarchy order, no `skeleton` property;
//! - names that are not identifiers (`mixamorig:Hips`, `Bone.001`, `Left-Foot`);
//! - two animations; LINEAR, STEP and CUBICSPLINE samplers; an animated translation on a
//!   non-root joint (a guessed joint type);
//! - the same document as a `.gltf` with a `data:` URI buffer and as a `.glb` with the
//!   buffer in its BIN chunk.
//!
//! The shipped fixtures (tests/fixtures) go through the command too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DMat4, DQuat, DVec3, DVec4};
use serde_json::{Value, json};

const TOL: f64 = 1e-5;

fn kinema(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Imports `file` to `file.kin` through the CLI and returns the script text and its
/// `eval --json`.
fn import_and_eval(file: &Path) -> (String, Value) {
    let kin = PathBuf::from(format!("{}.kin", file.display()));
    let (ok, _, err) = kinema(&[
        "import",
        file.to_str().unwrap(),
        "-o",
        kin.to_str().unwrap(),
    ]);
    assert!(ok, "import {}: {err}", file.display());
    let (ok, json, err) = kinema(&["eval", "--json", kin.to_str().unwrap()]);
    assert!(ok, "eval {}: {err}", kin.display());
    (
        std::fs::read_to_string(&kin).unwrap(),
        serde_json::from_str(&json).unwrap(),
    )
}

/// f32 as the file stores it.
fn f(x: f64) -> f64 {
    f64::from(x as f32)
}

fn q32(q: DQuat) -> DQuat {
    DQuat::from_xyzw(f(q.x), f(q.y), f(q.z), f(q.w))
}

fn v32(v: DVec3) -> DVec3 {
    DVec3::new(f(v.x), f(v.y), f(v.z))
}

/// One node of the test scene: rest TRS (or matrix) and children.
struct Node {
    name: &'static str,
    t: DVec3,
    r: DQuat,
    s: f64,
    matrix: Option<DMat4>,
    children: Vec<usize>,
}

impl Node {
    fn local(&self, t: Option<DVec3>, r: Option<DQuat>) -> DMat4 {
        self.matrix.unwrap_or_else(|| {
            DMat4::from_scale_rotation_translation(
                DVec3::splat(self.s),
                r.unwrap_or(self.r),
                t.unwrap_or(self.t),
            )
        })
    }
}

fn scene() -> Vec<Node> {
    let n = |name, t: DVec3, r: DQuat, children: Vec<usize>| Node {
        name,
        t: v32(t),
        r: q32(r.normalize()),
        s: 1.0,
        matrix: None,
        children,
    };
    let spine = DMat4::from_rotation_translation(
        q32(DQuat::from_rotation_y(20f64.to_radians())),
        DVec3::new(0.0, 10.0, 0.0),
    );
    vec![
        Node {
            s: 0.01,
            ..n(
                "Armature",
                DVec3::new(0.2, 0.0, 0.1),
                DQuat::from_rotation_y(30f64.to_radians()) * DQuat::from_rotation_x(0.1),
                vec![1],
            )
        },
        n(
            "mixamorig:Hips",
            DVec3::new(0.0, 95.0, 0.0),
            DQuat::IDENTITY,
            vec![2, 4],
        ),
        Node {
            matrix: Some(spine),
            ..n("mixamorig:Spine", DVec3::ZERO, DQuat::IDENTITY, vec![3])
        },
        n(
            "Bone.001",
            DVec3::new(0.0, 15.0, 0.0),
            DQuat::from_rotation_z(10f64.to_radians()),
            vec![5],
        ),
        n(
            "mixamorig:LeftUpLeg",
            DVec3::new(8.0, -5.0, 0.0),
            DQuat::from_rotation_x(5f64.to_radians()),
            vec![6],
        ),
        n(
            "Head_end",
            DVec3::new(0.0, 10.0, 0.0),
            DQuat::IDENTITY,
            vec![],
        ),
        n(
            "Left-Foot",
            DVec3::new(0.0, -40.0, 0.0),
            DQuat::IDENTITY,
            vec![],
        ),
    ]
}

/// Skin joints, deliberately not in hierarchy order.
const SKIN: [usize; 5] = [6, 3, 1, 4, 2];

/// An animation channel: node, path, interpolation, key times, values (for CUBICSPLINE:
/// in-tangent, value, out-tangent per key).
struct Channel {
    node: usize,
    path: &'static str,
    interp: &'static str,
    times: Vec<f64>,
    values: Vec<DVec4>,
}

fn animations() -> Vec<(&'static str, Vec<Channel>)> {
    let grid: Vec<f64> = (0..5).map(|k| k as f64 * 0.25).collect();
    let hips_t = grid
        .iter()
        .map(|t| DVec4::new(0.0, 95.0 + 2.0 * (TAU * t).sin(), 10.0 * t, 0.0))
        .collect();
    let hips_r = grid
        .iter()
        .map(|t| DVec4::from(DQuat::from_rotation_y(0.35 * (TAU * t).sin())))
        .collect();
    let leg_v1 = DQuat::from_rotation_x(40f64.to_radians());
    let walk = vec![
        Channel {
            node: 1,
            path: "translation",
            interp: "LINEAR",
            times: grid.clone(),
            values: hips_t,
        },
        Channel {
            node: 1,
            path: "rotation",
            interp: "LINEAR",
            times: grid.clone(),
            values: hips_r,
        },
        Channel {
            node: 3,
            path: "rotation",
            interp: "STEP",
            times: vec![0.0, 0.5],
            values: vec![
                DVec4::from(DQuat::from_rotation_z(10f64.to_radians())),
                DVec4::from(DQuat::from_rotation_z(-25f64.to_radians())),
            ],
        },
        Channel {
            node: 4,
            path: "rotation",
            interp: "CUBICSPLINE",
            times: vec![0.0, 1.0],
            values: vec![
                DVec4::ZERO,
                DVec4::from(DQuat::IDENTITY),
                DVec4::new(0.3, 0.0, 0.0, 0.0),
                DVec4::new(0.2, 0.1, 0.0, 0.0),
                DVec4::from(leg_v1),
                DVec4::ZERO,
            ],
        },
    ];
    let idle = vec![
        Channel {
            node: 3,
            path: "rotation",
            interp: "LINEAR",
            times: vec![0.0, 0.5, 1.0],
            values: [0.0, 0.4, 0.0]
                .iter()
                .map(|a| DVec4::from(DQuat::from_rotation_x(*a)))
                .collect(),
        },
        Channel {
            node: 6,
            path: "translation",
            interp: "LINEAR",
            times: vec![0.0, 0.5, 1.0],
            values: [-40.0, -35.0, -40.0]
                .iter()
                .map(|y| DVec4::new(0.0, *y, 2.0, 0.0))
                .collect(),
        },
    ];
    vec![("Walk", walk), ("Idle", idle)]
}

fn c32(c: &Channel) -> Vec<DVec4> {
    c.values
        .iter()
        .map(|v| DVec4::new(f(v.x), f(v.y), f(v.z), f(v.w)))
        .collect()
}

/// A channel's value at `t` (glTF 2.0 spec, Appendix C: interpolation).
fn sample(c: &Channel, t: f64) -> DVec4 {
    let v = c32(c);
    let cubic = c.interp == "CUBICSPLINE";
    let value = |k: usize| if cubic { v[3 * k + 1] } else { v[k] };
    let n = c.times.len();
    let k = c.times.iter().rposition(|&tk| tk <= t + 1e-12).unwrap_or(0);
    if k + 1 >= n || c.interp == "STEP" {
        return value(k.min(n - 1));
    }
    let (t0, t1) = (c.times[k], c.times[k + 1]);
    let td = t1 - t0;
    let s = (t - t0) / td;
    match c.interp {
        "CUBICSPLINE" => {
            let (s2, s3) = (s * s, s * s * s);
            value(k) * (2.0 * s3 - 3.0 * s2 + 1.0)
                + v[3 * k + 2] * td * (s3 - 2.0 * s2 + s)
                + value(k + 1) * (-2.0 * s3 + 3.0 * s2)
                + v[3 * (k + 1)] * td * (s3 - s2)
        }
        _ if c.path == "rotation" => {
            DVec4::from(DQuat::from_vec4(value(k)).slerp(DQuat::from_vec4(value(k + 1)), s))
        }
        _ => value(k).lerp(value(k + 1), s),
    }
}

/// World positions (metres) of every node but the armature at time `t` of `channels`.
fn expected(nodes: &[Node], channels: &[Channel], t: f64) -> BTreeMap<usize, DVec3> {
    let mut out = BTreeMap::new();
    let mut stack = vec![(0usize, DMat4::IDENTITY)];
    while let Some((i, parent)) = stack.pop() {
        let mut tr = None;
        let mut rot = None;
        for c in channels.iter().filter(|c| c.node == i) {
            let v = sample(c, t);
            if c.path == "translation" {
                tr = Some(v.truncate());
            } else {
                rot = Some(DQuat::from_vec4(v).normalize());
            }
        }
        let world = parent * nodes[i].local(tr, rot);
        if i != 0 {
            out.insert(i, world.w_axis.truncate());
        }
        for &c in &nodes[i].children {
            stack.push((c, world));
        }
    }
    out
}

/// Appends f32 little-endian numbers as one buffer view and accessor.
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn push(&mut self, data: &[f64], kind: &str, min_max: bool) -> usize {
        let offset = self.bytes.len();
        for x in data {
            self.bytes.extend_from_slice(&(*x as f32).to_le_bytes());
        }
        let width = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => 16,
        };
        self.views
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4}));
        let mut acc = json!({"bufferView": self.views.len() - 1, "componentType": 5126,
            "count": data.len() / width, "type": kind});
        if min_max {
            let lo = data.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = data.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            acc["min"] = json!([lo as f32]);
            acc["max"] = json!([hi as f32]);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }
}

/// The document (buffer without `uri`) and its binary data.
fn document() -> (Value, Vec<u8>) {
    let nodes = scene();
    let mut bin = Bin {
        bytes: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    // Inverse bind matrices: the inverse world matrices at rest (column-major).
    let rest = expected(&nodes, &[], 0.0);
    let mut world_rest = vec![DMat4::IDENTITY; nodes.len()];
    let mut stack = vec![(0usize, DMat4::IDENTITY)];
    while let Some((i, parent)) = stack.pop() {
        world_rest[i] = parent * nodes[i].local(None, None);
        for &c in &nodes[i].children {
            stack.push((c, world_rest[i]));
        }
    }
    assert!((world_rest[5].w_axis.truncate() - rest[&5]).length() < 1e-12);
    let ibm: Vec<f64> = SKIN
        .iter()
        .flat_map(|&j| world_rest[j].inverse().to_cols_array())
        .collect();
    let ibm_acc = bin.push(&ibm, "MAT4", false);
    let mut anims = Vec::new();
    for (name, channels) in animations() {
        let mut samplers = Vec::new();
        let mut chans = Vec::new();
        for c in &channels {
            let input = bin.push(&c.times, "SCALAR", true);
            let width = if c.path == "rotation" { 4 } else { 3 };
            let data: Vec<f64> = c
                .values
                .iter()
                .flat_map(|v| v.to_array().into_iter().take(width))
                .collect();
            let output = bin.push(&data, if width == 4 { "VEC4" } else { "VEC3" }, false);
            samplers.push(json!({"input": input, "output": output, "interpolation": c.interp}));
            chans.push(
                json!({"sampler": samplers.len() - 1, "target": {"node": c.node, "path": c.path}}),
            );
        }
        anims.push(json!({"name": name, "channels": chans, "samplers": samplers}));
    }
    let gnodes: Vec<Value> = nodes
        .iter()
        .map(|n| {
            let mut v = json!({"name": n.name});
            if let Some(m) = n.matrix {
                v["matrix"] = json!(m.to_cols_array().map(|x| x as f32));
            } else {
                v["translation"] = json!(n.t.to_array().map(|x| x as f32));
                if n.r != DQuat::IDENTITY {
                    v["rotation"] = json!(n.r.to_array().map(|x| x as f32));
                }
                if n.s != 1.0 {
                    v["scale"] = json!([n.s as f32, n.s as f32, n.s as f32]);
                }
            }
            if !n.children.is_empty() {
                v["children"] = json!(n.children);
            }
            v
        })
        .collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "Khronos glTF Blender I/O (layout imitated by a Kinema test)"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": gnodes,
        "skins": [{"name": "Armature", "joints": SKIN, "inverseBindMatrices": ibm_acc}],
        "animations": anims,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.bytes.len()}],
    });
    (doc, bin.bytes)
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A GLB container (glTF 2.0 spec §4.4), written here rather than by the exporter.
fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |mut v: Vec<u8>, byte: u8| {
        while !v.len().is_multiple_of(4) {
            v.push(byte);
        }
        v
    };
    let json = pad(json.to_vec(), b' ');
    let bin = pad(bin.to_vec(), 0);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
    out
}

/// The Kinema identifier each node should end up as.
fn ident(node: &str) -> String {
    node.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn position(v: &Value) -> DVec3 {
    let p: Vec<f64> = v["position"]
        .as_array()
        .unwrap_or_else(|| panic!("no position in {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    DVec3::new(p[0], p[1], p[2])
}

fn check_blender_style(text: &str, doc: &Value) {
    let nodes = scene();
    // Names that are not identifiers are mangled, and the original kept in a comment.
    assert!(text.contains("// Named `Left-Foot` in the file."), "{text}");
    assert!(
        text.contains("`mixamorig_Hips` is `mixamorig:Hips` in the file (Kinema's name rules)"),
        "{text}"
    );
    // The animated translation of a non-root joint is a guess the script states.
    let guess = text
        .lines()
        .take_while(|l| !l.contains("joint Left_Foot"))
        .any(|l| {
            l.trim_start().starts_with("//")
                && l.contains("Left-Foot")
                && l.contains("translational")
        });
    assert!(guess, "{text}");
    assert!(text.contains("interpolate * linear"));
    let joints = doc["skeletons"]["Armature"]["joints"].as_array().unwrap();
    let kind = |n: &str| {
        joints
            .iter()
            .find(|j| j["name"] == n)
            .map(|j| j["type"].as_str().unwrap().to_owned())
    };
    assert_eq!(
        kind("Left_Foot").as_deref(),
        Some("translational"),
        "{joints:?}"
    );
    assert_eq!(kind("Bone_001").as_deref(), Some("free"));
    assert_eq!(kind("Head_end").as_deref(), Some("effector"));
    let mut worst: f64 = 0.0;
    for (name, channels) in animations() {
        let frames = doc["animations"][name]["frames"]
            .as_array()
            .unwrap_or_else(|| panic!("animation {name} missing: {doc}"));
        // Sampled at a common rate whose grid holds the keys (Walk's CUBICSPLINE channel
        // also densely between its 5 keys); every frame is checked against the file below.
        assert!(
            frames.len() > if name == "Walk" { 5 } else { 3 },
            "{name}: {}",
            frames.len()
        );
        for fr in frames {
            let t = fr["t"].as_f64().unwrap();
            for (i, p) in expected(&nodes, &channels, t) {
                let got = position(&fr["joints"][ident(nodes[i].name)]);
                let err = (got - p).length();
                worst = worst.max(err);
                assert!(
                    err < TOL,
                    "{name} t = {t} `{}`: {got} vs {p}",
                    nodes[i].name
                );
            }
        }
    }
    println!("Blender-style file: max world joint error {worst:.3e} m");
}

#[test]
fn blender_style_gltf_with_data_uri_and_glb_with_bin_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let (mut doc, bin) = document();
    let glb_path = dir.path().join("armature.glb");
    std::fs::write(&glb_path, glb(&serde_json::to_vec(&doc).unwrap(), &bin)).unwrap();
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64(&bin)
    ));
    let gltf_path = dir.path().join("armature.gltf");
    std::fs::write(&gltf_path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    for path in [&gltf_path, &glb_path] {
        let (text, json) = import_and_eval(path);
        check_blender_style(&text, &json);
    }
}

/// The shipped fixtures (made by tests/fixtures/make_gltf_fixtures.py with their own
/// expected positions) through the command.
#[test]
fn shipped_fixtures_through_the_command() {
    let dir = tempfile::tempdir().unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    for (file, expected) in [
        ("blender_style.gltf", "blender_style.expected.json"),
        ("three_style.gltf", "three_style.expected.json"),
        ("three_style.glb", "three_style.expected.json"),
    ] {
        // Copied, so the `.kin` lands in the temporary folder (the .bin goes along).
        for f in [file, "blender_style.bin"] {
            std::fs::copy(fixtures.join(f), dir.path().join(f)).unwrap();
        }
        let (_, doc) = import_and_eval(&dir.path().join(file));
        let exp: Value =
            serde_json::from_str(&std::fs::read_to_string(fixtures.join(expected)).unwrap())
                .unwrap();
        let anims = doc["animations"].as_object().unwrap();
        let frames = anims.values().next().unwrap()["frames"].as_array().unwrap();
        let mut checked = 0;
        for (k, t) in exp["times"].as_array().unwrap().iter().enumerate() {
            let t = t.as_f64().unwrap();
            let Some(fr) = frames
                .iter()
                .find(|fr| (fr["t"].as_f64().unwrap() - t).abs() < 1e-6)
            else {
                continue;
            };
            for (name, series) in exp["points"].as_object().unwrap() {
                let got = &fr["joints"][ident(name)];
                if !got.is_object() {
                    continue;
                }
                let e = series[k].as_array().unwrap();
                let e = DVec3::new(
                    e[0].as_f64().unwrap(),
                    e[1].as_f64().unwrap(),
                    e[2].as_f64().unwrap(),
                );
                assert!(
                    (position(got) - e).length() < TOL,
                    "{file} `{name}` t = {t}"
                );
                checked += 1;
            }
        }
        assert!(checked >= 8, "{file}: only {checked} points compared");
    }
}
