//! Property tests: truncated and mutated BVH, glTF and GLB input never makes an importer
//! panic (every outcome is `Ok` or an `ImportError`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use kinema::export::{BvhReadOptions, read_bvh_str, read_gltf_slice};
use proptest::prelude::*;

use export_support::{fixture_bytes as fixture, mutate, own_glb};

#[test]
fn every_truncation_of_a_bvh_file_is_handled() {
    let text = String::from_utf8(fixture("mocap_two_roots.bvh")).unwrap();
    for n in (0..text.len()).filter(|n| text.is_char_boundary(*n)) {
        let r = read_bvh_str(&text[..n], &BvhReadOptions::default());
        if n + 4 < text.len() {
            assert!(r.is_err(), "a prefix of {n} bytes was accepted");
        }
    }
}

#[test]
fn every_truncation_of_a_glb_file_is_handled() {
    let glb = fixture("three_style.glb");
    for n in 0..glb.len() {
        assert!(read_gltf_slice(&glb[..n], None).is_err(), "{n}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mutated_bvh_never_panics(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..8)) {
        for name in ["cmu_style.bvh", "mocap_two_roots.bvh"] {
            let bytes = mutate(fixture(name), &edits);
            let text = String::from_utf8_lossy(&bytes);
            let _ = read_bvh_str(&text, &BvhReadOptions::default());
        }
    }

    #[test]
    fn mutated_gltf_json_never_panics(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), b'0'..=b'9'), 1..6)) {
        // Digits keep most mutations valid JSON, so they reach the structural checks.
        let bytes = mutate(fixture("three_style.gltf"), &edits);
        let _ = read_gltf_slice(&bytes, None);
    }

    #[test]
    fn mutated_glb_never_panics(edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..6)) {
        let _ = read_gltf_slice(&mutate(fixture("three_style.glb"), &edits), None);
        let _ = read_gltf_slice(&mutate(own_glb().to_vec(), &edits), None);
    }

    #[test]
    fn truncated_own_glb_is_an_error(cut in 0.0f64..1.0) {
        let glb = own_glb();
        let n = (cut * glb.len() as f64) as usize;
        prop_assert!(read_gltf_slice(&glb[..n], None).is_err());
    }
}
