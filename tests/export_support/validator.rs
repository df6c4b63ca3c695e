//! The Khronos glTF-Validator (npm package `gltf-validator`, pinned in .ci/package-lock.json,
//! installed by .ci/install-validator.sh), for every test that checks a written glTF file.
//! Without node or the package a test that asks for it fails: such tests are `#[ignore]`d
//! with their reason, and `.ci/run` runs them with `--ignored`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// `node .ci/validate.mjs`; panics (the test fails) when node or the package is missing, so a
/// test that needs the validator is `#[ignore]`d with its reason and run where it is installed.
pub fn validator() -> (PathBuf, PathBuf) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join(".ci/validate.mjs");
    let package = root.join(".ci/node_modules/gltf-validator");
    let node_ok = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(node_ok, "glTF validation cannot run: node is not installed");
    assert!(
        package.join("package.json").exists(),
        "glTF validation cannot run: the gltf-validator package is not installed (run .ci/install-validator.sh)"
    );
    (PathBuf::from("node"), script)
}

/// Runs the validator on `file` and returns (errors, warnings, the report).
pub fn validate(node: &Path, script: &Path, file: &Path) -> (u64, u64, serde_json::Value) {
    let out = Command::new(node).arg(script).arg(file).output().unwrap();
    assert!(
        out.status.success(),
        "validator failed on {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let issues = &report["issues"];
    (
        issues["numErrors"].as_u64().unwrap(),
        issues["numWarnings"].as_u64().unwrap(),
        report,
    )
}
