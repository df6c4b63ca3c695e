//! Names the importer changes are said at what they name, once, with the script's
//! identifier and the file's name:
//!
//! - a joint renamed because an earlier joint of its skeleton has its name, in a file of
//!   several skeletons that share joint names: the note went to the first skeleton with a
//!   joint of that name (twice there, none at its own joint);
//! - a name changed twice, once by the importer (`é.x` to `é_x`, Kinema's name rules) and
//!   once by the emitter (to the identifier `__x`, the language's names being ASCII): the
//!   script said `é_x` is `é.x` and `Named `é_x` in the file.`, naming a joint it does not
//!   have and a name the file does not have;
//! - a skeleton or animation name the importer changed (`rig.001`): said nothing
//!   (`rig_001` is an identifier, so the emitter had nothing to say), or said `an earlier
//!   joint has that name` of an animation;
//! - BVH: the notes of a renamed joint (`has one rotation channel`) quoted the file's name,
//!   so they went to the earlier joint of that name.
//!
//! The language takes ASCII identifiers only (docs/language.md, Lexical structure), so a
//! non-ASCII name comes back as an ASCII identifier with its file name in a comment: the
//! mapping is stated, and reversible from the script alone.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use export_support::gltf_json::{Animation, document, rotation};
use serde_json::json;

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

/// Imports `file` (written with `bytes`) and returns the checked script.
fn import(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let input = dir.join(name);
    std::fs::write(&input, bytes).unwrap();
    let out = dir.join(format!("{name}.kin"));
    let (ok, _, err) = kinema(&[
        "import",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let (ok, _, err) = kinema(&["check", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    std::fs::read_to_string(out).unwrap()
}

/// The script's items (`skeleton X {` ... `}` at the top level), each as its lines, trimmed,
/// with the comment lines just above it.
fn items(script: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut current: Vec<String> = Vec::new();
    for line in script.lines() {
        if line.starts_with("//") && current.is_empty() {
            // A header line, or the comment above the next item.
            current.push(line.to_owned());
            continue;
        }
        if line.is_empty() {
            continue;
        }
        current.push(line.trim().to_owned());
        if line == "}" {
            out.push(std::mem::take(&mut current));
        }
    }
    out
}

/// The comment lines just above the declaration that starts with `decl` in `lines`.
fn comments_above<'a>(lines: &'a [String], decl: &str) -> Vec<&'a str> {
    let at = lines
        .iter()
        .position(|l| l.starts_with(decl))
        .unwrap_or_else(|| panic!("no `{decl}` in {lines:#?}"));
    lines[..at]
        .iter()
        .rev()
        .take_while(|l| l.starts_with("//"))
        .map(String::as_str)
        .collect()
}

#[test]
fn renames_are_said_once_at_their_joint_in_their_own_skeleton() {
    let dir = tempfile::tempdir().unwrap();
    let limb = |k: f64| json!({"name": "arm", "translation": [k, 0.3, 0]});
    let nodes = json!([
        {"name": "hips", "children": [1, 2, 3]}, limb(0.1), limb(-0.1),
        {"name": "é.x", "translation": [0, 0.5, 0]},
        {"name": "hips", "translation": [1, 0, 0], "children": [5, 6, 7]}, limb(0.1), limb(-0.1),
        {"name": "é.x", "translation": [0, 0.5, 0]},
    ]);
    let skins = json!([{"name": "rig.001", "joints": [0, 1, 2, 3]},
                       {"name": "rig.001", "joints": [4, 5, 6, 7]}]);
    let walk = |node| Animation {
        name: Some("walk"),
        extras: None,
        channels: vec![rotation(node, &[0.0, 0.5, 1.0])],
    };
    let doc = document(nodes, skins, &[walk(1), walk(2), walk(6)]);
    let script = import(dir.path(), "two.gltf", &serde_json::to_vec(&doc).unwrap());
    let items = items(&script);
    let skeletons: Vec<&Vec<String>> = items
        .iter()
        .filter(|i| i.iter().any(|l| l.starts_with("skeleton ")))
        .collect();
    assert_eq!(skeletons.len(), 2, "{script}");
    for (k, lines) in skeletons.iter().enumerate() {
        let ident = if k == 0 { "rig_001" } else { "rig_001_2" };
        // (The first skeleton's comments follow the file's header.)
        assert_eq!(
            comments_above(lines, &format!("skeleton {ident} {{")).first(),
            Some(&"// Skeleton `rig.001` in the file."),
            "{script}"
        );
        assert_eq!(
            comments_above(lines, "joint arm_2:"),
            ["// `arm_2` is `arm` in the file (an earlier joint has that name)"],
            "skeleton {k}:\n{script}"
        );
        assert!(comments_above(lines, "joint arm:").is_empty(), "{script}");
        assert_eq!(
            comments_above(lines, "joint __x:"),
            ["// `__x` is `é.x` in the file (Kinema's name rules)"],
            "skeleton {k}:\n{script}"
        );
    }
    // The importer's own spelling of `é.x` is no name in the script.
    assert!(!script.contains("é_x"), "{script}");
    // Two takes of the first skeleton are both `walk` in the file: the second is said at
    // its item, as an animation, and in no note about joints.
    let animations: Vec<&Vec<String>> = items
        .iter()
        .filter(|i| i.iter().any(|l| l.starts_with("animation ")))
        .collect();
    let heads: Vec<(&str, Vec<&str>)> = animations
        .iter()
        .map(|lines| {
            let head = lines.iter().find(|l| l.starts_with("animation ")).unwrap();
            (head.as_str(), comments_above(lines, head))
        })
        .collect();
    assert_eq!(
        heads,
        [
            ("animation walk on rig_001 {", vec![]),
            (
                "animation walk_2 on rig_001 {",
                vec!["// Animation `walk` in the file."]
            ),
            (
                "animation walk_3 on rig_001_2 {",
                vec!["// Animation `walk` in the file."]
            ),
        ],
        "{script}"
    );
    assert_eq!(script.matches("an earlier joint has that name").count(), 2);
}

/// A BVH `JOINT name` at `(x, 1, 0)` with one Z rotation channel and an end site.
fn joint(name: &str, x: i32) -> String {
    format!(
        "  JOINT {name}\n  {{\n    OFFSET {x} 1 0\n    CHANNELS 1 Zrotation\n    End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n"
    )
}

#[test]
fn bvh_notes_of_a_renamed_joint_go_to_it_in_its_own_skeleton() {
    let dir = tempfile::tempdir().unwrap();
    let root = |x: i32| {
        format!(
            "ROOT hips\n{{\n  OFFSET {x} 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n{}{}}}\n",
            joint("arm", 1),
            joint("arm", -1)
        )
    };
    let text = format!(
        "HIERARCHY\n{}{}MOTION\nFrames: 1\nFrame Time: 0.1\n{}\n",
        root(0),
        root(5),
        ["0"; 16].join(" ")
    );
    let script = import(dir.path(), "two.bvh", text.as_bytes());
    let items = items(&script);
    let skeletons: Vec<&Vec<String>> = items
        .iter()
        .filter(|i| i.iter().any(|l| l.starts_with("skeleton ")))
        .collect();
    assert_eq!(skeletons.len(), 2, "{script}");
    for lines in skeletons {
        let mut above = comments_above(lines, "joint arm_2:");
        above.sort_unstable();
        assert_eq!(
            above,
            [
                "// `arm_2` has one rotation channel: imported as a hinge",
                "// `arm_2` is `arm` in the file (an earlier joint has that name)",
            ],
            "{script}"
        );
        assert_eq!(
            comments_above(lines, "joint arm:"),
            ["// `arm` has one rotation channel: imported as a hinge"],
            "{script}"
        );
    }
}

/// A rig whose names are not ASCII (Rhai's builder takes any name Kinema's rules allow),
/// exported and imported: every name the script could not keep is an ASCII identifier with
/// the file's name in a comment above it, so the script alone gives every name back.
#[test]
fn non_ascii_names_come_back_as_identifiers_with_their_names_stated() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.rhai");
    std::fs::write(
        &rig,
        r#"let b = skeleton("Körper");
let r = b.root("Hüfte", vec3(0, 1.0, 0));
let s = b.joint("épaule", r, free(), vec3(0.2, 0.4, 0));
let t = b.joint("Épaule", r, free(), vec3(-0.2, 0.4, 0));
let u = b.joint("肘", s, hinge("x"), vec3(0.0, -0.3, 0));
let v = b.joint("Left-Foot", r, free(), vec3(0.1, -0.5, 0));
let w = b.joint("Left_Foot", r, free(), vec3(-0.1, -0.5, 0));
b.effector("手", u, vec3(0, -0.2, 0));
b.effector("e{BIDI}b", t, vec3(0, 0.1, 0));
b.build()
"#
        .replace("{BIDI}", "\u{202E}"),
    )
    .unwrap();
    let glb = dir.path().join("rig.glb");
    let (ok, _, err) = kinema(&["run", rig.to_str().unwrap(), "-o", glb.to_str().unwrap()]);
    assert!(ok, "{err}");
    let script = import(dir.path(), "again.glb", &std::fs::read(&glb).unwrap());
    let file_names = [
        "Hüfte",
        "épaule",
        "Épaule",
        "肘",
        "Left-Foot",
        "Left_Foot",
        "手",
        "e\\u{202E}b",
    ];
    // Identifier -> the name the comment above it gives (or itself).
    let mut back: BTreeMap<String, String> = BTreeMap::new();
    let lines: Vec<&str> = script.lines().map(str::trim).collect();
    for (k, line) in lines.iter().enumerate() {
        let Some(ident) = ["root ", "joint ", "effector "].iter().find_map(|p| {
            line.strip_prefix(p)?
                .split([':', ' '])
                .next()
                .map(str::to_owned)
        }) else {
            continue;
        };
        assert!(
            ident.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
            "{ident}"
        );
        let stated = lines[..k]
            .iter()
            .rev()
            .take_while(|l| l.starts_with("//"))
            .find_map(|l| l.strip_prefix("// Named `")?.strip_suffix("` in the file."));
        let name = stated.map_or_else(|| ident.clone(), str::to_owned);
        assert!(back.insert(ident, name).is_none(), "{script}");
    }
    let mut got: Vec<&str> = back.values().map(String::as_str).collect();
    got.sort_unstable();
    let mut want = file_names.to_vec();
    want.sort_unstable();
    assert_eq!(got, want, "{script}");
    assert!(
        script.contains("// Skeleton `Körper` in the file.\nskeleton K_rper {"),
        "{script}"
    );
    assert!(!script.contains('\u{202E}'), "{script}");
}

/// A name the file gives keeps it: a duplicate's `_N` suffix skips the file's other names,
/// so the `arm_2` of `arm, arm, arm_2` stays `arm_2` (it was `arm_2_2`, and the second
/// `arm` took its name), in BVH and glTF alike.
#[test]
fn a_duplicate_s_suffix_does_not_take_another_joint_s_name() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "HIERARCHY\nROOT hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n{}{}{}}}\nMOTION\nFrames: 1\nFrame Time: 0.1\n{}\n",
        joint("arm", 1),
        joint("arm", -1),
        joint("arm_2", 2),
        ["0"; 9].join(" ")
    );
    let bvh = import(dir.path(), "arms.bvh", text.as_bytes());
    let nodes = json!([
        {"name": "hips", "children": [1, 2, 3]},
        {"name": "arm", "translation": [1.0, 1.0, 0.0]},
        {"name": "arm", "translation": [-1.0, 1.0, 0.0]},
        {"name": "arm_2", "translation": [2.0, 1.0, 0.0]}
    ]);
    let take = Animation {
        name: Some("wave"),
        extras: None,
        channels: vec![
            rotation(1, &[0.0, 1.0]),
            rotation(2, &[0.0, 1.0]),
            rotation(3, &[0.0, 1.0]),
        ],
    };
    let doc = document(nodes, json!([]), &[take]);
    let gltf = import(dir.path(), "arms.gltf", &serde_json::to_vec(&doc).unwrap());
    for script in [&bvh, &gltf] {
        assert!(
            script.contains("// `arm_3` is `arm` in the file (an earlier joint has that name)"),
            "{script}"
        );
        assert!(script.contains("joint arm_2: "), "{script}");
        assert!(!script.contains("arm_2_2"), "{script}");
        let arm_2 = script
            .lines()
            .position(|l| l.contains("joint arm_2: "))
            .unwrap();
        let above = script.lines().nth(arm_2 - 1).unwrap();
        assert!(
            !above.contains("in the file"),
            "`arm_2` keeps its name: {script}"
        );
    }
}

/// An empty name (`"name": ""`) is no name: the node, skin or animation is named by its
/// index, as one without a name is, and no message quotes ``` `` ```.
#[test]
fn an_empty_name_is_named_by_its_index() {
    let dir = tempfile::tempdir().unwrap();
    let nodes = json!([
        {"name": "", "children": [1]},
        {"name": "", "translation": [0.0, 1.0, 0.0], "children": [2]},
        {"name": "tip", "translation": [0.0, 1.0, 0.0]}
    ]);
    let take = Animation {
        name: Some(""),
        extras: None,
        channels: vec![rotation(1, &[0.0, 0.5, 1.0])],
    };
    let doc = document(nodes, json!([]), &[take]);
    let script = import(dir.path(), "empty.gltf", &serde_json::to_vec(&doc).unwrap());
    assert!(!script.contains("``"), "{script}");
    assert!(script.contains("skeleton node0 {"), "{script}");
    assert!(script.contains("joint node1: "), "{script}");
    assert!(script.contains("animation animation0 on node0"), "{script}");
}
