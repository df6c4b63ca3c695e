//! Small glTF documents written by hand for the importer's tests: nodes as JSON, and
//! animations whose key times and values go into one `data:` URI buffer, each channel with
//! its own sampler, input accessor and output accessor (in that order, so channel `c` of
//! the document's channels, counted over all animations, reads accessors `2c` and `2c + 1`).

use serde_json::{Value, json};

/// One channel: the node it animates, its path, its key times and values (f32, as a file
/// holds them), its interpolation.
pub struct Channel {
    pub node: usize,
    pub path: &'static str,
    pub times: Vec<f32>,
    pub values: Vec<f32>,
    pub interpolation: &'static str,
}

/// A LINEAR rotation channel of `node` turning about Y by 0.1 rad per key.
pub fn rotation(node: usize, times: &[f32]) -> Channel {
    Channel {
        node,
        path: "rotation",
        times: times.to_vec(),
        values: (0..times.len())
            .flat_map(|k| {
                let h = 0.05 * k as f32;
                [0.0, h.sin(), 0.0, h.cos()]
            })
            .collect(),
        interpolation: "LINEAR",
    }
}

/// One animation: its name (none: unnamed), its `extras` (none: no member), its channels.
pub struct Animation {
    pub name: Option<&'static str>,
    pub extras: Option<Value>,
    pub channels: Vec<Channel>,
}

/// The document of `nodes` (every node no other lists as a child is in the scene),
/// `skins` (a JSON array, maybe empty) and `animations`.
pub fn document(nodes: Value, skins: Value, animations: &[Animation]) -> Value {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push = |data: &[f32], ty: &str, bounds: bool| {
        let offset = bin.len();
        for x in data {
            bin.extend_from_slice(&x.to_le_bytes());
        }
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4}));
        let width = match ty {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut a = json!({"bufferView": views.len() - 1, "componentType": 5126,
                           "count": data.len() / width, "type": ty});
        if bounds && !data.is_empty() {
            let lo = data.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            a["min"] = json!([lo]);
            a["max"] = json!([hi]);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let mut anims = Vec::new();
    for a in animations {
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for ch in &a.channels {
            let input = push(&ch.times, "SCALAR", true);
            let ty = if ch.path == "rotation" {
                "VEC4"
            } else {
                "VEC3"
            };
            let output = push(&ch.values, ty, false);
            samplers.push(json!({"input": input, "output": output,
                                 "interpolation": ch.interpolation}));
            channels.push(json!({"sampler": samplers.len() - 1,
                                 "target": {"node": ch.node, "path": ch.path}}));
        }
        let mut anim = json!({"samplers": samplers, "channels": channels});
        if let Some(n) = a.name {
            anim["name"] = json!(n);
        }
        if let Some(x) = &a.extras {
            anim["extras"] = x.clone();
        }
        anims.push(anim);
    }
    let count = nodes.as_array().map_or(0, Vec::len);
    let children: Vec<u64> = nodes
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|n| n["children"].as_array().cloned().unwrap_or_default())
        .filter_map(|c| c.as_u64())
        .collect();
    let scene: Vec<usize> = (0..count)
        .filter(|i| !children.contains(&(*i as u64)))
        .collect();
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": scene}],
        "nodes": nodes,
    });
    if skins.as_array().is_some_and(|s| !s.is_empty()) {
        doc["skins"] = skins;
    }
    if !anims.is_empty() {
        doc["animations"] = json!(anims);
        doc["buffers"] = json!([{"byteLength": bin.len(), "uri": data_uri(&bin)}]);
        doc["bufferViews"] = json!(views);
        doc["accessors"] = json!(accessors);
    }
    doc
}

/// `bytes` as a base64 `data:` URI (RFC 4648 §4, padded).
fn data_uri(bytes: &[u8]) -> String {
    const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::from("data:application/octet-stream;base64,");
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
