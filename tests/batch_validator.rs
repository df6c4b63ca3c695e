//! The 49 outputs of the 50-clip batch (`tests/batch.rs`) are clean for the Khronos
//! glTF-Validator: no errors, no warnings. Needs node and the validator package: ignored in a
//! plain `cargo test`, run by `.ci/run` with `--ignored`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "batch_support/mod.rs"]
mod batch_support;
#[path = "export_support/validator.rs"]
mod validator;

use batch_support::{KIN_CLIPS, RHAI_CLIPS, workspace};

#[test]
#[ignore = "needs node and .ci/node_modules/gltf-validator (.ci/install-validator.sh); .ci/run runs it with --ignored"]
fn forty_nine_outputs_are_validator_clean() {
    let (node, script) = validator::validator();
    let ws = workspace(30);
    let out = ws.batch(&["-j", "2"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let models: Vec<_> = ws
        .outputs()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "glb" || e == "gltf"))
        .collect();
    assert_eq!(models.len(), KIN_CLIPS + RHAI_CLIPS - 1);
    for p in &models {
        let (errors, warnings, report) = validator::validate(&node, &script, p);
        assert_eq!((errors, warnings), (0, 0), "{}: {report}", p.display());
    }
}
