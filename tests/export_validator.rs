//! The Khronos glTF-Validator (npm package `gltf-validator`, pinned in .ci/package-lock.json,
//! installed by .ci/install-validator.sh) must report 0 errors and 0 warnings on everything we
//! write: `.gltf` + `.bin` and `.glb`, baked and not, animated and static, single joint.
//!
//! The test needs node and the package, so it is `#[ignore]`d: plain `cargo test` lists it
//! as ignored (with the reason), never as passed. `.ci/run` installs the validator and runs
//! it with `--ignored`; run that way without node or the package, it fails.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::Path;

use export_support::validator::{validate, validator};
use glam::DVec3;
use kinema::export::{ExportOptions, write_model};
use kinema::model::Model;
use kinema::skeleton::SkeletonBuilder;

#[test]
#[ignore = "needs node and .ci/node_modules/gltf-validator (.ci/install-validator.sh); .ci/run runs it with --ignored"]
fn validator_reports_no_errors_and_no_warnings() {
    let (node, script) = validator();
    let dir = tempfile::tempdir().unwrap();
    let mut b = SkeletonBuilder::new("dot");
    b.add_root("dot", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let single = Model {
        masses: Vec::new(),
        skeletons: vec![b.build().unwrap()],
        ..Default::default()
    };
    let humanoid = export_support::humanoid_model(2.0, 30.0);
    let cases: Vec<(&str, &Model, ExportOptions)> = vec![
        ("walk", &humanoid, ExportOptions::default()),
        (
            "walk_baked",
            &humanoid,
            ExportOptions {
                bake_fps: Some(24.0),
                ..Default::default()
            },
        ),
        (
            "reach",
            &humanoid,
            ExportOptions {
                pose: Some("reach".into()),
                animation: Some("walk".into()),
                ..Default::default()
            },
        ),
        ("single", &single, ExportOptions::default()),
    ];
    let scripts = export_support::shipped_scripts();
    let mut cases = cases;
    for (name, model) in scripts.iter().filter(|(_, m)| !m.skeletons.is_empty()) {
        cases.push((name.as_str(), model, ExportOptions::default()));
        cases.push((
            name.as_str(),
            model,
            ExportOptions {
                bake_fps: Some(30.0),
                ..Default::default()
            },
        ));
    }
    let mut summary = Vec::new();
    for (n, (name, model, options)) in cases.iter().enumerate() {
        let name = format!("{n}_{name}");
        for ext in ["gltf", "glb"] {
            let path = dir.path().join(format!("{name}.{ext}"));
            write_model(model, &path, options).unwrap();
            let (errors, warnings, report) = validate(&node, &script, &path);
            let messages: Vec<String> = report["issues"]["messages"]
                .as_array()
                .map(|m| {
                    m.iter()
                        .map(|x| format!("{} {} {}", x["code"], x["pointer"], x["message"]))
                        .collect()
                })
                .unwrap_or_default();
            summary.push(format!(
                "{name}.{ext}: {errors} errors, {warnings} warnings, {} infos",
                report["issues"]["numInfos"]
            ));
            assert_eq!((errors, warnings), (0, 0), "{name}.{ext}: {messages:#?}");
        }
    }
    eprintln!(
        "glTF-Validator {}:\n  {}",
        validator_version(),
        summary.join("\n  ")
    );
}

fn validator_version() -> String {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(".ci/node_modules/gltf-validator/package.json");
    std::fs::read_to_string(p)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["version"].as_str().map(str::to_string))
        .unwrap_or_default()
}
