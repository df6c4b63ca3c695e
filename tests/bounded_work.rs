//! Bounded work on hostile input (issue #21): the worst small inputs end with a diagnostic,
//! in bounded memory and time, never with the OS killing the process or a panic.
//!
//! The memory tests run the binary under an address-space limit (`ulimit -v`, about
//! 2.5 GB including the worker thread's 1 GiB stack reservation) and expect the frame
//! budget's diagnostic: without the budget these inputs allocate 8-10 GB and die.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const KINEMA: &str = env!("CARGO_BIN_EXE_kinema");

/// Address-space limit of the memory tests, KiB.
const LIMIT_KIB: u64 = 2_500_000;

/// A three-joint arm and a rest pose, the prefix of every script here.
const ARM: &str = "skeleton arm {
  root pelvis at (0, 1, 0) {
    joint elbow: hinge(x) at (0, -0.3, 0) limits(-150deg..0deg) {
      effector hand at (0, -0.08, 0)
    }
  }
}
pose start on arm {}
";

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `kinema ARGS` under the memory limit and returns its output.
fn limited(args: &[&str]) -> Output {
    let mut script = format!("ulimit -v {LIMIT_KIB} && exec \"$0\"");
    for i in 1..=args.len() {
        script.push_str(&format!(" \"${i}\""));
    }
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(KINEMA)
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Expects exit 1 with the frame budget's diagnostic (no panic, no OOM kill).
fn refused_by_budget(o: &Output, what: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{what}: {err}");
    assert!(err.contains("joint-frames"), "{what}: {err}");
    assert!(err.contains("budget of 10,000,000"), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
}

#[test]
fn worst_small_inputs_end_with_the_frame_budget_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fps = write(
        d,
        "fps.kin",
        &format!("{ARM}animation a on arm {{\n  fps 1e9\n  0s: start\n  1s: start\n}}\n"),
    );
    let far = write(
        d,
        "far.kin",
        &format!("{ARM}animation a on arm {{\n  fps 30\n  0s: start\n  1000000s: start\n}}\n"),
    );
    // A long clip that passes `check` at its own rate.
    let long = write(
        d,
        "long.kin",
        &format!("{ARM}animation a on arm {{\n  fps 1\n  0s: start\n  100000s: start\n}}\n"),
    );
    for (args, what) in [
        (vec!["check", fps.to_str().unwrap()], "check fps 1e9"),
        (vec!["eval", fps.to_str().unwrap()], "eval fps 1e9"),
        (
            vec!["check", far.to_str().unwrap()],
            "check a key at 1000000s",
        ),
        (
            vec!["eval", far.to_str().unwrap()],
            "eval a key at 1000000s",
        ),
        (
            vec!["eval", "--fps", "10000", long.to_str().unwrap()],
            "eval --fps 10000 on a long clip",
        ),
    ] {
        let o = limited(&args);
        refused_by_budget(&o, what);
        assert!(stderr(&o).contains("kinema::"), "{what}: a diagnostic");
    }
    let out = d.join("out.bvh");
    let o = limited(&[
        "run",
        long.to_str().unwrap(),
        "--bake",
        "10000",
        "-o",
        out.to_str().unwrap(),
    ]);
    refused_by_budget(&o, "run --bake 10000 on a long clip");
    assert!(!out.exists(), "no output written");
    // The long clip itself is within the budget: the limit is not what refuses it.
    let o = limited(&["check", long.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn max_frames_raises_the_budget_and_the_script_names_where_it_comes_from() {
    let dir = tempfile::tempdir().unwrap();
    // 30 fps for 100,000 s, 2 joints: 3,000,001 frames, 6,000,002 joint-frames.
    let p = write(
        dir.path(),
        "a.kin",
        &format!("{ARM}animation a on arm {{\n  fps 30\n  0s: start\n  100000s: start\n}}\n"),
    );
    let o = Command::new(KINEMA)
        .args(["--max-frames", "1000000", "check", p.to_str().unwrap()])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("kinema::frame_budget"), "{err}");
    assert!(
        err.contains("3,000,001 frames x 2 joints = 6,000,002 joint-frames"),
        "{err}"
    );
    assert!(err.contains("budget of 1,000,000"), "{err}");
    assert!(err.contains("a.kin:10:7]"), "the span of `fps 30`: {err}");
    let o = Command::new(KINEMA)
        .args(["--max-frames", "7000000", "check", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = Command::new(KINEMA)
        .args(["--max-frames", "0", "check", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_99999_joint_chain_exports_as_bvh_in_linear_size() {
    use kinema::skeleton::{JointDef, JointKind, SkeletonBuilder};
    let mut b = SkeletonBuilder::new("chain");
    let mut parent = b
        .add_root_def(JointDef::new("j0", JointKind::Root, glam::DVec3::ZERO))
        .unwrap();
    for i in 1..99_999 {
        let def = JointDef::new(
            format!("j{i}"),
            JointKind::Hinge {
                axis: glam::DVec3::X,
            },
            glam::DVec3::new(0.0, 0.01, 0.0),
        );
        parent = b.add_joint(parent, def).unwrap();
    }
    let model = kinema::model::Model {
        masses: Vec::new(),
        skeletons: vec![b.build().unwrap()],
        ..Default::default()
    };
    let text = kinema::export::bvh_string(&model, &Default::default()).unwrap();
    // Linear: a few hundred bytes per joint (fully indented, ~250 KB each: 24 GB in all).
    assert!(text.len() < 99_999 * 400, "{} bytes", text.len());
    assert!(text.contains("JOINT j99998"));
    let deepest = text.lines().map(|l| l.len() - l.trim_start().len()).max();
    assert_eq!(deepest, Some(kinema::export::MAX_BVH_INDENT));
}

#[test]
fn a_600000_value_bvh_frame_line_is_read_in_linear_time() {
    let frame_line = |n: usize| {
        let mut text = String::from(
            "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition \
             Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n\
             MOTION\nFrames: 1\nFrame Time: 0.0333\n",
        );
        for _ in 0..n {
            text.push_str("0.5 ");
        }
        text.push('\n');
        text
    };
    let read = |text: &String| {
        let r = kinema::export::read_bvh_str(text, &kinema::export::BvhReadOptions::default());
        let e = r
            .expect_err("more values than 6 channels is an error")
            .to_string();
        assert!(e.contains("values"), "{e}");
    };
    let text = frame_line(600_000);
    let e = kinema::export::read_bvh_str(&text, &kinema::export::BvhReadOptions::default())
        .expect_err("600,000 values for 6 channels is an error")
        .to_string();
    assert!(e.contains("600000 values"), "{e}");
    linear::assert_linear("a frame line of n values", 600_000, frame_line, read);
}

#[test]
fn a_bvh_hierarchy_line_of_400000_tokens_is_read_in_linear_time() {
    // Every token's column was counted from its line's start: one line of 100,000
    // `OFFSET 0 0 0` (or of `End Site { OFFSET 0 1 0 }`) ran for minutes.
    for (item, n) in [
        ("OFFSET 0 0 0 ", 100_000),
        ("End Site { OFFSET 0 1 0 } ", 60_000),
    ] {
        let hierarchy = |n: usize| {
            let mut text = String::from(
                "HIERARCHY\nROOT hips\n{\n  CHANNELS 6 Xposition Yposition Zposition \
                 Zrotation Xrotation Yrotation\n",
            );
            for _ in 0..n {
                text.push_str(item);
            }
            text.push_str("\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333\n0 0 0 0 0 0\n");
            text
        };
        let read = |text: &String| {
            let r = kinema::export::read_bvh_str(text, &kinema::export::BvhReadOptions::default());
            assert!(r.is_ok(), "{item}: {:?}", r.err());
        };
        linear::assert_linear(&format!("a line of n `{item}`"), n, hierarchy, read);
    }
}

#[test]
fn a_note_on_each_of_60000_joints_is_written_in_linear_time() {
    // An import puts a note above every joint it read oddly (a BVH joint without channels,
    // a renamed glTF node); each note searched the joints for its name: 7 s for 50,000
    // joints (release), quadratic.
    let noted = |n: usize| {
        let mut src = String::from("skeleton wide {\n  root hips {\n");
        for i in 0..n {
            src.push_str(&format!("    joint j{i}: hinge(x) at (0, 1, 0)\n"));
        }
        src.push_str("  }\n}\n");
        let (program, _) = kinema::lang::check_source("wide.kin", &src).unwrap();
        let options = kinema::lang::emit::EmitOptions {
            notes: (0..n)
                .map(|i| kinema::lang::emit::JointNote {
                    skeleton: 0,
                    joint: format!("j{i}"),
                    text: format!("note {i}"),
                })
                .collect(),
            ..kinema::lang::emit::EmitOptions::default()
        };
        (program, options, n)
    };
    let emit = |(program, options, n): &(_, _, usize)| {
        let text = kinema::lang::emit::script(program, options).unwrap();
        let last = format!("// note {}\n    joint j{}", n - 1, n - 1);
        assert!(text.contains(&last), "{}", &text[..300]);
    };
    linear::assert_linear("n joints with a note each", 60_000, noted, emit);
}

#[test]
fn a_key_of_40000_joint_values_checks_in_linear_time() {
    // The checker found each value's expression by searching the key's assignments: a key
    // of 20,000 joints took 4 x 10^8 comparisons, 80 % of importing a 20,000-joint BVH
    // (1.8 s release), quadratic.
    let keyed = |n: usize| {
        let mut src = String::from("skeleton wide {\n  root hips {\n");
        for i in 0..n {
            src.push_str(&format!("    joint j{i}: hinge(x) at (0, 1, 0)\n"));
        }
        src.push_str("  }\n}\nanimation a on wide {\n  0s: {\n");
        for i in 0..n {
            src.push_str(&format!("    j{i} = 0.1rad\n"));
        }
        src.push_str("  }\n  1s: {}\n}\n");
        src
    };
    let check = |src: &String| {
        kinema::lang::check_source("keyed.kin", src).unwrap();
    };
    linear::assert_linear("a key of n joint values", 40_000, keyed, check);
}

#[test]
fn a_two_key_gltf_of_30000_joints_imports_in_linear_time() {
    // Which joints move was asked joint by joint and frame by frame, each time against a
    // new rest pose of every joint (a quaternion each for glTF's free joints): 3.2 s for a
    // 2-frame BVH of 50,000 joints (release), quadratic.
    let two_keys = |n: usize| {
        let nodes: Vec<serde_json::Value> = (0..n)
            .map(|i| serde_json::json!({"name": format!("n{i}"), "translation": [0, 0.01, 0]}))
            .collect();
        let mut doc = serde_json::json!({
            "asset": {"version": "2.0"}, "nodes": nodes,
            "skins": [{"joints": (0..n).collect::<Vec<_>>()}]
        });
        doc["nodes"][0]["children"] = serde_json::json!((1..n).collect::<Vec<_>>());
        let mut bin: Vec<u8> = Vec::new();
        for v in [0.0f32, 1.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        doc["buffers"] = serde_json::json!([{
            "byteLength": bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64_like::encode(&bin))
        }]);
        doc["bufferViews"] = serde_json::json!([
            {"buffer": 0, "byteLength": 8}, {"buffer": 0, "byteOffset": 8, "byteLength": 24}
        ]);
        doc["accessors"] = serde_json::json!([
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
             "min": [0.0], "max": [1.0]},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}
        ]);
        doc["animations"] = serde_json::json!([{
            "samplers": [{"input": 0, "output": 1}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]
        }]);
        let bytes = serde_json::to_vec(&doc).unwrap();
        (kinema::export::read_gltf_slice(&bytes, None).unwrap(), n)
    };
    let import = |(imported, n): &(kinema::export::Imported, usize)| {
        let (script, _) = kinema::import::imported_text(imported, "chain.gltf", None).unwrap();
        assert!(
            script.contains(&format!("n{}", n - 1)),
            "{}",
            &script[..300]
        );
    };
    linear::assert_linear("a two-key glTF of n joints", 30_000, two_keys, import);
}

#[test]
fn a_gltf_crowd_of_1000_skins_imports_in_linear_time() {
    // Each skin's skeleton computed world matrices, copies and flags of every node of the
    // file, per frame: 1,000 skins of 30 nodes took 3.8 s (release), 500 of 200 took 14 s,
    // quadratic in the crowd.
    let (skins, per) = (1_000, 30);
    let mut nodes = Vec::new();
    let mut skin_list = Vec::new();
    let mut channels = Vec::new();
    for s in 0..skins {
        let armature = nodes.len();
        nodes.push(serde_json::json!({"name": format!("Armature{s}"),
            "translation": [s % 40, 0, s / 40], "children": [armature + 1]}));
        for i in 0..per {
            let mut node = serde_json::json!({"name": format!("b{i}"), "translation": [0, 0.1, 0]});
            if i + 1 < per {
                node["children"] = serde_json::json!([armature + 2 + i]);
            }
            nodes.push(node);
        }
        skin_list.push(
            serde_json::json!({"joints": (armature + 1..armature + 1 + per).collect::<Vec<_>>()}),
        );
        channels.push(serde_json::json!({"sampler": 0, "target": {"node": armature + 1, "path": "translation"}}));
    }
    let mut bin: Vec<u8> = Vec::new();
    for v in [0.0f32, 1.0, 0.0, 0.0, 0.0, 0.5, 0.1, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    let doc = serde_json::json!({
        "asset": {"version": "2.0"}, "nodes": nodes, "skins": skin_list,
        "buffers": [{"byteLength": bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64_like::encode(&bin))}],
        "bufferViews": [{"buffer": 0, "byteLength": 8}, {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}
        ],
        "animations": [{"samplers": [{"input": 0, "output": 1}], "channels": channels}]
    });
    let bytes = serde_json::to_vec(&doc).unwrap();
    let start = Instant::now();
    let imported = kinema::export::read_gltf_slice(&bytes, None).unwrap();
    let (script, _) = kinema::import::imported_text(&imported, "crowd.gltf", None).unwrap();
    let took = start.elapsed();
    assert_eq!(imported.skeletons.len(), skins);
    assert_eq!(imported.animations.len(), skins);
    assert!(script.contains("skeleton skin999 {"), "{}", &script[..300]);
    assert!(took < Duration::from_secs(15), "took {took:?}");
}

#[test]
fn ik_bench_repeat_is_bounded_with_a_clear_error() {
    let o = Command::new(KINEMA)
        .args([
            "ik-bench",
            "/nonexistent.json",
            "--repeat",
            "18446744073709551615",
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--repeat must be 1 to 10000"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn render_time_nan_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "a.kin",
        &format!("{ARM}animation a on arm {{\n  fps 30\n  0s: start\n  1s: start\n}}\n"),
    );
    for t in ["NaN", "inf"] {
        let o = Command::new(KINEMA)
            .args(["render", p.to_str().unwrap(), "--anim", "a", "--time", t])
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{t}: {err}");
        assert!(err.contains("--time must be a finite number"), "{err}");
        assert!(o.stdout.is_empty(), "no SVG for {t}");
    }
}

#[test]
fn a_label_past_column_65535_renders_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let pad = " ".repeat(70_000);
    // An error far right (check, eval, run, render) and a warning-only script (run).
    let bad = write(
        dir.path(),
        "bad.kin",
        &format!("let a = 1\nlet b = {pad}zzz\n"),
    );
    let imp = write(dir.path(), "imp.kin", "import \"bad.kin\"\n");
    let out = dir.path().join("o.bvh");
    for args in [
        vec!["check", bad.to_str().unwrap()],
        vec!["eval", bad.to_str().unwrap()],
        vec!["run", bad.to_str().unwrap(), "-o", out.to_str().unwrap()],
        vec!["render", bad.to_str().unwrap()],
        vec!["check", imp.to_str().unwrap()],
    ] {
        let o = Command::new(KINEMA).args(&args).output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("bad.kin:2:70009]"), "{args:?}: {err}");
        assert!(err.contains("zzz"), "{args:?}: {err}");
    }
    // `fmt` of a script with a syntax error far right.
    let syn = write(dir.path(), "syn.kin", &format!("let b = {pad}(\n"));
    let o = Command::new(KINEMA)
        .args(["fmt", syn.to_str().unwrap()])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// A glTF chain of `n` nodes, one skin over all of them, no buffers.
fn gltf_chain(n: usize) -> Vec<u8> {
    let nodes: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let mut node =
                serde_json::json!({"name": format!("n{i}"), "translation": [0, 0.01, 0]});
            if i + 1 < n {
                node["children"] = serde_json::json!([i + 1]);
            }
            node
        })
        .collect();
    serde_json::to_vec(&serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": nodes, "skins": [{"joints": (0..n).collect::<Vec<_>>()}]
    }))
    .unwrap()
}

#[test]
fn a_14000_node_gltf_chain_imports_into_linear_text() {
    let bytes = gltf_chain(14_000);
    let imported = kinema::export::read_gltf_slice(&bytes, None).unwrap();
    let (text, _) = kinema::import::imported_text(&imported, "chain.gltf", None).unwrap();
    // Linear in the joints (indented in full it was 2 x 7,000 spaces a line on average:
    // 200 MB of text, 818 MB at the peak).
    assert!(text.len() < 14_000 * 300, "{} bytes", text.len());
    assert!(text.contains("n13999"));
}

#[test]
fn a_small_gltf_with_spread_keys_is_refused_by_the_budget() {
    // 10,000 nodes, each with one rotation key at its own time: 10,000 distinct times x
    // 10,000 joints = 100 million joint-frames of sampling from a file of ~1 MB.
    let n = 10_000;
    let mut doc: serde_json::Value = serde_json::from_slice(&gltf_chain(n)).unwrap();
    let mut bin: Vec<u8> = Vec::new();
    for i in 0..n {
        bin.extend_from_slice(&(i as f32).to_le_bytes());
    }
    let times_len = bin.len();
    for _ in 0..n {
        for v in [0.0f32, 0.0, 0.0, 1.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    use base64_like::encode;
    doc["buffers"] = serde_json::json!([{
        "byteLength": bin.len(),
        "uri": format!("data:application/octet-stream;base64,{}", encode(&bin))
    }]);
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for i in 0..n {
        views.push(serde_json::json!({"buffer": 0, "byteOffset": i * 4, "byteLength": 4}));
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": times_len + i * 16, "byteLength": 16}),
        );
        accessors.push(
            serde_json::json!({"bufferView": 2 * i, "componentType": 5126, "count": 1,
            "type": "SCALAR", "min": [i as f32], "max": [i as f32]}),
        );
        accessors.push(serde_json::json!({"bufferView": 2 * i + 1, "componentType": 5126, "count": 1, "type": "VEC4"}));
        samplers.push(serde_json::json!({"input": 2 * i, "output": 2 * i + 1}));
        channels.push(serde_json::json!({"sampler": i, "target": {"node": i, "path": "rotation"}}));
    }
    doc["bufferViews"] = serde_json::json!(views);
    doc["accessors"] = serde_json::json!(accessors);
    doc["animations"] = serde_json::json!([{"samplers": samplers, "channels": channels}]);
    let bytes = serde_json::to_vec(&doc).unwrap();
    let e = kinema::export::read_gltf_slice(&bytes, None)
        .expect_err("over the frame budget")
        .to_string();
    assert!(e.contains("10,000 frames x 10,000 joints"), "{e}");
    assert!(e.contains("budget of 10,000,000"), "{e}");
}

#[test]
fn gltf_channels_sharing_one_long_sampler_are_refused_before_decoding() {
    // 20,000 channels, all naming one sampler of 100,000 keys: a 2.8 MB file that decoded
    // 2 x 10^9 keys (5.8 GB within 20 s) before the frame budget was asked.
    let keys = 100_000;
    let mut bin: Vec<u8> = Vec::new();
    for i in 0..keys {
        bin.extend_from_slice(&(i as f32 / 30.0).to_le_bytes());
    }
    let times_len = bin.len();
    bin.resize(times_len + keys * 12, 0);
    let channel = serde_json::json!({"sampler": 0, "target": {"node": 0, "path": "translation"}});
    let doc = serde_json::json!({
        "asset": {"version": "2.0"}, "nodes": [{"name": "a"}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteLength": times_len},
            {"buffer": 0, "byteOffset": times_len, "byteLength": keys * 12}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": keys, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": keys, "type": "VEC3"}
        ],
        "animations": [{"samplers": [{"input": 0, "output": 1}],
                        "channels": vec![channel; 20_000]}]
    });
    let glb = kinema::export::to_glb(&serde_json::to_vec(&doc).unwrap(), &bin);
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("shared.glb");
    std::fs::write(&input, glb).unwrap();
    let out = dir.path().join("shared.kin");
    let start = Instant::now();
    let o = limited(&[
        "import",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("animations[0].channels["), "{err}");
    assert!(err.contains("--max-frames"), "{err}");
    assert!(!out.exists());
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "{:?}",
        start.elapsed()
    );
}

/// Linear work, told by growth rather than by a wall-clock bound.
mod linear {
    use std::time::{Duration, Instant};

    /// How much longer four times the input may take: linear work takes about 4 times as
    /// long, `n log n` about 4.5, quadratic work 16.
    const MAX_GROWTH: f64 = 9.0;

    /// Times `run` on the inputs `make(n / 4)` and `make(n)` (built outside the timing),
    /// alternately and the best of three each, and fails if the larger took more than
    /// [`MAX_GROWTH`] times as long. A ratio holds on a slow or loaded machine, where a
    /// bound in seconds does not (both sizes run under the same load, and the best of three
    /// drops a run that another process slowed); it also fails a quadratic on a fast one.
    pub fn assert_linear<I>(what: &str, n: usize, make: impl Fn(usize) -> I, run: impl Fn(&I)) {
        let (small, large) = (make(n / 4), make(n));
        let time = |input: &I| {
            let start = Instant::now();
            run(input);
            start.elapsed()
        };
        let (mut best_small, mut best_large) = (Duration::MAX, Duration::MAX);
        for _ in 0..3 {
            best_small = best_small.min(time(&small));
            best_large = best_large.min(time(&large));
        }
        // A floor of 1 ms keeps timer noise on a very fast small run from failing the test.
        let floor = Duration::from_millis(1);
        let growth = best_large.as_secs_f64() / best_small.max(floor).as_secs_f64();
        assert!(
            growth < MAX_GROWTH,
            "{what}: n = {} took {best_small:?}, n = {n} took {best_large:?}: {growth:.1} times \
             as long for 4 times the input (linear: about 4; at most {MAX_GROWTH})",
            n / 4
        );
    }
}

/// Base64 (standard alphabet, padded), enough for a data URI.
mod base64_like {
    pub fn encode(bytes: &[u8]) -> String {
        const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
        for c in bytes.chunks(3) {
            let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
            let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
            for k in 0..4 {
                if k <= c.len() {
                    out.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }
}

/// Runs `kinema repl scripts/arm.kin` with `input` on a pipe.
fn repl_with(input: &[u8]) -> Output {
    use std::io::Write as _;
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(KINEMA)
        .args(["repl", "scripts/arm.kin"])
        .env("KINEMA_HISTORY", dir.path().join("h.txt"))
        .env("NO_COLOR", "1")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn a_repl_line_that_is_not_utf8_is_skipped_and_the_session_goes_on() {
    let o = repl_with(b":joints\n\xff\n:set elbow = -45deg\n");
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("that line is not UTF-8 text; it was skipped"),
        "{err}"
    );
    assert!(out.contains("skeleton arm: 7 joints"), "{out}");
    assert!(
        out.contains("elbow = -45.00deg"),
        "the line after it runs: {out}"
    );
}

#[test]
fn a_repl_line_far_right_renders_its_diagnostic_and_the_session_goes_on() {
    let mut input = format!(":set elbow = {}zzz\n", " ".repeat(70_000)).into_bytes();
    input.extend_from_slice(b":set elbow = -45deg\n");
    let o = repl_with(&input);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    let all = format!("{out}{err}");
    assert!(!all.contains("panicked"), "{all}");
    assert!(all.contains("zzz"), "{all}");
    assert!(out.contains("elbow = -45.00deg"), "{all}");
}

/// Each offset fits f32 (what glTF holds); their sum up the chain does not (joint `a` at
/// y = 6e38, past any glTF skin's inverse bind matrix).
const OVERFLOWING: &str = "skeleton t {\n  root r at (0, 3e38, 0) {\n    joint a: hinge(x) at \
    (0, 3e38, 0) {\n      effector e at (0, 0.1, 0)\n    }\n  }\n}\npose p on t from rest {\n  \
    a = 90deg\n}\n";

/// A finite rest that a pose's slide takes past f64 (and f32): `lift` slid by 1e308.
const POSE_OVERFLOWING: &str = "skeleton t {\n  root r {\n    joint a: translational(y) at \
    (0, 1, 0) {\n      effector e at (0, 0.1, 0)\n    }\n  }\n}\npose p on t from rest {\n  \
    a = 1e308\n}\n";

#[test]
fn check_refuses_offsets_that_add_up_past_what_files_hold() {
    // `check` passed them and `eval` (or `run -o out.glb`) refused them: now both refuse, at
    // the offset.
    let dir = tempfile::tempdir().unwrap();
    let far = write(dir.path(), "far.kin", OVERFLOWING);
    for cmd in ["check", "eval"] {
        let o = Command::new(KINEMA).arg(cmd).arg(&far).output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {err}");
        assert!(err.contains("kinema::value"), "{cmd}: {err}");
        assert!(
            err.contains("rests farther than 3.4e38 m from the origin"),
            "{cmd}: {err}"
        );
        assert!(err.contains("far.kin:3:26"), "{cmd}: {err}");
        assert!(o.stdout.is_empty(), "{cmd}: nothing printed");
    }
}

#[test]
fn check_refuses_a_generator_whose_model_files_cannot_hold() {
    // A Rhai generator's skeleton at 1e308 m: `check` and `eval` passed it (its rest is
    // printed by no report) and `run -o out.glb` refused it, exit 2. Now each command
    // refuses it as the script's error, exit 1.
    let dir = tempfile::tempdir().unwrap();
    let far = write(
        dir.path(),
        "far.rhai",
        "let b = skeleton(\"t\");\nlet r = b.root(\"r\", vec3(0, 1e308, 0));\nlet a = \
         b.joint(\"a\", r, hinge(\"x\"), vec3(0, 1, 0));\nb.effector(\"e\", a, vec3(0, 0.1, \
         0));\nb.build()\n",
    );
    let glb = dir.path().join("far.glb");
    for args in [
        &["check"][..],
        &["eval"],
        &["run", "-o", glb.to_str().unwrap()],
    ] {
        let o = Command::new(KINEMA).args(args).arg(&far).output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("kinema::rhai_output"), "{err}");
        assert!(err.contains("skeleton `t` at rest"), "{err}");
        assert!(err.contains("past 3.4e38 m"), "{err}");
        assert!(o.stdout.is_empty(), "{args:?}: nothing printed");
    }
    assert!(!glb.exists());
}

#[test]
fn check_refuses_poses_that_overflow() {
    // `check` passed it; `eval` refused it without a span ("pose `p`: joint `a`: its world
    // position ... is not a finite number") and `eval --json` had written `null` before
    // that. Now `check` and `eval` refuse it at the value, and print nothing.
    let dir = tempfile::tempdir().unwrap();
    let far = write(dir.path(), "far.kin", POSE_OVERFLOWING);
    for args in [&["check"][..], &["eval"], &["eval", "--json"]] {
        let o = Command::new(KINEMA).args(args).arg(&far).output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("kinema::value"), "{err}");
        assert!(err.contains("pose `p` moves `a`"), "{err}");
        assert!(err.contains("far.kin:9:7"), "{err}");
        assert!(o.stdout.is_empty(), "{args:?}: nothing printed");
    }
}
