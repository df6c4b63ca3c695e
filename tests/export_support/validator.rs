//! The Khronos glTF-Validator (npm package `gltf-validator`, pinned in .ci/package-lock.json,
//! installed by .ci/install-validator.sh), for every test that checks a written glTF file.
//! Without node or the package a test skips loudly, except in CI (env `CI` set), where it
//! fails.

use std::path::{Path, PathBuf};
use std::process::Command;

/// `node .ci/validate.mjs`, if node and the validator package are installed.
pub fn validator() -> Option<(PathBuf, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join(".ci/validate.mjs");
    let package = root.join(".ci/node_modules/gltf-validator");
    let node_ok = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let missing = if !node_ok {
        Some("node is not installed")
    } else if !package.join("package.json").exists() {
        Some("the gltf-validator package is not installed (run .ci/install-validator.sh)")
    } else {
        None
    };
    match missing {
        None => Some((PathBuf::from("node"), script)),
        Some(why) if std::env::var_os("CI").is_some() => {
            panic!("glTF validation cannot run in CI: {why}")
        }
        Some(why) => {
            eprintln!("\n*** SKIPPED: glTF-Validator test: {why} ***\n");
            None
        }
    }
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
