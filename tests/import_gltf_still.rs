//! A joint that holds still in a glTF file holds still in the imported script: recovering a
//! joint's local from world matrices leaves noise (1e-18 on a value the file holds
//! exactly), which made every joint of an animated chain a key in every frame and wrote
//! rests such as `quat(1, 0, 6.9e-18, 0)`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use kinema::export::BvhReadOptions;
use kinema::import::import_script;
use serde_json::json;

use export_support::gltf_json::{Animation, document, rotation};

/// The script `kinema import` writes for the glTF document `doc`.
fn imported(doc: &serde_json::Value) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chain.gltf");
    std::fs::write(&path, serde_json::to_vec(doc).unwrap()).unwrap();
    import_script(&path, "chain.kin", &BvhReadOptions::default(), None)
        .unwrap_or_else(|_| panic!("the chain imports"))
        .text
}

#[test]
fn only_the_turning_joint_is_keyed_and_rests_carry_no_noise() {
    // A chain of five nodes, each turned and moved at rest; only the top one is animated.
    let q = |a: f64| {
        let (s, c) = (a / 2.0).sin_cos();
        json!([s * 0.6, s * 0.8, 0.0, c])
    };
    let nodes = json!([
        {"name": "top", "translation": [0.1, 1.0, 0.0], "rotation": q(0.3), "children": [1]},
        {"name": "a", "translation": [0.0, 0.4, 0.1], "rotation": q(-0.7), "children": [2]},
        {"name": "b", "translation": [0.2, 0.3, 0.0], "children": [3]},
        {"name": "c", "translation": [0.0, 0.5, -0.1], "rotation": q(1.1), "children": [4]},
        {"name": "tip", "translation": [0.0, 0.2, 0.0]}
    ]);
    let times: Vec<f32> = (0..24).map(|k| k as f32 / 24.0).collect();
    let take = Animation {
        name: Some("swing"),
        extras: None,
        channels: vec![rotation(0, &times)],
    };
    let text = imported(&document(nodes, json!([]), &[take]));
    for still in ["a", "b", "c", "tip"] {
        assert!(
            !text.contains(&format!("    {still} = ")),
            "`{still}` holds still but is keyed:\n{text}"
        );
    }
    assert!(text.contains("top.orientation = "), "{text}");
    // No number of the skeleton (offsets and rests, which the file holds exactly) is a
    // rounding error's size. (The root's keys are `rest * (inverse(rest) * q)`: the pose
    // is relative to the rest, the script's root orientation is not.)
    let skeleton = &text[..text.find("animation ").unwrap()];
    for word in skeleton.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-')) {
        if let Ok(x) = word.parse::<f64>() {
            assert!(x == 0.0 || x.abs() > 1e-12, "`{word}` in:\n{skeleton}");
        }
    }
}
