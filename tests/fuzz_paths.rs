//! The fuzz targets' code ([`kinema::fuzz`]) as property tests, since no nightly
//! toolchain (cargo-fuzz) is at hand: every shipped and UI script, mutated and with hostile
//! tokens spliced in, goes through check, eval, fmt, render and export with its diagnostics
//! rendered; the fixtures, mutated, go through import. A panic or a broken invariant fails.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use kinema::fuzz;
use proptest::prelude::*;

/// Every `.kin` under `scripts/` and `tests/ui/`, sorted.
fn seeds() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["scripts", "tests/ui"] {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "kin"))
            .collect();
        files.sort();
        // A UI script may be deliberately not UTF-8 (`not_utf8.kin`): its text is what the
        // readers would refuse, so it is no seed for the script paths.
        out.extend(files.iter().filter_map(|p| std::fs::read_to_string(p).ok()));
    }
    assert!(out.len() > 40, "{} seeds", out.len());
    out
}

/// Tokens that once crashed or exhausted something (issue #21), and a few more.
const HOSTILE: &[&str] = &[
    "1e9",
    "1e200",
    "5e-324",
    "1e308",
    "-0",
    "0",
    "1000000s",
    "5e-324s",
    "weight 0",
    "fps 1e9",
    "quat(1e200, 0, 0, 0)",
    "NaN",
    "((((",
    "}}}}",
    "\u{ff}",
    "é",
    "\t",
    "\r\n",
];

fn splice(src: &str, edits: &[(f64, u8, u8)]) -> String {
    let mut s = src.to_string();
    for &(at, op, pick) in edits {
        let mut i = ((at * s.len() as f64) as usize).min(s.len());
        while !s.is_char_boundary(i) {
            i -= 1;
        }
        match op % 4 {
            0 => s.insert_str(i, HOSTILE[pick as usize % HOSTILE.len()]),
            1 => {
                let mut j = (i + 1 + pick as usize % 8).min(s.len());
                while !s.is_char_boundary(j) {
                    j -= 1;
                }
                s.replace_range(i..j, "");
            }
            2 => s.insert(i, char::from(b' ' + pick % 95)),
            _ => s.insert_str(i, &" ".repeat(70_000)),
        }
    }
    s
}

#[test]
fn every_seed_runs_every_path() {
    for src in seeds() {
        fuzz::script(&src);
    }
}

/// The small inputs of issue #21 that broke an invariant: NaN in `eval --json` (keys a
/// subnormal time apart), a quaternion that checks and does not evaluate, labels past
/// column 65,535, a goal of weight 0.
#[test]
fn the_issue_inputs_keep_every_invariant() {
    let arm = "skeleton arm {\n  root pelvis at (0, 1, 0) {\n    joint shoulder: free at (0, 0.4, 0) {\n      \
               joint elbow: hinge(x) at (0, -0.3, 0) { effector hand at (0, -0.3, 0) }\n    }\n  }\n}\n\
               pose start on arm {}\n";
    let pad = " ".repeat(70_000);
    for src in [
        format!(
            "{arm}animation a on arm {{\n  fps 30\n  0s: start\n  5e-324s: {{ elbow = -10deg }}\n  \
             1s: start\n  interpolate * catmull-rom\n}}\n"
        ),
        format!("{arm}pose big on arm from start {{\n  shoulder = quat(1e200, 0, 0, 0)\n}}\n"),
        format!("{arm}let far = {pad}nope\n"),
        format!("{arm}pose w on arm from start {{\n  elbow = {pad}-10\n}}\n"),
        format!("{arm}solve p from start {{\n  ik hand -> (0, 5, 5) weight 0\n}}\n"),
    ] {
        fuzz::script(&src);
    }
}

#[test]
fn the_fixtures_run_the_import_path() {
    for name in [
        "cmu_style.bvh",
        "mocap_two_roots.bvh",
        "three_style.gltf",
        "three_style.glb",
    ] {
        let bytes = std::fs::read(Path::new("tests/fixtures").join(name)).unwrap();
        fuzz::model_file(&bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mutated_scripts_run_every_path(
        seed in any::<prop::sample::Index>(),
        edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..6),
    ) {
        let seeds = seeds();
        let src = splice(&seeds[seed.index(seeds.len())], &edits);
        fuzz::script(&src);
    }

    #[test]
    fn mutated_model_files_run_the_import_path(
        which in 0usize..4,
        edits in prop::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..8),
    ) {
        let name = ["cmu_style.bvh", "mocap_two_roots.bvh", "three_style.gltf", "three_style.glb"][which];
        let mut bytes = std::fs::read(Path::new("tests/fixtures").join(name)).unwrap();
        for &(at, op, b) in &edits {
            if bytes.is_empty() {
                break;
            }
            let i = ((at * bytes.len() as f64) as usize).min(bytes.len() - 1);
            match op % 4 {
                0 => bytes[i] = b,
                1 => bytes.insert(i, b),
                2 => { bytes.remove(i); }
                _ => bytes.truncate(i),
            }
        }
        fuzz::model_file(&bytes);
    }
}
