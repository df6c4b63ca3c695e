//! `kinema import` of large files, made in memory so that no big fixture is needed: one
//! iteration is the whole import but the files (read the bytes, write the script, check
//! it, as `kinema::import::import_script` does).
//!
//! - `gltf_chain_20000`: a GLB of a 20,000-node chain, one skin over all of it with inverse
//!   bind matrices, and a 5-frame animation: the root's translation and a rotation on every
//!   10th node (2,000 channels, one sampler each as Blender writes them, all on one time
//!   accessor and 8 shared rotation accessors).
//! - `gltf_wide_20000`: the same with every node a child of the root (a crowd's flat rig).
//! - `bvh_20000`: a BVH chain of 20,000 joints (a 6-channel root and 3 rotation channels a
//!   joint) with 5 frames of 60,000 values.
#![allow(clippy::unwrap_used)]

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinema::export::{BvhReadOptions, Imported, read_bvh_str, read_gltf_slice, to_glb};

/// Nodes (or BVH joints) of every input.
const N: usize = 20_000;
/// Frames of every input's animation.
const FRAMES: usize = 5;

/// A GLB of `n` nodes: a chain (`wide` false) or all children of node 0, a skin over all
/// of them with their inverse bind matrices, and a `FRAMES`-frame animation.
fn gltf(n: usize, wide: bool) -> Vec<u8> {
    let parent = |i: usize| if wide { 0 } else { i - 1 };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 1..n {
        children[parent(i)].push(i);
    }
    let mut world_y = vec![1.0f32; n];
    for i in 1..n {
        world_y[i] = world_y[parent(i)] + 0.01;
    }
    let nodes: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let y = if i == 0 { 1.0 } else { 0.01 };
            let mut node =
                serde_json::json!({"name": format!("n{i}"), "translation": [0.0, y, 0.0]});
            if !children[i].is_empty() {
                node["children"] = serde_json::json!(children[i]);
            }
            node
        })
        .collect();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |values: &[f32], count: usize, ty: &str, bounds: bool| {
        let offset = bin.len();
        for v in values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": values.len() * 4}),
        );
        let mut a = serde_json::json!({"bufferView": views.len() - 1, "componentType": 5126,
            "count": count, "type": ty});
        if bounds {
            a["min"] = serde_json::json!([values[0]]);
            a["max"] = serde_json::json!([values[values.len() - 1]]);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let ibm: Vec<f32> = world_y
        .iter()
        .flat_map(|y| {
            [
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -y, 0.0, 1.0,
            ]
        })
        .collect();
    let ibm = add(&ibm, n, "MAT4", false);
    let times: Vec<f32> = (0..FRAMES).map(|k| k as f32 / 30.0).collect();
    let times = add(&times, FRAMES, "SCALAR", true);
    let moves: Vec<f32> = (0..FRAMES)
        .flat_map(|k| [0.1 * k as f32, 1.0, 0.0])
        .collect();
    let moves = add(&moves, FRAMES, "VEC3", false);
    let turns: Vec<usize> = (0..8)
        .map(|s| {
            let q: Vec<f32> = (0..FRAMES)
                .flat_map(|k| {
                    let half = 0.025 * (s + 1) as f32 * ((k + s) as f32).sin();
                    [half.sin(), 0.0, 0.0, half.cos()]
                })
                .collect();
            add(&q, FRAMES, "VEC4", false)
        })
        .collect();
    let mut samplers = vec![serde_json::json!({"input": times, "output": moves})];
    let mut channels =
        vec![serde_json::json!({"sampler": 0, "target": {"node": 0, "path": "translation"}})];
    for i in (1..n).step_by(10) {
        samplers.push(serde_json::json!({"input": times, "output": turns[i % 8]}));
        channels.push(serde_json::json!({"sampler": samplers.len() - 1,
            "target": {"node": i, "path": "rotation"}}));
    }
    let doc = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes,
        "skins": [{"joints": (0..n).collect::<Vec<_>>(), "inverseBindMatrices": ibm}],
        "animations": [{"name": "wave", "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": bin.len()}], "bufferViews": views, "accessors": accessors
    });
    to_glb(&serde_json::to_vec(&doc).unwrap(), &bin)
}

/// A BVH chain of `n` joints with `FRAMES` frames.
fn bvh(n: usize) -> String {
    let mut s = String::from(
        "HIERARCHY\nROOT j0\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n",
    );
    for i in 1..n {
        let _ = write!(
            s,
            "JOINT j{i}\n{{\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
        );
    }
    s.push_str("End Site\n{\n  OFFSET 0 1 0\n}\n");
    for _ in 0..n {
        s.push_str("}\n");
    }
    let _ = write!(s, "MOTION\nFrames: {FRAMES}\nFrame Time: 0.0333333\n");
    for k in 0..FRAMES {
        let _ = write!(s, "{} 90 0 1 2 3", 0.1 * k as f64);
        for i in 1..n {
            let _ = write!(
                s,
                " {} {} 0",
                ((i * 7 + k) % 40) as f64 - 20.0,
                ((i + k) % 10) as f64 * 0.5
            );
        }
        s.push('\n');
    }
    s
}

/// The rest of `kinema import` after the read: the script, checked.
fn script(imported: &Imported, source: &str) -> usize {
    let (text, _) = kinema::import::imported_text(imported, source, None).unwrap();
    kinema::lang::check_source("out.kin", &text).unwrap();
    text.len()
}

fn bench(c: &mut Criterion) {
    let chain = gltf(N, false);
    let wide = gltf(N, true);
    let motion = bvh(N);
    let mut g = c.benchmark_group("import");
    g.sample_size(10);
    g.bench_function("gltf_chain_20000", |b| {
        b.iter(|| {
            script(
                &read_gltf_slice(black_box(&chain), None).unwrap(),
                "chain.glb",
            )
        })
    });
    g.bench_function("gltf_wide_20000", |b| {
        b.iter(|| {
            script(
                &read_gltf_slice(black_box(&wide), None).unwrap(),
                "wide.glb",
            )
        })
    });
    g.bench_function("bvh_20000", |b| {
        b.iter(|| {
            let imported = read_bvh_str(black_box(&motion), &BvhReadOptions::default()).unwrap();
            script(&imported, "chain.bvh")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
