//! Shared by the cleanup and retarget tests: the walk without its pins as a BVH take, the
//! contacts `scripts/walk.kin` declares, and measures computed here from the written files.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use kinema::fk::WorldTransforms;
use kinema::model::Model;

/// Runs the binary: exit code, stdout, stderr.
pub fn kinema(args: &[&str]) -> (i32, String, String) {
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

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// `scripts/walk.kin` with every `pin` line removed, in `dir` beside `humanoid.kin`.
pub fn walk_without_pins(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo("scripts/walk.kin")).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("pin "))
        .collect();
    assert!(
        kept.len() < text.lines().count(),
        "walk.kin has pins to remove"
    );
    std::fs::copy(repo("scripts/humanoid.kin"), dir.join("humanoid.kin")).unwrap();
    let kin = dir.join("walk_nopins.kin");
    std::fs::write(&kin, kept.join("\n")).unwrap();
    kin
}

/// The walk without pins, exported to BVH by `kinema run`.
pub fn walk_bvh(dir: &Path) -> PathBuf {
    let kin = walk_without_pins(dir);
    let bvh = dir.join("walk.bvh");
    let (code, _, err) = kinema(&["run", kin.to_str().unwrap(), "-o", bvh.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    bvh
}

/// Seconds of a `..s` literal.
fn secs(s: &str) -> f64 {
    s.trim().trim_end_matches('s').parse().unwrap()
}

/// The contact ranges `scripts/walk.kin` declares for `effector` (`pin EFF during A..B`).
pub fn declared(effector: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(repo("scripts/walk.kin")).unwrap();
    let mut out = Vec::new();
    for l in text.lines().map(str::trim) {
        let Some(rest) = l.strip_prefix(&format!("pin {effector} during ")) else {
            continue;
        };
        let range = rest.split_whitespace().next().unwrap();
        let (a, b) = range.split_once("..").unwrap();
        out.push((secs(a), secs(b)));
    }
    assert!(!out.is_empty(), "walk.kin declares contacts of {effector}");
    out
}

/// The intervals `kinema cleanup` printed for `effector`: `  NAME: A..B s (N frames), ...`.
pub fn printed_contacts(stdout: &str, effector: &str) -> Vec<(f64, f64)> {
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{effector}: ")) && l.contains(" s ("))
        .unwrap_or_else(|| panic!("no contacts of {effector} in:\n{stdout}"));
    line.split_once(": ")
        .unwrap()
        .1
        .split("), ")
        .map(|iv| {
            let range = iv.split_whitespace().next().unwrap();
            let (a, b) = range.split_once("..").unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect()
}

/// The printed skate `before X m/s, after Y m/s` of `effector`.
pub fn printed_skate(stdout: &str, effector: &str) -> (f64, f64) {
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{effector}: before ")))
        .unwrap_or_else(|| panic!("no skate of {effector} in:\n{stdout}"));
    let num = |key: &str| -> f64 {
        let at = line.find(key).unwrap() + key.len();
        line[at..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (num("before "), num("after "))
}

/// The printed `largest frame-to-frame step ...: before X m, after Y m`.
pub fn printed_steps(stdout: &str) -> (f64, f64) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("largest frame-to-frame step"))
        .unwrap();
    let num = |key: &str| -> f64 {
        let at = line.find(key).unwrap() + key.len();
        line[at..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (num("before "), num("after "))
}

/// Every declared interval has a found one whose ends are within `tol` seconds.
pub fn assert_matched(found: &[(f64, f64)], want: &[(f64, f64)], tol: f64, what: &str) {
    assert_eq!(
        found.len(),
        want.len(),
        "{what}: found {found:?}, declared {want:?}"
    );
    for (w, f) in want.iter().zip(found) {
        assert!(
            (f.0 - w.0).abs() <= tol + 1e-9 && (f.1 - w.1).abs() <= tol + 1e-9,
            "{what}: found {f:?} for declared {w:?} (tolerance {tol} s)"
        );
    }
}

/// A motion file read back: its model (first skeleton, first animation).
pub fn read_motion(path: &Path) -> Model {
    kinema::export::read_file(path, &kinema::export::BvhReadOptions::default())
        .unwrap()
        .to_model()
        .unwrap()
}

/// World positions of the point `name` at each frame of the first animation.
pub fn path_of(model: &Model, name: &str) -> Vec<DVec3> {
    let anim = &model.animations[0];
    let sk = &model.skeletons[anim.skeleton.0];
    let p = sk.find_point(name).unwrap();
    anim.frames
        .iter()
        .map(|pose| WorldTransforms::compute(sk, pose).position(p))
        .collect()
}

/// Horizontal distance travelled by `path` inside `[a, b]` ranges of `times`, per second.
pub fn skate_per_second(times: &[f64], path: &[DVec3], ranges: &[(f64, f64)]) -> f64 {
    let (mut d, mut t) = (0.0, 0.0);
    for &(a, b) in ranges {
        t += b - a;
        for k in 1..path.len() {
            if times[k - 1] >= a - 1e-4 && times[k] <= b + 1e-4 {
                let s = path[k] - path[k - 1];
                d += (s.x * s.x + s.z * s.z).sqrt();
            }
        }
    }
    d / t
}
