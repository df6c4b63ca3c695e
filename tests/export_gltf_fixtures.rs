//! glTF import of files laid out the way Blender and three.js write them (fixtures made by
//! tests/fixtures/make_gltf_fixtures.py, with world positions computed there independently),
//! and malformed files: errors with a JSON path or line/column, never a panic.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::{Path, PathBuf};

use export_support::named_points;
use kinema::export::{FilePosition, ImportError, Interpolation, read_gltf, read_gltf_slice};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn sanitized(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_whitespace() || "[].:/".contains(c) {
                '_'
            } else {
                c
            }
        })
        .collect()
}

/// Checks every expected point that the import has, and that `required` are among them.
fn check_against_expected(file: &str, expected: &str, required: &[&str]) {
    let imported = read_gltf(&fixture(file)).unwrap();
    let exp: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture(expected)).unwrap()).unwrap();
    let times: Vec<f64> = exp["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(imported.skeletons.len(), 1, "{file}");
    let anim = &imported.animations[0];
    let s = &imported.skeletons[0];
    assert_eq!(anim.times.len(), times.len(), "{file}: key times");
    let mut checked = Vec::new();
    for (k, t) in times.iter().enumerate() {
        assert!((anim.times[k] - t).abs() < 1e-6);
        let points = named_points(s, &anim.frames[k]);
        for (name, series) in exp["points"].as_object().unwrap() {
            let Some((_, p)) = points.iter().find(|(n, _)| *n == sanitized(name)) else {
                continue;
            };
            let e = series[k].as_array().unwrap();
            let e = glam::DVec3::new(
                e[0].as_f64().unwrap(),
                e[1].as_f64().unwrap(),
                e[2].as_f64().unwrap(),
            );
            assert!(
                (*p - e).length() < 1e-5,
                "{file}: `{name}` at t = {t}: {p} vs {e}"
            );
            if k == 0 {
                checked.push(sanitized(name));
            }
        }
    }
    for r in required {
        assert!(
            checked.iter().any(|c| c == r),
            "{file}: `{r}` not imported; have {checked:?}"
        );
    }
}

#[test]
fn blender_layout() {
    check_against_expected(
        "blender_style.gltf",
        "blender_style.expected.json",
        &["Hips", "Spine", "Head", "Leg_L", "Head_end"],
    );
    let imported = read_gltf(&fixture("blender_style.gltf")).unwrap();
    let s = &imported.skeletons[0];
    // The armature node is folded into the root; the leaf node is an effector.
    assert_eq!(s.joints()[0].name(), "Hips");
    assert!(s.find_effector("Head_end").is_ok());
    assert!(
        imported.notes.iter().any(|n| n.contains("Leg_L")),
        "{:?}",
        imported.notes
    );
    assert_eq!(imported.animations[0].interpolation, Interpolation::Linear);
}

#[test]
fn three_layout_gltf_and_glb() {
    let required = [
        "Group",
        "mixamorig_Hips",
        "mixamorig_Spine",
        "Tail_Bone",
        "Tail_Tip",
    ];
    check_against_expected("three_style.gltf", "three_style.expected.json", &required);
    check_against_expected("three_style.glb", "three_style.expected.json", &required);
    let imported = read_gltf(&fixture("three_style.glb")).unwrap();
    let s = &imported.skeletons[0];
    // Joint-type guesses: an animated offset makes a translational joint, offset and
    // rotation a slide carrying a free joint.
    assert_eq!(
        s.joint(s.find("mixamorig_Spine").unwrap())
            .kind()
            .type_name(),
        "translational"
    );
    assert!(s.find("Tail_Tip_slide").is_ok());
    assert_eq!(imported.animations[0].fps, 30.0);
    assert_eq!(imported.animations[0].name, "Take_001");
}

fn blender_json() -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture("blender_style.gltf")).unwrap()).unwrap()
}

fn read_value(v: &Value) -> Result<kinema::export::Imported, ImportError> {
    read_gltf_slice(
        serde_json::to_string(v).unwrap().as_bytes(),
        Some(&fixture("")),
    )
}

fn path_of(e: &ImportError) -> String {
    match e.position() {
        Some(FilePosition::JsonPath(p)) => p.clone(),
        other => panic!("expected a JSON path, got {other:?} in {e}"),
    }
}

#[test]
fn node_cycle_is_an_error_with_its_path() {
    let mut v = blender_json();
    v["nodes"][4]["children"] = serde_json::json!([1]);
    let e = read_value(&v).unwrap_err();
    assert_eq!(path_of(&e), "nodes[4].children[0]", "{e}");
    // A loop with no second parent: 1 -> 2 -> 1, detached from the root.
    let mut v = blender_json();
    v["nodes"][0]["children"] = serde_json::json!([5]);
    v["nodes"][3]["children"] = serde_json::json!([1]);
    let e = read_value(&v).unwrap_err();
    assert!(path_of(&e).starts_with("nodes["), "{e}");
    assert!(e.to_string().contains("cycle"), "{e}");
}

#[test]
fn bad_accessors_and_indices_name_their_path() {
    let mut v = blender_json();
    v["accessors"][5]["count"] = serde_json::json!(100000);
    let e = read_value(&v).unwrap_err();
    assert_eq!(path_of(&e), "accessors[5].count", "{e}");

    let mut v = blender_json();
    v["skins"][0]["joints"][2] = serde_json::json!(99);
    assert_eq!(path_of(&read_value(&v).unwrap_err()), "skins[0].joints[2]");

    let mut v = blender_json();
    v["animations"][0]["channels"][1]["target"]["node"] = serde_json::json!(40);
    assert_eq!(
        path_of(&read_value(&v).unwrap_err()),
        "animations[0].channels[1].target.node"
    );

    let mut v = blender_json();
    v["animations"][0]["samplers"][0]["input"] = serde_json::json!(1000);
    assert_eq!(
        path_of(&read_value(&v).unwrap_err()),
        "animations[0].samplers[0].input"
    );

    let mut v = blender_json();
    v["bufferViews"][5]["byteLength"] = serde_json::json!(1_000_000);
    assert_eq!(
        path_of(&read_value(&v).unwrap_err()),
        "bufferViews[5].byteLength"
    );

    let mut v = blender_json();
    v["accessors"][5]["type"] = serde_json::json!("MAT4");
    assert_eq!(path_of(&read_value(&v).unwrap_err()), "accessors[5].type");
}

#[test]
fn json_syntax_errors_have_line_and_column() {
    let text = std::fs::read_to_string(fixture("blender_style.gltf")).unwrap();
    let broken = text.replacen("\"nodes\": [", "\"nodes\": [[", 1);
    let e = read_gltf_slice(broken.as_bytes(), None).unwrap_err();
    assert!(
        matches!(e.position(), Some(FilePosition::LineColumn { line, .. }) if *line > 1),
        "{e}"
    );
}
