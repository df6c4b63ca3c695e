//! `kinema lsp`'s features on the shipped scripts (scripts/*.kin) and on broken ones:
//! hover, definition, references, completion, with exact ranges and texts.

mod lsp_common;

use lsp_common::{Client, folder, pos, range, root, uri};
use serde_json::{Value, json};

fn script(name: &str) -> (String, String) {
    let path = root().join("scripts").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    (uri(&path), text)
}

fn open_script(c: &mut Client, name: &str) -> (String, String) {
    let (u, text) = script(name);
    c.open(&u, &text);
    let d = c.diagnostics_for(&u, 1);
    assert_eq!(d["diagnostics"], json!([]), "{name} has diagnostics");
    (u, text)
}

fn hover_text(c: &mut Client, u: &str, at: (u32, u32)) -> (String, Value) {
    let h = c.at("textDocument/hover", u, at.0, at.1);
    (
        h["contents"]["value"].as_str().unwrap_or("").to_owned(),
        h["range"].clone(),
    )
}

#[test]
fn hover_on_a_joint_shows_type_dof_limits_q_chain_and_rest_position() {
    let (mut c, _) = Client::start(json!({}));
    let (u, text) = open_script(&mut c, "arm.kin");
    let at = pos(&text, "elbow = -45deg", 0, 2);
    let (h, r) = hover_text(&mut c, &u, at);
    assert_eq!(
        h,
        "**joint** `elbow` of skeleton `arm`\n\nhinge(x), 1 DOF, `q[12]`\n\nlimits: -150°..0°\n\n\
         parent chain: elbow ← shoulder ← spine ← pelvis\n\nrest world position: (0.2, 1.2, 0) m"
    );
    assert_eq!(r, range((at.0, at.1 - 2), (at.0, at.1 + 3)));
    // A free joint: three numbers in q, swing and twist.
    let (h, _) = hover_text(&mut c, &u, pos(&text, "shoulder = euler", 0, 0));
    assert!(h.contains("free, 3 DOF, `q[9..12]`"), "{h}");
    assert!(
        h.contains("swing: 120°") && h.contains("twist: -90°..90°"),
        "{h}"
    );
    // An effector: its chain.
    let (h, _) = hover_text(&mut c, &u, pos(&text, "hand at", 0, 1));
    assert!(
        h.contains("chain: hand ← wrist ← elbow ← shoulder ← spine ← pelvis"),
        "{h}"
    );
    assert!(h.contains("rest world position: (0.2, 0.87, 0) m"), "{h}");
    // A number with a unit, in SI units.
    let (h, r) = hover_text(&mut c, &u, pos(&text, "5cm", 0, 1));
    assert_eq!(h, "5cm = 0.05 m");
    let p = pos(&text, "5cm", 0, 0);
    assert_eq!(r, range(p, (p.0, p.1 + 3)));
    let (h, _) = hover_text(&mut c, &u, pos(&text, "-45deg", 0, 2));
    assert_eq!(h, "45deg = 0.7854 rad");
    // A skeleton, a pose.
    let (h, _) = hover_text(&mut c, &u, pos(&text, "arm from rest", 0, 0));
    assert_eq!(
        h,
        "**skeleton** `arm`\n\n7 joints, 1 effectors, 18 DOF (`q` has 18 numbers)"
    );
    let (h, _) = hover_text(&mut c, &u, pos(&text, "reach {", 0, 0));
    assert_eq!(h, "**pose** `reach` on `arm` from rest: 5 joints set");
    let (h, _) = hover_text(&mut c, &u, pos(&text, "wave_up", 0, 0));
    assert_eq!(h, "**pose** `wave_up` on `arm` from `reach`: 3 joints set");
}

#[test]
fn hover_on_solves_and_animations_summarises_the_model() {
    let (mut c, _) = Client::start(json!({}));
    let (u, text) = open_script(&mut c, "arm_wave.kin");
    let (h, _) = hover_text(&mut c, &u, pos(&text, "reach2", 0, 1));
    assert!(
        h.starts_with("**solve** `reach2` on `arm`: 1 goal\n\ndls: converged, "),
        "{h}"
    );
    assert!(h.contains(" iterations, position error "), "{h}");
    let (h, _) = hover_text(&mut c, &u, pos(&text, "wave on", 0, 1));
    assert!(
        h.starts_with(
            "**animation** `wave` on `arm`: 3 keys, 1 s (0..1 s), clamped\n\n30 fps, 31 frames"
        ),
        "{h}"
    );
    assert!(h.contains("pin `hand` 0.8..1 s: drift at most "), "{h}");
    // A balance along time: its worst distance from the support.
    let (u2, text2) = open_script(&mut c, "lean_balance.kin");
    let (h, _) = hover_text(&mut c, &u2, pos(&text2, "lean on", 0, 1));
    assert!(
        h.contains(
            "balance over l_sole, r_sole, l_toe_tip, r_toe_tip 0..2 s: centre of mass at most "
        ),
        "{h}"
    );
    // Frames at the animation's rate.
    let (w, wt) = script("walk.kin");
    c.open(&w, &wt);
    let _ = c.diagnostics_for(&w, 1);
    let (h, _) = hover_text(&mut c, &w, pos(&wt, "0.05s", 0, 1));
    assert_eq!(h, "0.05s = 0.05 s");
}

#[test]
fn definition_and_references_across_imports() {
    let (mut c, _) = Client::start(json!({}));
    let (u, text) = open_script(&mut c, "arm_wave.kin");
    let (arm_uri, arm) = script("arm.kin");
    // `hand` in `ik hand` -> its declaration in arm.kin.
    let d = c.at(
        "textDocument/definition",
        &u,
        pos(&text, "ik hand", 0, 3).0,
        pos(&text, "ik hand", 0, 3).1,
    );
    let decl = pos(&arm, "hand at", 0, 0);
    assert_eq!(
        d,
        json!({ "uri": arm_uri, "range": range(decl, (decl.0, decl.1 + 4)) })
    );
    // The pose `reach` used in a solve and in keys.
    let at = pos(&text, "0s: reach", 0, 4);
    let d = c.at("textDocument/definition", &u, at.0, at.1);
    let decl = pos(&arm, "reach on", 0, 0);
    assert_eq!(d["range"], range(decl, (decl.0, decl.1 + 5)));
    // The import path -> the file.
    let at = pos(&text, "\"arm.kin\"", 0, 2);
    let d = c.at("textDocument/definition", &u, at.0, at.1);
    assert_eq!(d, json!({ "uri": arm_uri, "range": range((0, 0), (0, 0)) }));
    // Every `hand` in arm_wave.kin, with its declaration in arm.kin.
    let at = pos(&text, "pin hand", 0, 4);
    let refs = c.request(
        "textDocument/references",
        json!({ "textDocument": { "uri": u }, "position": { "line": at.0, "character": at.1 },
                "context": { "includeDeclaration": true } }),
    );
    let mut want = vec![
        json!({ "uri": u, "range": range(pos(&text, "ik hand", 0, 3), (pos(&text, "ik hand", 0, 3).0, pos(&text, "ik hand", 0, 7).1)) }),
    ];
    want.push(json!({ "uri": u, "range": range(pos(&text, "ik hand", 1, 3), (pos(&text, "ik hand", 1, 3).0, pos(&text, "ik hand", 1, 7).1)) }));
    want.push(json!({ "uri": u, "range": range(at, (at.0, at.1 + 4)) }));
    let decl = pos(&arm, "hand at", 0, 0);
    want.insert(
        0,
        json!({ "uri": arm_uri, "range": range(decl, (decl.0, decl.1 + 4)) }),
    );
    let mut got = refs.as_array().cloned().unwrap_or_default();
    let key = |v: &Value| v.to_string();
    got.sort_by_key(key);
    want.sort_by_key(key);
    assert_eq!(got, want);
    // Constants.
    let (a, at_text) = (arm_uri.clone(), arm.clone());
    c.open(&a, &at_text);
    let _ = c.diagnostics_for(&a, 1);
    let at = pos(&arm, "-upper", 0, 1);
    let d = c.at("textDocument/definition", &a, at.0, at.1);
    let decl = pos(&arm, "upper =", 0, 0);
    assert_eq!(d["range"], range(decl, (decl.0, decl.1 + 5)));
}

#[test]
fn definition_in_a_broken_script_resolves_what_parses() {
    let text = "skeleton s {\n  root hips {\n    joint knee: hinge(x)\n  }\n}\npose p on s { kne = 10deg }\npose q on s { knee = 5deg }\npose r on s { knee = }\n";
    let dir = folder(&[("b.kin", text)]);
    let u = uri(&dir.path().join("b.kin"));
    let (mut c, _) = Client::start(json!({}));
    c.open(&u, text);
    let d = c.diagnostics_for(&u, 1);
    let codes: Vec<&str> = d["diagnostics"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|x| x["code"].as_str())
        .collect();
    assert_eq!(codes, vec!["kinema::unknown_joint", "kinema::syntax"]);
    let at = pos(text, "knee = 5deg", 0, 1);
    let d = c.at("textDocument/definition", &u, at.0, at.1);
    let decl = pos(text, "knee:", 0, 0);
    assert_eq!(d["range"], range(decl, (decl.0, decl.1 + 4)));
    // Nothing under a misspelt name.
    let at = pos(text, "kne =", 0, 1);
    assert_eq!(c.at("textDocument/definition", &u, at.0, at.1), Value::Null);
}

fn labels(v: &Value) -> Vec<String> {
    v.as_array()
        .into_iter()
        .flatten()
        .filter_map(|i| i["label"].as_str().map(str::to_owned))
        .collect()
}

/// Completions at the end of `prefix`, in a document `prefix + suffix` next to the scripts.
fn complete(c: &mut Client, prefix: &str, suffix: &str) -> Vec<String> {
    let text = format!("{prefix}{suffix}");
    let u = uri(&root().join("scripts/__completion__.kin"));
    c.open(&u, &text);
    let line = prefix.matches('\n').count() as u32;
    let line_len = prefix
        .rsplit('\n')
        .next()
        .unwrap_or("")
        .encode_utf16()
        .count() as u32;
    let r = c.at("textDocument/completion", &u, line, line_len);
    labels(&r)
}

#[test]
fn completion_by_context() {
    let (mut c, _) = Client::start(json!({}));
    let head = "import \"arm.kin\"\n";
    // Joints of the skeleton in scope, in a pose.
    let got = complete(&mut c, &format!("{head}pose p on arm {{\n  "), "\n}\n");
    assert_eq!(
        got,
        [
            "pelvis", "spine", "shoulder", "elbow", "wrist", "hand", "lift", "slider"
        ]
    );
    // Effectors first after `ik` (the skeleton of a solve's start pose).
    let got = complete(
        &mut c,
        &format!("{head}solve s from reach {{\n  ik "),
        "\n}\n",
    );
    assert_eq!(got.first().map(String::as_str), Some("hand"));
    assert_eq!(got.len(), 8);
    // Methods after `using`, their parameters inside the parentheses.
    let got = complete(&mut c, &format!("{head}solve s from reach using "), "");
    let methods: Vec<String> = kinema::ik::params::METHODS
        .iter()
        .map(|m| m.name.to_owned())
        .collect();
    assert_eq!(got, methods);
    let got = complete(
        &mut c,
        &format!("{head}solve s from reach using ccd(max_iters: 3, "),
        "",
    );
    let params: Vec<String> = kinema::ik::params::find_language_method("ccd")
        .map(|m| m.params.iter().map(|p| p.name.to_owned()).collect())
        .unwrap_or_default();
    assert_eq!(got, params);
    assert!(got.contains(&"max_angle".to_owned()));
    // Easings, interpolations, units, skeletons, poses.
    let anim = format!("{head}animation a on arm {{\n  fps 30\n  0s: reach");
    assert_eq!(
        complete(&mut c, &format!("{anim} ease "), "\n}\n"),
        ["in", "out", "in-out", "cubic-bezier"]
    );
    let modes: Vec<&str> = kinema::lang::ast::InterpMode::ALL
        .iter()
        .map(|m| m.as_str())
        .collect();
    assert_eq!(
        complete(&mut c, &format!("{anim}\n  interpolate elbow "), "\n}\n"),
        modes
    );
    assert_eq!(
        complete(&mut c, &format!("{anim} interpolate "), "\n}\n"),
        modes
    );
    let got = complete(&mut c, &format!("{anim}\n  interpolate "), "\n}\n");
    assert_eq!(got.first().map(String::as_str), Some("*"));
    assert!(got.contains(&"elbow".to_owned()));
    // `pin .. auto(`: the contact table's parameters.
    assert_eq!(
        complete(&mut c, &format!("{anim}\n  pin hand auto("), ")\n}\n"),
        kinema::anim::CONTACT_PARAMS
            .iter()
            .map(|p| p.name.to_owned())
            .collect::<Vec<_>>()
    );
    // `= retarget "FILE" (`: the one table of retarget options, contact parameters after.
    assert_eq!(
        complete(
            &mut c,
            &format!("{head}animation w on arm = retarget \"walk.bvh\" (map: \"m.toml\", "),
            ")\n"
        ),
        kinema::retarget::option_names()
            .map(str::to_owned)
            .collect::<Vec<_>>()
    );
    assert_eq!(
        complete(&mut c, &format!("{anim}\n  pin "), "\n}\n")
            .first()
            .map(String::as_str),
        Some("hand")
    );
    // `balance over`: the support points, effectors first, after `over` and each comma;
    // `balance` itself is a statement of animations and solves.
    assert_eq!(
        complete(&mut c, &format!("{anim}\n  balance "), "\n}\n"),
        ["over"]
    );
    for line in ["balance over ", "balance over hand, "] {
        let got = complete(&mut c, &format!("{anim}\n  {line}"), "\n}\n");
        assert_eq!(got.first().map(String::as_str), Some("hand"), "{line}");
        assert_eq!(got.len(), 8, "{line}");
    }
    assert!(complete(&mut c, &format!("{anim}\n  "), "\n}\n").contains(&"balance".to_owned()));
    assert!(
        complete(&mut c, &format!("{head}solve s from reach {{\n  "), "\n}\n")
            .contains(&"balance".to_owned())
    );
    assert_eq!(
        complete(
            &mut c,
            &format!("{anim}\n  1s: {{ elbow = 30de"),
            "g }\n}\n"
        ),
        [
            "deg", "rad", "s", "ms", "f", "m", "cm", "mm", "m/s", "cm/s", "kg", "g"
        ]
    );
    assert_eq!(complete(&mut c, &format!("{head}pose p on "), ""), ["arm"]);
    assert_eq!(
        complete(&mut c, &format!("{head}pose p on arm from "), ""),
        ["rest", "reach", "wave_up"]
    );
    assert_eq!(
        complete(&mut c, &format!("{anim}\n  1s: "), "\n}\n"),
        ["rest", "reach", "wave_up"]
    );
    // Keywords at the top level.
    assert_eq!(
        complete(&mut c, head, ""),
        ["import", "let", "skeleton", "pose", "solve", "animation"]
    );
    assert_eq!(
        complete(
            &mut c,
            &format!("{head}skeleton k {{\n  root r {{\n    joint j: "),
            "\n  }\n}\n"
        ),
        ["hinge", "universal", "gimbal", "free", "translational"]
    );
}

#[test]
fn completion_replaces_the_partial_word() {
    let (mut c, _) = Client::start(json!({}));
    let text = "import \"arm.kin\"\nanimation a on arm {\n  0s: reach ease in-o\n}\n";
    let u = uri(&root().join("scripts/__completion2__.kin"));
    c.open(&u, text);
    let at = pos(text, "in-o", 0, 4);
    let r = c.at("textDocument/completion", &u, at.0, at.1);
    let item = r
        .as_array()
        .and_then(|v| v.iter().find(|i| i["label"] == "in-out"))
        .cloned();
    let edit = item.map(|i| i["textEdit"].clone()).unwrap_or_default();
    assert_eq!(edit["range"], range((at.0, at.1 - 4), at));
    assert_eq!(edit["newText"], "in-out");
}
