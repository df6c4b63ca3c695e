//! `kinema ik-bench` end to end: a small file of another seed/size is scored, `--json` and
//! `--raw` follow the documented shapes, and malformed input is a clean error (no panic).
#![allow(clippy::unwrap_used)]

use std::process::Command;

use serde_json::Value;

fn kinema() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kinema"))
}

/// Runs `kinema` with `args`, which must succeed, and reads its standard output as JSON.
fn bench_json(args: &[&str]) -> Value {
    let out = kinema().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A two-set file defined only here: a 2-link planar arm and a slider, 3 reachable + 1 not.
const SMALL: &str = r#"{
  "format": "ik-cases/1", "seed": 99, "n_reachable_per_set": 3,
  "success": {"position_tolerance": 1e-4, "orientation_tolerance": 1e-3, "max_iterations": 200, "max_time_ms": 10.0, "limit_slack": 1e-9},
  "chains": {
    "two": {"joints": [
      {"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [-3.14, 3.14]},
      {"name": "b", "type": "revolute", "offset": [1, 0, 0], "axis": [0, 0, 1], "limits": [-3.0, 3.0]}],
      "effector_offset": [1, 0, 0]},
    "lift": {"joints": [
      {"name": "z", "type": "prismatic", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [0, 1]},
      {"name": "r", "type": "revolute", "offset": [0, 0, 0.5], "axis": [0, 1, 0], "limits": [-1.5, 1.5]}],
      "effector_offset": [0.5, 0, 0]}
  },
  "sets": [
    {"name": "two", "chain": "two", "goal": "position", "cases": [
      {"id": "two-0", "reachable": true, "target": {"position": [1.2, 0.8, 0]}, "q_star": null, "q0": [0, 0]},
      {"id": "two-1", "reachable": true, "target": {"position": [-0.5, 1.1, 0]}, "q_star": null, "q0": [0, 0]},
      {"id": "two-2", "reachable": true, "target": {"position": [0.3, -0.2, 0]}, "q_star": null, "q0": [0, 0]},
      {"id": "two-3", "reachable": false, "target": {"position": [3, 0, 0]}, "q_star": null, "q0": [0, 0], "min_position_error": 1.0}]},
    {"name": "lift", "chain": "lift", "goal": "pose", "cases": [
      {"id": "lift-0", "reachable": true, "target": {"position": [0.46053049700144255, 0, 0.9947091711543253], "orientation": [0.9800665778412416, 0, -0.19866933079506122, 0]}, "q_star": null, "q0": [0.5, 0]}]}
  ]
}"#;

#[test]
fn scores_a_file_of_another_size_as_json_and_raw() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("small.json");
    std::fs::write(&cases, SMALL).unwrap();
    let raw = dir.path().join("raw.json");
    let v = bench_json(&[
        "ik-bench",
        cases.to_str().unwrap(),
        "--methods",
        "dls,ccd",
        "--json",
        "--raw",
        raw.to_str().unwrap(),
    ]);
    let rows = v["results"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let dls_two = rows
        .iter()
        .find(|r| r["set"] == "two" && r["method"] == "dls")
        .unwrap();
    assert_eq!(dls_two["cases"], 4);
    assert_eq!(dls_two["success_rate"], 1.0);
    assert_eq!(dls_two["unreachable"]["claimed_success"], 0);
    assert_eq!(dls_two["unreachable"]["nan"], 0);
    for key in [
        "least_ratio_median",
        "least_ratio_max",
        "bound_ratio_median",
    ] {
        let ratio = dls_two["unreachable"][key].as_f64().unwrap();
        assert!((ratio - 1.0).abs() < 0.01, "{key}: {ratio}");
    }
    assert_eq!(dls_two["unreachable"]["least_cases"], 1);
    assert_eq!(dls_two["unreachable"]["bound_cases"], 1);
    let dls_lift = rows
        .iter()
        .find(|r| r["set"] == "lift" && r["method"] == "dls")
        .unwrap();
    assert_eq!(dls_lift["success_rate"], 1.0);
    let raw: Value = serde_json::from_str(&std::fs::read_to_string(&raw).unwrap()).unwrap();
    assert_eq!(raw["peer"], "kinema");
    let two = raw["sets"]["two"]["cases"].as_array().unwrap();
    assert_eq!(two.len(), 4);
    assert_eq!(two[0]["q"].as_array().unwrap().len(), 2);
    assert_eq!(two[3]["claimed_success"], false);
    assert!((two[3]["least_position_error"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!(two[0].get("least_position_error").is_none());
    // The table form prints one line per set and method.
    let out = kinema()
        .args(["ik-bench", cases.to_str().unwrap(), "--methods", "dls"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let header = text.lines().find(|l| l.starts_with("set ")).unwrap();
    for col in ["least_med", "least_max", "bound_med", "bound_max"] {
        assert!(header.contains(col), "{header}");
    }
    assert!(
        text.lines()
            .any(|l| l.starts_with("two") && l.contains("dls")),
        "{text}"
    );
}

/// The shipped file's planar3 and arm7 sets cut to their unreachable cases (and one reachable
/// case each, to keep the sets whole), to stay fast.
fn shipped_subset() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/data/ik_cases.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let sets = v["sets"].as_array_mut().unwrap();
    sets.retain(|s| s["name"] == "planar3" || s["name"] == "arm7");
    for set in sets.iter_mut() {
        let cases = set["cases"].as_array_mut().unwrap();
        let first = cases[0].clone();
        cases.retain(|c| c["reachable"] == false);
        cases.insert(0, first);
    }
    v.to_string()
}

#[test]
fn no_solver_beats_the_least_error_on_shipped_unreachable_cases() {
    use kinema::ik::Method;
    use kinema::ik::cases::{CasesFile, run_file};
    let file = CasesFile::parse(&shipped_subset(), "subset").unwrap();
    let results = run_file(&file, &Method::ALL, 1).unwrap();
    let mut checked = 0;
    for r in results.iter().filter(|r| r.skipped.is_none()) {
        for o in r
            .outcomes
            .iter()
            .filter(|o| !o.reachable && o.verdict.position_error.is_finite())
        {
            let least = o.least_err.unwrap();
            let bound = o.min_err.unwrap();
            // The least error sits between the file's lower bound and every solver's answer.
            assert!(
                least >= bound - 1e-9,
                "{}: least {least} < bound {bound}",
                o.id
            );
            let ratio = o.verdict.position_error / least;
            assert!(
                ratio >= 1.0 - 1e-9,
                "{} {}: {} beats the least error {least}",
                r.method.name(),
                o.id,
                o.verdict.position_error
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
    let dls_arm7 = results
        .iter()
        .find(|r| r.set == "arm7" && r.method == Method::Dls)
        .unwrap()
        .stats();
    assert_eq!(dls_arm7.least.cases, 10);
    // On arm7 the limits keep the least error above the straight-reach bound.
    assert!(dls_arm7.bound.median.unwrap() > dls_arm7.least.median.unwrap());
}

#[test]
fn malformed_input_is_a_clean_error() {
    let dir = tempfile::tempdir().unwrap();
    for (text, code) in [
        ("not json", 1),
        (
            r#"{"format": "ik-cases/1", "chains": {}, "sets": [{"name": "s", "chain": "nope", "goal": "position", "cases": []}]}"#,
            1,
        ),
        (
            r#"{"format": "ik-cases/1", "chains": {"c": {"joints": [{"name": "a", "type": "screw", "offset": [0,0,0], "axis": [0,0,1], "limits": [-1, 1]}], "effector_offset": [1,0,0]}}, "sets": []}"#,
            1,
        ),
        (
            r#"{"format": "ik-cases/1", "chains": {"c": {"joints": [{"name": "a", "type": "revolute", "offset": [0,0,0], "axis": [0,0,0], "limits": [-1, 1]}], "effector_offset": [1,0,0]}}, "sets": []}"#,
            1,
        ),
        (
            r#"{"format": "ik-cases/1", "chains": {"c": {"joints": [{"name": "a", "type": "revolute", "offset": [0,0,0], "axis": [0,0,1], "limits": [1, -1]}], "effector_offset": [1,0,0]}}, "sets": []}"#,
            1,
        ),
    ] {
        let p = dir.path().join("bad.json");
        std::fs::write(&p, text).unwrap();
        let out = kinema()
            .args(["ik-bench", p.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(code),
            "{text}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert!(!err.contains("panicked"));
    }
    let out = kinema()
        .args(["ik-bench", "/nonexistent/cases.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = kinema()
        .args(["ik-bench", "x.json", "--methods", "magic"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Held-out chains of another scale (`tests/fixtures/ik_cases_scale.json`, made by a
/// generator of random serial chains: random unit axes, links of 1e-3 to 100 m, slides of
/// up to ±80 m): the tolerances are absolute, so only a solver whose step is the same at any
/// scale meets them all. With the slides' Jacobian columns and steps in metres beside hinge
/// columns of tens of metres per radian, `dls` met 37.5 % of `slides_80m` and 75 % of
/// `links_100m`; in reach lengths every method below meets every case. The least-error
/// search (`least.rs`) descends in reach lengths too.
#[test]
fn chains_of_tiny_and_huge_scale_are_solved_like_metre_ones() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ik_cases_scale.json"
    );
    let v = bench_json(&[
        "ik-bench",
        path,
        "--methods",
        "dls,pinv,wpinv,dls-fixed",
        "--json",
    ]);
    let rows = v["results"].as_array().unwrap();
    assert_eq!(rows.len(), 16);
    for r in rows {
        let at = format!("{} {}", r["set"], r["method"]);
        assert_eq!(r["success_rate"], 1.0, "{at}");
        assert_eq!(r["outside_limits"], 0, "{at}");
        let u = &r["unreachable"];
        assert_eq!(
            (u["nan"].as_u64(), u["claimed_success"].as_u64()),
            (Some(0), Some(0)),
            "{at}"
        );
        // No answer beats the least error by more than rounding: with the slides in
        // metres the search missed the minimum of `links_100m`, which dls beat by 0.7 %.
        let least = u["least_ratio_median"].as_f64().unwrap();
        assert!(least >= 1.0 - 1e-4, "{at}: {least}");
        if r["method"] == "dls" || r["method"] == "pinv" {
            assert!(least <= 1.05, "{at}: {least}");
        }
    }
}

/// Held-out pose goals (`tests/fixtures/ik_cases_pose_scale.json`, from a generator of gimbal
/// and universal joints in several rotation orders, slides, free joints, tight limits, 2 to
/// 200 DOF and mm to km scales): a 7-DOF gimbal arm in millimetres, kilometres and metres.
/// With a radian weighing as a metre the millimetre arm's position rows were a thousandth of
/// its orientation rows and dls met 1 of these 6 reachable cases (5 of 5 missed at km); the
/// unreachable cases ended 9 % (m) to 105 % (mm) above the least position error, the
/// orientation pulling the effector off the closest point. In reach lengths (the goal's reach
/// per radian within reach, 1 % of it beyond) every case is met and every unreachable one
/// ends at the least error.
#[test]
fn pose_goals_are_solved_at_any_scale_and_unreachable_ones_end_closest() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ik_cases_pose_scale.json"
    );
    let v = bench_json(&["ik-bench", path, "--methods", "dls", "--json"]);
    let rows = v["results"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        let at = &r["set"];
        assert_eq!(r["success_rate"], 1.0, "{at}");
        assert_eq!(r["outside_limits"], 0, "{at}");
        let u = &r["unreachable"];
        assert_eq!(u["least_cases"], 3, "{at}");
        assert_eq!(u["claimed_success"], 0, "{at}");
        for key in ["least_ratio_median", "least_ratio_max"] {
            let ratio = u[key].as_f64().unwrap();
            assert!((1.0 - 1e-4..=1.001).contains(&ratio), "{at} {key}: {ratio}");
        }
    }
}
