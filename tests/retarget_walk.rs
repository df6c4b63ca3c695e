//! `kinema retarget`: the walk (exported to BVH) moved onto a humanoid with 20 % longer legs
//! and an A-pose rest (`tests/fixtures/retarget/tall_apose.kin`), and back onto the humanoid.
//! Measured here on the written files: the contacts found on each motion match the source's
//! within 2 frames, the target's feet skate at most 1e-3 m per second of contact, the arms
//! point where the source's do (the A-pose rest is aligned), and the hands' and head's paths
//! stay within 5 % of the source's (on the target: with the root's scaled displacement).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "cleanup_support/mod.rs"]
mod support;

use glam::DVec3;
use kinema::anim::{ContactParams, Extrapolation, find_contacts, find_feet};
use kinema::model::Model;
use support::*;

const FRAME: f64 = 1.0 / 60.0;

/// Contact ranges of each foot (left, right), found on a written motion.
fn contacts_of(model: &Model) -> Vec<Vec<(f64, f64)>> {
    let anim = &model.animations[0];
    let sk = &model.skeletons[0];
    let feet = find_feet(sk).unwrap();
    find_contacts(
        sk,
        &anim.times,
        &anim.frames,
        &feet,
        &ContactParams::default(),
        Extrapolation::Clamp,
    )
    .into_iter()
    .map(|c| c.intervals.iter().map(|i| (i.start, i.end)).collect())
    .collect()
}

fn length(path: &[DVec3]) -> f64 {
    path.windows(2).map(|w| w[0].distance(w[1])).sum()
}

fn worst(a: &[DVec3], b: &[DVec3]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| x.distance(*y))
        .fold(0.0, f64::max)
}

#[test]
fn the_walk_goes_onto_a_tall_a_pose_rig_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("walk.bvh");
    let (code, _, err) = kinema(&[
        "run",
        repo("scripts/walk.kin").to_str().unwrap(),
        "-o",
        src.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let rig = repo("tests/fixtures/retarget/tall_apose.kin");
    let tall = dir.path().join("tall.bvh");
    let (code, out, err) = kinema(&[
        "retarget",
        src.to_str().unwrap(),
        "--onto",
        rig.to_str().unwrap(),
        "-o",
        tall.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}\n{out}");
    assert!(out.contains("matched 22 of 22 joints of `tall`"), "{out}");
    let back = dir.path().join("back.bvh");
    let human = repo("scripts/humanoid.kin");
    let (code, out2, err) = kinema(&[
        "retarget",
        tall.to_str().unwrap(),
        "--onto",
        human.to_str().unwrap(),
        "-o",
        back.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}\n{out2}");

    let (m_src, m_tall, m_back) = (read_motion(&src), read_motion(&tall), read_motion(&back));
    let source_contacts = contacts_of(&m_src);
    for (what, m) in [("tall", &m_tall), ("back", &m_back)] {
        let found = contacts_of(m);
        for (side, (f, s)) in found.iter().zip(&source_contacts).enumerate() {
            assert_matched(f, s, 2.0 * FRAME, &format!("{what}, foot {side}"));
        }
    }
    // Skate of the target's feet over the source's contacts, measured on the file.
    let times = &m_tall.animations[0].times;
    for (foot, ranges) in ["l_ankle_end", "r_ankle_end"].iter().zip(&source_contacts) {
        let s = skate_per_second(times, &path_of(&m_tall, foot), ranges);
        eprintln!("{foot}: target skate {s:.3e} m/s");
        assert!(s <= 1e-3, "{foot} skates {s} m/s on the target");
    }
    // The A-pose rest is aligned: at every frame the upper arms point where the source's do.
    for side in ["l", "r"] {
        let dir_of = |m: &Model| -> Vec<DVec3> {
            let sh = path_of(m, &format!("{side}_shoulder"));
            let el = path_of(m, &format!("{side}_elbow"));
            sh.iter()
                .zip(&el)
                .map(|(a, b)| (*b - *a).normalize())
                .collect()
        };
        for (a, b) in dir_of(&m_src).iter().zip(dir_of(&m_tall)) {
            assert!(
                a.angle_between(b) < 2f64.to_radians(),
                "{side} upper arm {a} vs {b}"
            );
        }
    }
    // Hands and head: on the target, the source's path moved with the root's scaled motion;
    // back on the humanoid, the source's path itself.
    let scale: f64 = out
        .split("scaled by ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    assert!((1.1..1.25).contains(&scale), "{scale}");
    let hips_s = path_of(&m_src, "hips");
    let hips_t = path_of(&m_tall, "hips");
    for point in ["l_wrist_end", "r_wrist_end", "head_end"] {
        let p_src = path_of(&m_src, point);
        let expected: Vec<DVec3> = p_src
            .iter()
            .zip(&hips_s)
            .zip(&hips_t)
            .map(|((p, hs), ht)| *ht + (*p - *hs))
            .collect();
        let tol = 0.05 * length(&p_src);
        let on_tall = worst(&path_of(&m_tall, point), &expected);
        let on_back = worst(&path_of(&m_back, point), &p_src);
        eprintln!("{point}: {on_tall:.4} m on the target, {on_back:.4} m back, 5 % = {tol:.4} m");
        assert!(
            on_tall <= tol,
            "{point} on the target: {on_tall} m off (5 % is {tol} m)"
        );
        assert!(
            on_back <= tol,
            "{point} back on the humanoid: {on_back} m off (5 % is {tol} m)"
        );
    }
}

#[test]
fn a_map_file_drives_joints_and_bad_maps_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("walk.bvh");
    let (code, _, err) = kinema(&[
        "run",
        repo("scripts/walk.kin").to_str().unwrap(),
        "-o",
        src.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let rig = repo("tests/fixtures/retarget/tall_apose.kin");
    let out = dir.path().join("o.bvh");
    let map = dir.path().join("map.toml");
    std::fs::write(&map, "[joints]\nl_elbow = \"l_elbw\"\n").unwrap();
    let args = |m: &str| -> Vec<String> {
        [
            "retarget",
            src.to_str().unwrap(),
            "--onto",
            rig.to_str().unwrap(),
            "--map",
            m,
            "-o",
            out.to_str().unwrap(),
        ]
        .iter()
        .map(|s| (*s).to_owned())
        .collect()
    };
    let a = args(map.to_str().unwrap());
    let (code, _, err) = kinema(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("line 2") && err.contains("did you mean `l_elbow`"),
        "{err}"
    );
    assert!(!out.exists());
    // A source whose knees have names no convention knows: unmatched without a map, and
    // with one the result is the one of the well-named source.
    let text = std::fs::read_to_string(&src).unwrap();
    let odd = dir.path().join("odd.bvh");
    std::fs::write(
        &odd,
        text.replace("JOINT l_knee", "JOINT gelenk_a")
            .replace("JOINT r_knee", "JOINT gelenk_b"),
    )
    .unwrap();
    let plain = dir.path().join("plain.bvh");
    let run = |input: &std::path::Path, map: Option<&str>, output: &std::path::Path| {
        let mut a = vec![
            "retarget",
            input.to_str().unwrap(),
            "--onto",
            rig.to_str().unwrap(),
            "-o",
            output.to_str().unwrap(),
        ];
        if let Some(m) = map {
            a.extend(["--map", m]);
        }
        let (code, stdout, err) = kinema(&a);
        assert_eq!(code, 0, "{err}\n{stdout}");
        stdout
    };
    assert!(run(&odd, None, &plain).contains("matched 20 of 22"));
    std::fs::write(
        &map,
        "# the knees\n[joints]\nl_knee = \"gelenk_a\"\n\"r_knee\" = \"gelenk_b\" # right\n",
    )
    .unwrap();
    let mapped = dir.path().join("mapped.bvh");
    assert!(run(&odd, Some(map.to_str().unwrap()), &mapped).contains("matched 22 of 22"));
    let named = dir.path().join("named.bvh");
    run(&src, None, &named);
    let (a, b) = (read_motion(&mapped), read_motion(&named));
    for p in ["l_ankle_end", "r_ankle_end", "l_wrist_end", "head_end"] {
        let d = worst(&path_of(&a, p), &path_of(&b, p));
        assert!(d < 1e-6, "{p}: {d}");
    }
    let unmapped = read_motion(&plain);
    assert!(
        worst(
            &path_of(&unmapped, "l_ankle_end"),
            &path_of(&b, "l_ankle_end")
        ) > 0.01
    );
}
