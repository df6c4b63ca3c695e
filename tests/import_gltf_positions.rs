//! Every glTF content error says where in the file it is, as a JSON path with the accessor
//! and the key where one is meant: `animations[0].samplers[1].input (accessor 2), key 1`.
//! A key time of 3e38 s (past the frame budget at any rate) said only `animation `a`: sampling
//! asks for ...`: which of the file's animations, channels, accessors and keys it was, the user
//! had to find alone.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::process::Command;

use export_support::gltf_json::{Animation, Channel, document, rotation};
use kinema::export::{FilePosition, ImportError, read_gltf_slice};
use serde_json::{Value, json};

fn nodes() -> Value {
    json!([{"name": "hips", "children": [1]}, {"name": "knee", "translation": [0, -0.5, 0], "children": [2]},
           {"name": "foot", "translation": [0, -0.5, 0]}])
}

/// A file of two animations: `idle` (accessors 0, 1), and `walk` with a good rotation
/// channel on `hips` (accessors 2, 3) and then `second` (accessors 4, 5).
fn file(second: Channel) -> Vec<u8> {
    let doc = document(
        nodes(),
        json!([{"name": "leg", "joints": [0, 1, 2]}]),
        &[
            Animation {
                name: Some("idle"),
                extras: None,
                channels: vec![rotation(0, &[0.0, 1.0])],
            },
            Animation {
                name: Some("walk"),
                extras: None,
                channels: vec![rotation(0, &[0.0, 0.5, 1.0]), second],
            },
        ],
    );
    serde_json::to_vec(&doc).unwrap()
}

fn path_of(e: &ImportError) -> String {
    match e.position() {
        Some(FilePosition::JsonPath(p)) => p.clone(),
        other => panic!("{e}: no JSON path ({other:?})"),
    }
}

/// The key time errors of a sampler's input name the animation's sampler, its input
/// accessor and the key; the value count error the output accessor and the input's.
#[test]
fn key_time_errors_name_the_sampler_the_accessor_and_the_key() {
    let cases = [
        (
            rotation(1, &[0.0, 1.0, 0.5, 2.0]),
            "animations[1].samplers[1].input (accessor 4), key 2",
            "key 2 at 0.5 s is not after key 1 at 1 s",
        ),
        (
            rotation(1, &[-1.0, 1.0]),
            "animations[1].samplers[1].input (accessor 4), key 0",
            "a negative key time (-1 s)",
        ),
        (
            rotation(1, &[]),
            "animations[1].samplers[1].input (accessor 4)",
            "an animation input without keys",
        ),
        (
            Channel {
                values: vec![0.0, 0.0, 0.0, 1.0],
                ..rotation(1, &[0.0, 1.0])
            },
            "animations[1].samplers[1].output (accessor 5)",
            "1 values for 2 keys (input accessor 4)",
        ),
        (
            rotation(1, &[0.0, f32::NAN, 1.0]),
            "accessors[4]",
            "element 1 is not a finite number (read as animations[1].samplers[1].input)",
        ),
    ];
    for (channel, at, says) in cases {
        let e = read_gltf_slice(&file(channel), None).unwrap_err();
        assert_eq!(path_of(&e), at, "{e}");
        assert!(e.to_string().contains(says), "{e}");
    }
    // A channel naming a sampler the animation does not have.
    let mut doc: Value = serde_json::from_slice(&file(rotation(1, &[0.0, 1.0]))).unwrap();
    doc["animations"][1]["channels"][1]["sampler"] = json!(5);
    let e = read_gltf_slice(&serde_json::to_vec(&doc).unwrap(), None).unwrap_err();
    assert_eq!(path_of(&e), "animations[1].channels[1].sampler", "{e}");
    assert!(
        e.to_string()
            .contains("sampler 5 does not exist (the animation has 2)"),
        "{e}"
    );
}

fn kinema(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A key at 3e38 s, in the second channel of the second animation: the diagnostic names
/// the animation by index and name, the key, and points at its sampler's input accessor and
/// its channel; a key near the budget but within it is not blamed.
#[test]
fn a_key_past_the_frame_budget_is_named_where_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("far.gltf");
    std::fs::write(&input, file(rotation(1, &[0.0, 2.0, 3e38]))).unwrap();
    let out = dir.path().join("far.kin");
    let (code, _, err) = kinema(&[
        "import",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    let mut lines = err.lines();
    let first = lines.next().unwrap();
    assert!(
        first.starts_with("error[kinema::import]: cannot import `"),
        "{err}"
    );
    assert!(
        first.contains("animation `walk` (animations[1] `walk` in the file), key 4 at 3.000e38 s:"),
        "{err}"
    );
    assert!(first.contains("--max-frames"), "{err}");
    let at = lines.next().unwrap();
    assert!(
        at.ends_with(
            "far.gltf: at animations[1].samplers[1].input (accessor 4), key 2 (channels[1])"
        ),
        "{err}"
    );
    assert!(!out.exists());
}

/// A skeleton error names the node the joint was read from (an offset past f64: scales of
/// 1e30 nested eleven times).
#[test]
fn a_joint_past_f64_names_its_node() {
    let mut nodes = Vec::new();
    for k in 0..12 {
        let mut n =
            json!({"name": format!("n{k}"), "scale": [1e30, 1e30, 1e30], "translation": [0, 1, 0]});
        if k < 11 {
            n["children"] = json!([k + 1]);
        }
        nodes.push(n);
    }
    let joints: Vec<usize> = (0..12).collect();
    let doc = document(
        json!(nodes),
        json!([{"name": "tower", "joints": joints}]),
        &[],
    );
    let e = read_gltf_slice(&serde_json::to_vec(&doc).unwrap(), None).unwrap_err();
    let at = path_of(&e);
    assert!(at.starts_with("nodes["), "{e}");
    assert!(e.to_string().contains("not a finite number"), "{e}");
}
