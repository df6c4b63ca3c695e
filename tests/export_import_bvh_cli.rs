//! `kinema import` on motion capture: a CMU-style take written here (two performers, so two
//! `ROOT`s; `OFFSET`, `CHANNELS 6` and `CHANNELS 3`, `End Site`, `MOTION`, `Frames:`,
//! `Frame Time:`, lengths in CMU units), with world positions computed here from the BVH
//! definition (each joint: `T(offset) · R(channel 1) · R(channel 2) · R(channel 3)`), and bad
//! input files, which are diagnostics with their position and leave the output alone.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use glam::{DMat4, DQuat, DVec3};
use serde_json::Value;

/// Metres per CMU length unit ((1 / 0.45) inch).
const CMU: f64 = 0.0254 / 0.45;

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

/// One BVH joint: name, offset (file units), rotation channels (axis letters in file order),
/// children, end site.
struct J {
    name: &'static str,
    offset: [f64; 3],
    order: &'static str,
    children: Vec<J>,
    end: Option<[f64; 3]>,
}

fn j(name: &'static str, offset: [f64; 3], order: &'static str, children: Vec<J>) -> J {
    J {
        name,
        offset,
        order,
        children,
        end: None,
    }
}

fn leaf(name: &'static str, offset: [f64; 3], order: &'static str, end: [f64; 3]) -> J {
    J {
        name,
        offset,
        order,
        children: vec![],
        end: Some(end),
    }
}

/// A CMU-like figure; `k` varies the proportions between the performers.
fn figure(k: f64) -> J {
    j(
        "Hips",
        [0.0; 3],
        "ZYX",
        vec![
            j(
                "LowerBack",
                [0.0, 2.0 * k, 0.0],
                "ZYX",
                vec![j(
                    "Spine",
                    [0.0, 2.1 * k, -0.1],
                    "ZXY",
                    vec![leaf("Head", [0.0, 3.0 * k, 0.2], "ZYX", [0.0, 1.9, 0.0])],
                )],
            ),
            j(
                "LeftUpLeg",
                [1.36 * k, -1.79, 0.84],
                "ZYX",
                vec![j(
                    "LeftLeg",
                    [2.45, -6.73 * k, 0.0],
                    "ZYX",
                    vec![leaf(
                        "LeftFoot",
                        [2.56, -7.04, 0.0],
                        "ZYX",
                        [0.16, -0.43, 2.32],
                    )],
                )],
            ),
            j(
                "RightUpLeg",
                [-1.36 * k, -1.79, 0.84],
                "YXZ",
                vec![leaf(
                    "RightLeg",
                    [-2.45, -6.73 * k, 0.0],
                    "ZYX",
                    [0.0, -7.0, 0.0],
                )],
            ),
        ],
    )
}

fn walk(joints: &J, f: &mut dyn FnMut(&J, usize)) {
    fn go(j: &J, depth: usize, f: &mut dyn FnMut(&J, usize)) {
        f(j, depth);
        for c in &j.children {
            go(c, depth + 1, f);
        }
    }
    go(joints, 0, f);
}

fn hierarchy(root: &J, out: &mut String) {
    fn go(j: &J, depth: usize, out: &mut String) {
        let pad = "\t".repeat(depth);
        let kw = if depth == 0 { "ROOT" } else { "JOINT" };
        let [x, y, z] = j.offset;
        let _ = writeln!(
            out,
            "{pad}{kw} {}\n{pad}{{\n{pad}\tOFFSET {x:.5} {y:.5} {z:.5}",
            j.name
        );
        let rot: Vec<String> = j.order.chars().map(|c| format!("{c}rotation")).collect();
        if depth == 0 {
            let _ = writeln!(
                out,
                "{pad}\tCHANNELS 6 Xposition Yposition Zposition {}",
                rot.join(" ")
            );
        } else {
            let _ = writeln!(out, "{pad}\tCHANNELS 3 {}", rot.join(" "));
        }
        for c in &j.children {
            go(c, depth + 1, out);
        }
        if let Some([x, y, z]) = j.end {
            let _ = writeln!(
                out,
                "{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET {x:.5} {y:.5} {z:.5}\n{pad}\t}}"
            );
        }
        let _ = writeln!(out, "{pad}}}");
    }
    go(root, 0, out);
}

/// The channel values of figure `p` at frame `f` (degrees, file units), in file order.
fn channels(root: &J, p: usize, f: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let mut n = 0.0;
    walk(root, &mut |j, depth| {
        if depth == 0 {
            out.extend([
                9.5 + p as f64 * 20.0,
                17.7 + 0.3 * f as f64,
                -16.9 + 2.0 * f as f64,
            ]);
        }
        n += 1.0;
        for (c, _) in j.order.chars().enumerate() {
            let a = 25.0 * ((f as f64 + 1.0) * 0.7 + n * 1.3 + c as f64 * 2.1 + p as f64).sin();
            out.push((a * 1e4).round() / 1e4);
        }
    });
    out
}

/// World positions (metres) of every joint and end site, named as the importer names them.
fn world(root: &J, values: &[f64]) -> Vec<(String, DVec3)> {
    fn go(
        j: &J,
        parent: DMat4,
        depth: usize,
        values: &mut std::slice::Iter<'_, f64>,
        out: &mut Vec<(String, DVec3)>,
    ) {
        let mut t = DVec3::from(j.offset) * CMU;
        if depth == 0 {
            t = DVec3::new(
                *values.next().unwrap(),
                *values.next().unwrap(),
                *values.next().unwrap(),
            ) * CMU;
        }
        let mut r = DQuat::IDENTITY;
        for c in j.order.chars() {
            let a = values.next().unwrap().to_radians();
            r *= match c {
                'X' => DQuat::from_rotation_x(a),
                'Y' => DQuat::from_rotation_y(a),
                _ => DQuat::from_rotation_z(a),
            };
        }
        let w = parent * DMat4::from_rotation_translation(r, t);
        out.push((j.name.to_owned(), w.w_axis.truncate()));
        for c in &j.children {
            go(c, w, depth + 1, values, out);
        }
        if let Some(e) = j.end {
            out.push((
                format!("{}_end", j.name),
                w.transform_point3(DVec3::from(e) * CMU),
            ));
        }
    }
    let mut out = Vec::new();
    go(root, DMat4::IDENTITY, 0, &mut values.iter(), &mut out);
    out
}

const FRAMES: usize = 4;

fn take() -> String {
    let figures = [figure(1.0), figure(1.1)];
    let mut out = String::from("HIERARCHY\n");
    for fig in &figures {
        hierarchy(fig, &mut out);
    }
    let _ = writeln!(out, "MOTION\nFrames: {FRAMES}\nFrame Time: 0.008333");
    for f in 0..FRAMES {
        let row: Vec<String> = (0..2)
            .flat_map(|p| channels(&figures[p], p, f))
            .map(|v| format!("{v:.4}"))
            .collect();
        let _ = writeln!(out, "{}", row.join(" "));
    }
    out
}

#[test]
fn cmu_style_take_with_two_performers() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = dir.path().join("take.bvh");
    std::fs::write(&bvh, take()).unwrap();
    let kin = dir.path().join("take.kin");
    let scale = CMU.to_string();
    let (code, out, err) = kinema(&[
        "import",
        bvh.to_str().unwrap(),
        "-o",
        kin.to_str().unwrap(),
        "--scale",
        &scale,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("2 skeletons"), "{out}");
    let text = std::fs::read_to_string(&kin).unwrap();
    // Channel order to Kinema order (CONVENTIONS.md): `Z Y X` multiplies Rz·Ry·Rx = XYZ,
    // `Z X Y` is YXZ, `Y X Z` is ZXY.
    assert!(text.contains("root Hips"), "{text}");
    assert!(text.contains("joint LowerBack: gimbal(XYZ)"), "{text}");
    assert!(text.contains("joint Spine: gimbal(YXZ)"), "{text}");
    assert!(text.contains("joint RightUpLeg: gimbal(ZXY)"), "{text}");
    assert!(text.contains("effector LeftFoot_end"), "{text}");
    let (code, json, err) = kinema(&["eval", "--json", kin.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&json).unwrap();
    let anims = doc["animations"].as_object().unwrap();
    assert_eq!(anims.len(), 2, "{:?}", anims.keys().collect::<Vec<_>>());
    let figures = [figure(1.0), figure(1.1)];
    let mut worst: f64 = 0.0;
    for (p, (_, anim)) in anims.iter().enumerate() {
        let frames = anim["frames"].as_array().unwrap();
        assert_eq!(frames.len(), FRAMES);
        assert!((anim["fps"].as_f64().unwrap() - 120.0).abs() < 0.01);
        for (f, fr) in frames.iter().enumerate() {
            for (name, e) in world(&figures[p], &channels(&figures[p], p, f)) {
                let got = fr["joints"][&name]["position"]
                    .as_array()
                    .unwrap_or_else(|| panic!("{name}"));
                let got = DVec3::new(
                    got[0].as_f64().unwrap(),
                    got[1].as_f64().unwrap(),
                    got[2].as_f64().unwrap(),
                );
                worst = worst.max((got - e).length());
                assert!(
                    (got - e).length() < 1e-4,
                    "performer {p} frame {f} `{name}`: {got} vs {e}"
                );
            }
        }
    }
    println!("CMU-style take: max world joint error {worst:.3e} m");
}

fn import_fails(input: &Path, output: &Path) -> (i32, String) {
    let (code, _, err) = kinema(&[
        "import",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
    ]);
    assert!(!err.contains("panicked"), "{err}");
    (code, err)
}

#[test]
fn bad_files_are_diagnostics_and_leave_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.kin");
    std::fs::write(&out, "// keep me\n").unwrap();
    let text = take();

    // A take cut in the middle of its motion data: line and column, the line shown.
    let cut = dir.path().join("cut.bvh");
    std::fs::write(&cut, &text[..text.len() - 40]).unwrap();
    let (code, err) = import_fails(&cut, &out);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("error[kinema::import]"), "{err}");
    let at = format!("{}:", cut.display());
    let pos = err.lines().find(|l| l.contains("-->")).unwrap_or_default();
    assert!(pos.contains(&at), "{err}");
    let mut nums = pos.rsplit(':').take(2).map(|n| n.trim().parse::<usize>());
    assert!(nums.all(|n| n.is_ok_and(|n| n > 0)), "{err}");

    // A syntax error in the hierarchy.
    let bad = dir.path().join("bad.bvh");
    std::fs::write(
        &bad,
        text.replacen("OFFSET 0.00000 2.00000", "OFFSET 0.00000 two", 1),
    )
    .unwrap();
    let (code, err) = import_fails(&bad, &out);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(&format!("{}:", bad.display())) && err.contains('^'),
        "{err}"
    );

    // A glTF node cycle names its JSON path.
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut doc: Value = serde_json::from_str(
        &std::fs::read_to_string(fixtures.join("blender_style.gltf")).unwrap(),
    )
    .unwrap();
    doc["nodes"][4]["children"] = serde_json::json!([1]);
    let cyc = dir.path().join("cycle.gltf");
    std::fs::write(&cyc, serde_json::to_vec(&doc).unwrap()).unwrap();
    std::fs::copy(
        fixtures.join("blender_style.bin"),
        dir.path().join("blender_style.bin"),
    )
    .unwrap();
    let (code, err) = import_fails(&cyc, &out);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("at nodes[4].children[0]"), "{err}");

    // A truncated GLB: a byte offset.
    let glb = std::fs::read(fixtures.join("three_style.glb")).unwrap();
    let short = dir.path().join("short.glb");
    std::fs::write(&short, &glb[..glb.len() / 2]).unwrap();
    let (code, err) = import_fails(&short, &out);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("-->"), "{err}");

    // Usage errors: exit 2.
    for (input, output) in [
        (dir.path().join("none.bvh"), out.clone()),
        (dir.path().join("x.fbx"), out.clone()),
        (cut.clone(), dir.path().join("out.glb")),
    ] {
        if input.extension().is_some_and(|e| e == "fbx") {
            std::fs::write(&input, "FBX").unwrap();
        }
        let (code, err) = import_fails(&input, &output);
        assert_eq!(code, 2, "{}: {err}", input.display());
    }
    let (code, _, _) = kinema(&[
        "import",
        bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--reduce",
        "-1",
    ]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "// keep me\n");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("kinema-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A hierarchy whose joints all have `CHANNELS 0` holds no motion: its frames are blank
/// lines, or missing (writers differ). It imports as the skeleton alone, with a note that
/// says why; values on a frame line are still an error at that line.
#[test]
fn a_hierarchy_without_channels_imports_as_its_skeleton() {
    let dir = tempfile::tempdir().unwrap();
    let head = "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n  JOINT spine\n  {\n    \
                OFFSET 0 10 0\n    CHANNELS 0\n    End Site\n    {\n      OFFSET 0 5 0\n    }\n  \
                }\n}\nMOTION\nFrames: 3\nFrame Time: 0.033333\n";
    for (name, frames) in [("blank", "\n\n\n"), ("none", ""), ("spaces", "  \n \n")] {
        let input = dir.path().join(format!("{name}.bvh"));
        let out = dir.path().join(format!("{name}.kin"));
        std::fs::write(&input, format!("{head}{frames}")).unwrap();
        let (code, stdout, err) = kinema(&[
            "import",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        let script = std::fs::read_to_string(&out).unwrap();
        assert!(script.contains(&format!("skeleton {name} {{")), "{script}");
        assert!(script.contains("root hips {"), "{script}");
        assert!(script.contains("joint spine:"), "{script}");
        assert!(
            !script
                .lines()
                .any(|l| l.trim_start().starts_with("animation ")),
            "{script}"
        );
        assert!(
            script.contains("no channels, so its 3 frames hold no values"),
            "{name}: {script}\n{stdout}"
        );
        let (code, _, err) = kinema(&["check", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    let input = dir.path().join("values.bvh");
    std::fs::write(&input, format!("{head}\n  1 2 3\n\n")).unwrap();
    let (code, err) = import_fails(&input, &dir.path().join("values.kin"));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("hierarchy has no channels"), "{err}");
    assert!(err.contains("values.bvh:20:3"), "{err}");
}

/// A file that reads but holds a take no script can carry (a key at 3e38 s: more frames
/// than the budget) is a `kinema::import` diagnostic like an unreadable one, exit 1, the
/// output left alone.
#[test]
fn a_take_past_the_frame_budget_is_an_import_diagnostic() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    for x in [0.0f32, 3e38, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0] {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(dir.path().join("far.bin"), &bytes).unwrap();
    let doc = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "root", "children": [1]}, {"name": "tip", "translation": [0, 1, 0]}],
        "buffers": [{"byteLength": 32, "uri": "far.bin"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
                        {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
             "min": [0.0], "max": [3e38]},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
        "animations": [{"name": "a", "samplers": [{"input": 0, "output": 1}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
    });
    let input = dir.path().join("far.gltf");
    std::fs::write(&input, serde_json::to_vec(&doc).unwrap()).unwrap();
    let out = dir.path().join("far.kin");
    let (code, err) = import_fails(&input, &out);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.starts_with("error[kinema::import]: cannot import"),
        "{err}"
    );
    assert!(
        err.contains("animation `a`") && err.contains("--max-frames"),
        "{err}"
    );
    // Where: the animation by index and name, the key, its sampler's input accessor and
    // its channel.
    assert!(
        err.contains("animation `a` (animations[0] `a` in the file), key 1 at 3.000e38 s:"),
        "{err}"
    );
    assert!(
        err.contains("--> ")
            && err.contains(
                "far.gltf: at animations[0].samplers[0].input (accessor 0), key 1 (channels[0])"
            ),
        "{err}"
    );
    assert!(!out.exists());
}

/// Offsets each finite whose sum along the chain passes f64 (`OFFSET 0 1e308 0` twice), or
/// one past the f32 that glTF holds (`OFFSET 0 1e39 0`), are refused by the import, of the
/// file, rather than written as a script `check` refuses (it passed them, and `eval` or
/// `run -o out.glb` refused them); likewise a frame whose root position takes a joint there.
#[test]
fn offsets_past_what_files_hold_are_refused_by_the_import() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = |root: &str, spine: &str, frame: &str| {
        format!(
            "HIERARCHY\nROOT hips\n{{\n  OFFSET 0 {root} 0\n  CHANNELS 3 Xposition Yposition \
             Zposition\n  JOINT spine\n  {{\n    OFFSET 0 {spine} 0\n    CHANNELS 1 Zrotation\n    \
             End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n}}\nMOTION\nFrames: 2\nFrame \
             Time: 0.1\n0 0 0 0\n{frame}\n"
        )
    };
    for (name, text, says) in [
        (
            "rest",
            bvh("1e308", "1e308", "0 0 0 0"),
            "the rest of skeleton",
        ),
        ("frame", bvh("0", "1", "0 1e308 0 0"), "frame 2"),
        ("f32", bvh("0", "1e39", "0 0 0 0"), "the rest of skeleton"),
    ] {
        let input = dir.path().join(format!("{name}.bvh"));
        std::fs::write(&input, text).unwrap();
        let out = dir.path().join(format!("{name}.kin"));
        let (code, err) = import_fails(&input, &out);
        assert_eq!(code, 1, "{name}: {err}");
        assert!(err.starts_with("error[kinema::import]"), "{err}");
        assert!(
            err.contains(says) && err.contains("past 3.4e38 m, the largest number a glTF file"),
            "{err}"
        );
        assert!(!err.contains("a bug in"), "{err}");
        assert!(!out.exists());
    }
}

/// A joint renamed because an earlier joint has its name gets the comment that says so (it
/// went on the earlier joint, saying "Kinema's name rules"), and a name holding a bidi
/// override is shown escaped in its comment, so no editor shows the script reordered.
#[test]
fn renamed_duplicates_and_invisible_characters_are_said_where_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let limb = |name: &str, x: u8| {
        format!(
            "  JOINT {name}\n  {{\n    OFFSET {x} 1 0\n    CHANNELS 3 Zrotation Xrotation \
             Yrotation\n    End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n"
        )
    };
    let text = format!(
        "HIERARCHY\nROOT hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n{}{}{}}}\nMOTION\nFrames: 1\nFrame Time: 0.1\n{}\n",
        limb("arm", 0),
        limb("arm", 1),
        limb("le\u{202E}ft", 2),
        ["0"; 15].join(" ")
    );
    let input = dir.path().join("dup.bvh");
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("dup.kin");
    let (code, _, err) = kinema(&[
        "import",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let script = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = script.lines().map(str::trim).collect();
    let at = |prefix: &str| lines.iter().position(|l| l.starts_with(prefix)).unwrap();
    assert_eq!(
        lines[at("joint arm_2:") - 1],
        "// `arm_2` is `arm` in the file (an earlier joint has that name)",
        "{script}"
    );
    assert!(
        lines[at("joint arm:") - 1].starts_with("root hips"),
        "{script}"
    );
    assert!(!script.contains('\u{202E}'), "{script}");
    assert!(script.contains("le\\u{202E}ft"), "{script}");
    let (code, _, err) = kinema(&["check", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}
