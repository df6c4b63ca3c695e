//! A take's frame rate through glTF and back. The exporter writes it in the animation's
//! `extras` (`{"kinema": {"fps": 30.0}}`, glTF 2.0 §3.12: application data other readers
//! pass over); the importer takes it when the keys agree with it (every key but the last on
//! its frame grid, which a single key is, or every frame of its grid a key), and infers the
//! rate from the key times otherwise. A one-frame take has no key spacing to tell its rate
//! by: it came back at 24 fps whatever it was made at, and a two-frame take at 12 fps
//! (keys 0 and 1/12 s, on the 24 fps grid too) at 24.
//!
//! What the file states is never trusted beyond the one frame-rate table
//! (`kinema::anim::fps_fits`): NaN (a string: JSON has no NaN), 0, negative, 1e-320, a string,
//! 1e300 or 1e400 are ignored with a note.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::Path;
use std::process::Command;

use export_support::gltf_json::{Animation, document, rotation};
use serde_json::{Value, json};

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

/// `(animation, fps)` of every animation of a script, as its `fps` lines say.
fn rates(script: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut current = None;
    for line in script.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("animation ") {
            current = rest.split_whitespace().next().map(str::to_owned);
        } else if let (Some(fps), Some(name)) = (line.strip_prefix("fps "), &current) {
            out.push((name.clone(), fps.to_owned()));
        }
    }
    out
}

const TAKES: &str = "skeleton arm {\n  root hips at (0, 1, 0) {\n    joint knee: hinge(x) at (0, -0.5, 0)\n  }\n}\n\
    animation still on arm {\n  fps 30\n  0s: { knee = 20deg }\n}\n\
    animation late on arm {\n  fps 50\n  0.3s: { knee = 10deg }\n}\n\
    animation pair on arm {\n  fps 12\n  0s: { knee = 20deg }\n  1f: { knee = 30deg }\n}\n\
    animation slow on arm {\n  fps 15\n  0s: { knee = 0deg }\n  2f: { knee = 30deg }\n}\n\
    animation film on arm {\n  fps 29.97\n  0s: { knee = 0deg }\n  1s: { knee = 30deg }\n}\n\
    animation ten on arm {\n  fps 10\n  0s: { knee = 0deg }\n  0.4567s: { knee = 5deg }\n  1.37s: { knee = 30deg }\n}\n";

/// The rates the takes of [`TAKES`] are made at, in order.
const MADE_AT: [(&str, &str); 6] = [
    ("still", "30"),
    ("late", "50"),
    ("pair", "12"),
    ("slow", "15"),
    ("film", "29.97"),
    ("ten", "10"),
];

/// Exported as `.gltf` and `.glb`, imported, run again and imported again: every take keeps
/// its rate, the one-frame takes (30 fps, and 50 fps with its key at 0.3 s) and the
/// two-frame ones (12 and 15 fps: both on the 24 and 30 fps grids too) included.
#[test]
fn takes_of_one_and_two_frames_come_back_at_their_rate() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("takes.kin");
    std::fs::write(&src, TAKES).unwrap();
    for ext in ["gltf", "glb"] {
        let file = dir.path().join(format!("takes.{ext}"));
        let (ok, _, err) = kinema(&["run", src.to_str().unwrap(), "-o", file.to_str().unwrap()]);
        assert!(ok, "{err}");
        if ext == "gltf" {
            let doc: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
            let said: Vec<f64> = doc["animations"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a["extras"]["kinema"]["fps"].as_f64().unwrap())
                .collect();
            assert_eq!(said, [30.0, 50.0, 12.0, 15.0, 29.97, 10.0]);
        }
        let back = dir.path().join(format!("back_{ext}.kin"));
        let (ok, _, err) = kinema(&[
            "import",
            file.to_str().unwrap(),
            "-o",
            back.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
        let script = std::fs::read_to_string(&back).unwrap();
        let expected: Vec<(String, String)> = MADE_AT
            .iter()
            .map(|(a, r)| ((*a).to_owned(), (*r).to_owned()))
            .collect();
        assert_eq!(rates(&script), expected, "{ext}:\n{script}");
        // Once more through the imported script: the rate is kept, not guessed again.
        let again = dir.path().join(format!("again.{ext}"));
        let (ok, _, err) = kinema(&["run", back.to_str().unwrap(), "-o", again.to_str().unwrap()]);
        assert!(ok, "{err}");
        let twice = dir.path().join(format!("twice_{ext}.kin"));
        let (ok, _, err) = kinema(&[
            "import",
            again.to_str().unwrap(),
            "-o",
            twice.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
        let script = std::fs::read_to_string(&twice).unwrap();
        assert_eq!(rates(&script), expected, "{ext}, twice:\n{script}");
    }
}

/// A two-node file with one animation of `times` (one rotation channel) and `extras`.
fn file(times: &[f32], extras: Option<Value>) -> Vec<u8> {
    let nodes =
        json!([{"name": "hips", "children": [1]}, {"name": "knee", "translation": [0, -0.5, 0]}]);
    let doc = document(
        nodes,
        json!([{"name": "arm", "joints": [0, 1]}]),
        &[Animation {
            name: Some("take"),
            extras,
            channels: vec![rotation(1, times)],
        }],
    );
    serde_json::to_vec(&doc).unwrap()
}

/// The rate the importer gives the one animation of `bytes`, and its notes.
fn read(bytes: &[u8]) -> (f64, Vec<String>) {
    let imported = kinema::export::read_gltf_slice(bytes, None).unwrap();
    (imported.animations[0].fps, imported.notes)
}

/// Extras that state no rate Kinema accepts are ignored with a note naming the animation
/// and the member, and the rate is the one inferred from the key (24 for one key at 0 s);
/// extras of other tools (no `kinema` member, or not an object) say nothing to Kinema and
/// get no note.
#[test]
fn a_hostile_rate_in_the_extras_is_ignored_with_a_note() {
    let one = [0.0f32];
    assert_eq!(read(&file(&one, None)), (24.0, Vec::new()));
    let (fps, notes) = read(&file(&one, Some(json!({"kinema": {"fps": 30}}))));
    assert_eq!((fps, notes.len()), (30.0, 0), "{notes:?}");
    let hostile = [
        (json!({"kinema": {"fps": "NaN"}}), "`\"NaN\"`"),
        (json!({"kinema": {"fps": "30"}}), "`\"30\"`"),
        (json!({"kinema": {"fps": 0}}), "`0`"),
        (json!({"kinema": {"fps": -30}}), "`-30`"),
        (json!({"kinema": {"fps": 1e-320}}), "`1e-320`"),
        (json!({"kinema": {"fps": 1e300}}), "`1e+300`"),
        (json!({"kinema": {"fps": 10001}}), "`10001`"),
        (json!({"kinema": {"fps": [30]}}), "`[30]`"),
        (json!({"kinema": {"fps": true}}), "`true`"),
        (json!({"kinema": 30}), "`30`"),
        (json!({"kinema": "fast"}), "`\"fast\"`"),
    ];
    for (extras, shown) in hostile {
        let (fps, notes) = read(&file(&one, Some(extras.clone())));
        assert_eq!(fps, 24.0, "{extras}");
        let note = notes
            .iter()
            .find(|n| n.contains("ignored"))
            .unwrap_or_else(|| {
                panic!("{extras}: no note in {notes:?}");
            });
        assert!(note.starts_with("animations[0] `take`: "), "{note}");
        assert!(note.contains(shown), "{extras}: {note}");
        assert!(note.contains("animations[0].extras.kinema"), "{note}");
    }
    // 1e400 is no f64: serde_json cannot hold it, so it is written here as text.
    let text = String::from_utf8(file(&one, Some(json!({"kinema": {"fps": 1}})))).unwrap();
    let text = text.replace("\"fps\":1", "\"fps\":1e400");
    let (fps, notes) = read(text.as_bytes());
    assert_eq!(fps, 24.0);
    assert!(notes.iter().any(|n| n.contains("`1e400`")), "{notes:?}");
    // Other tools' extras: nothing said.
    for extras in [
        json!({"other": {"fps": 0}}),
        json!(5),
        json!("x"),
        json!([1]),
    ] {
        assert_eq!(
            read(&file(&one, Some(extras.clone()))),
            (24.0, Vec::new()),
            "{extras}"
        );
    }
    // A bare NaN is not JSON: the file is refused at its line and column, as any syntax
    // error, and nothing in it is read.
    let text = String::from_utf8(file(&one, Some(json!({"kinema": {"fps": 1}})))).unwrap();
    let text = text.replace("\"fps\":1", "\"fps\":NaN");
    let e = kinema::export::read_gltf_slice(text.as_bytes(), None).unwrap_err();
    assert!(
        matches!(
            e.position(),
            Some(kinema::export::FilePosition::LineColumn { .. })
        ),
        "{e}"
    );
}

/// Several keys: the stated rate is taken when they agree with it (keys 0, 0.1, 0.2 s are
/// on the 20 and 10 fps grids, which the inference, 30, is not asked about), and the
/// inferred one, with a note, when they do not (7 fps).
#[test]
fn several_keys_take_the_stated_rate_when_they_agree_with_it() {
    let keys = [0.0f32, 0.1, 0.2];
    assert_eq!(read(&file(&keys, None)).0, 30.0);
    for fps in [20.0, 10.0, 30.0] {
        let (got, notes) = read(&file(&keys, Some(json!({"kinema": {"fps": fps}}))));
        assert_eq!((got, notes.len()), (fps, 0), "{fps}: {notes:?}");
    }
    let (got, notes) = read(&file(&keys, Some(json!({"kinema": {"fps": 7}}))));
    assert_eq!(got, 30.0);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("7 frames per second")
                && n.contains("not on that rate's frame grid")),
        "{notes:?}"
    );
    // The last key need not be on the grid (a take's end is always a frame).
    let (got, _) = read(&file(
        &[0.0, 0.05, 0.07],
        Some(json!({"kinema": {"fps": 20}})),
    ));
    assert_eq!(got, 20.0);
}

/// The validator passes a file with a one-frame take and its extras (the exporter's other
/// output is unchanged; `tests/export_validator.rs` checks the rest).
#[test]
#[ignore = "needs node and .ci/node_modules/gltf-validator (.ci/install-validator.sh); .ci/run runs it with --ignored"]
fn the_validator_passes_the_rate_in_the_extras() {
    let (node, script) = export_support::validator::validator();
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("takes.kin");
    std::fs::write(&src, TAKES).unwrap();
    for ext in ["gltf", "glb"] {
        let file = dir.path().join(format!("takes.{ext}"));
        let (ok, _, err) = kinema(&["run", src.to_str().unwrap(), "-o", file.to_str().unwrap()]);
        assert!(ok, "{err}");
        let (errors, warnings, report) =
            export_support::validator::validate(&node, &script, Path::new(&file));
        assert_eq!((errors, warnings), (0, 0), "{report:#}");
    }
}
