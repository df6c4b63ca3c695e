//! Property tests of the whole `kinema import` path (read, write the script, format, check:
//! [`kinema::import::import_script`], what the command runs before its atomic write) on
//! truncated and mutated BVH, glTF and GLB files: never a panic, and a file the importer
//! accepts always becomes a script that formats and checks (no `Internal` failure).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::PathBuf;

use kinema::export::BvhReadOptions;
use kinema::import::{ImportFailure, import_script};
use proptest::prelude::*;

use export_support::{fixture_bytes as fixture, mutate, own_glb};

/// Writes `bytes` as `name` in a fresh folder and runs the import path on it; fails the
/// test on an `Internal` failure (an accepted file whose script does not check).
fn import(name: &str, bytes: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    match import_script(&path, "out.kin", &BvhReadOptions::default(), Some(1e-3)) {
        Ok(script) => {
            assert!(!script.text.is_empty());
            Ok(())
        }
        Err(ImportFailure::Internal(d)) => Err(format!(
            "{name}: the script does not check:\n{}",
            kinema::lang::render_diagnostics(&d)
        )),
        Err(ImportFailure::Input(_) | ImportFailure::Emit(_)) => Ok(()),
    }
}

#[test]
fn the_unmutated_fixtures_import() {
    for name in [
        "cmu_style.bvh",
        "mocap_two_roots.bvh",
        "three_style.glb",
        "three_style.gltf",
    ] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, fixture(name)).unwrap();
        assert!(
            import_script(&path, "out.kin", &BvhReadOptions::default(), None).is_ok(),
            "{name}"
        );
    }
}

/// Files the random-file sweeps found that once made a script that does not check, each
/// named for what it has (`tests/fixtures/found/`).
#[test]
fn the_files_the_sweeps_found_import() {
    // 24 nodes, no skin; an all-STEP take beside CUBICSPLINE ones: a free joint no channel
    // of the STEP take keys was written `interpolate n20 linear` (1 file in 24 of such
    // random files), which the checker refuses for a free joint.
    import(
        "step_take_unkeyed_free_joint.glb",
        &fixture("found/step_take_unkeyed_free_joint.glb"),
    )
    .unwrap();
}

#[test]
fn every_truncation_of_a_bvh_take_is_handled() {
    let text = fixture("mocap_two_roots.bvh");
    for n in 0..text.len() {
        import("take.bvh", &text[..n]).unwrap();
    }
}

#[test]
fn truncations_of_gltf_and_glb_are_handled() {
    let gltf = fixture("three_style.gltf");
    for n in (0..gltf.len()).step_by(13) {
        import("cut.gltf", &gltf[..n]).unwrap();
    }
    let glb = own_glb();
    for n in (0..glb.len()).step_by(glb.len() / 97 + 1) {
        import("cut.glb", &glb[..n]).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn mutated_bvh_imports_or_is_an_error(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..8)) {
        for name in ["cmu_style.bvh", "mocap_two_roots.bvh"] {
            let r = import(name, &mutate(fixture(name), &edits));
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }

    #[test]
    fn mutated_bvh_digits_import_or_are_errors(edits in prop::collection::vec((0.0f64..1.0, 0u8..2, b'0'..=b'9'), 1..6)) {
        // Digits keep most mutations well formed, so the numbers reach the script.
        let r = import("cmu_style.bvh", &mutate(fixture("cmu_style.bvh"), &edits));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn mutated_gltf_json_imports_or_is_an_error(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), b'0'..=b'9'), 1..6)) {
        let r = import("three_style.gltf", &mutate(fixture("three_style.gltf"), &edits));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn mutated_glb_imports_or_is_an_error(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..6)) {
        for bytes in [fixture("three_style.glb"), own_glb().to_vec()] {
            let r = import("model.glb", &mutate(bytes, &edits));
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }
}
