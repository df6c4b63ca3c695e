//! `kinema ik-bench` end to end: the solvers are asked for what the file's criterion judges
//! (a fraction of its tolerances, not the library's 1e-5 m), and `--param` reaches them
//! through the one parameter table, refusing what it cannot apply with exit code 2.
#![allow(clippy::unwrap_used)]

use std::process::{Command, Output};

use serde_json::Value;

fn kinema() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kinema"))
}

/// Runs `ik-bench` on `file` with `args` and `--json`; it must succeed.
fn bench(file: &std::path::Path, args: &[&str]) -> Value {
    let out = kinema()
        .arg("ik-bench")
        .arg(file)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The row of `set` and `method` (its table name: `priority` for multi-goal sets).
fn row<'a>(v: &'a Value, set: &str, method: &str) -> &'a Value {
    v["results"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["set"] == set && r["method"] == method)
        .unwrap_or_else(|| panic!("no row {set} {method}"))
}

/// The first `n` reachable cases of `sets` of the shipped file `name`, under the criterion
/// `position` m / `orientation` rad, written into `dir`.
fn subset(
    dir: &tempfile::TempDir,
    name: &str,
    sets: &[&str],
    n: usize,
    position: f64,
    orientation: f64,
) -> std::path::PathBuf {
    let path = format!("{}/benches/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["sets"]
        .as_array_mut()
        .unwrap()
        .retain(|s| sets.iter().any(|n| s["name"] == *n));
    for set in v["sets"].as_array_mut().unwrap() {
        let cases = set["cases"].as_array_mut().unwrap();
        cases.retain(|c| c["reachable"] == true);
        cases.truncate(n);
    }
    v["success"]["position_tolerance"] = position.into();
    v["success"]["orientation_tolerance"] = orientation.into();
    let out = dir.path().join(format!("{position:e}-{name}"));
    std::fs::write(&out, v.to_string()).unwrap();
    out
}

/// A criterion stricter than the library's default tolerance (1e-5 m, 1e-4 rad) is met.
/// While every solver was asked for that default, at 1e-7 m / 1e-5 rad `dls` met 70 % and
/// `pinv` 60 % of the `arm7` cases here and `dls` 50 % of the `arm7_pose` ones (on the whole
/// sets: `dls` 46.5 % of `arm7`, 41 % of `arm7_pose`, 44 % of `shoulder_cone`, the
/// task-priority solver 53 % of `humanoid_4goals`).
#[test]
fn a_strict_criterion_is_met_by_asking_for_it() {
    let dir = tempfile::tempdir().unwrap();
    let cases = subset(
        &dir,
        "ik_cases.json",
        &["arm7", "arm7_pose"],
        20,
        1e-7,
        1e-5,
    );
    let v = bench(&cases, &["--methods", "dls,pinv"]);
    // `pinv` misses 1 of these 20 pose cases at any tolerance (it meets 98 % of the set).
    for (set, m) in [("arm7", "dls"), ("arm7", "pinv"), ("arm7_pose", "dls")] {
        let r = row(&v, set, m);
        assert_eq!(r["success_rate"], 1.0, "{set} {m}");
        let t = &r["tolerances"];
        assert!(t["position"].as_f64().unwrap() < 1e-7, "{t}");
        assert!(t["orientation"].as_f64().unwrap() < 1e-5, "{t}");
    }
    let body = subset(
        &dir,
        "ik_whole_body.json",
        &["shoulder_cone", "humanoid_4goals"],
        8,
        1e-7,
        1e-5,
    );
    let v = bench(&body, &["--methods", "dls"]);
    assert_eq!(row(&v, "shoulder_cone", "dls")["success_rate"], 1.0);
    let priority = row(&v, "humanoid_4goals", "priority");
    assert_eq!(priority["success_rate"], 1.0);
    assert!(priority["tolerances"]["position"].as_f64().unwrap() < 1e-7);
}

/// A loose criterion stops the solves early: fewer iterations than a strict one, for the
/// quickly converging `dls` and the slow `ccd` alike (with the library's tolerance both
/// files took the same iterations).
#[test]
fn a_loose_criterion_stops_the_solvers_earlier() {
    let dir = tempfile::tempdir().unwrap();
    let strict = subset(&dir, "ik_cases.json", &["arm7", "leg6"], 20, 1e-7, 1e-5);
    let loose = subset(&dir, "ik_cases.json", &["arm7", "leg6"], 20, 1e-2, 1e-2);
    let (s, l) = (
        bench(&strict, &["--methods", "dls,ccd"]),
        bench(&loose, &["--methods", "dls,ccd"]),
    );
    for set in ["arm7", "leg6"] {
        for m in ["dls", "ccd"] {
            let iters = |v: &Value| row(v, set, m)["mean_iters"].as_f64().unwrap();
            assert!(
                iters(&l) < iters(&s),
                "{set} {m}: loose {} strict {}",
                iters(&l),
                iters(&s)
            );
        }
        assert_eq!(row(&l, set, "dls")["success_rate"], 1.0);
    }
}

/// A valid `--param` reaches the solver: it changes the iterations, and the results file
/// records the settings used.
#[test]
fn a_param_changes_the_solve_and_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let cases = subset(&dir, "ik_cases.json", &["arm7"], 20, 1e-4, 1e-3);
    let iters = |v: &Value, m: &str| row(v, "arm7", m)["mean_iters"].as_f64().unwrap();
    let plain = bench(&cases, &["--methods", "dls,ccd"]);
    assert_eq!(row(&plain, "arm7", "dls")["params"], "dls");
    let raw = dir.path().join("raw.json");
    let tuned = bench(
        &cases,
        &[
            "--methods",
            "dls,ccd",
            "--param",
            "dls.max_step=0.05",
            "--param",
            "ccd.damping=0.3",
            "--raw",
            raw.to_str().unwrap(),
        ],
    );
    assert!(iters(&tuned, "dls") > iters(&plain, "dls"));
    assert!(iters(&tuned, "ccd") > iters(&plain, "ccd"));
    assert_eq!(row(&tuned, "arm7", "dls")["params"], "dls(max_step: 0.05)");
    assert_eq!(row(&tuned, "arm7", "ccd")["params"], "ccd(damping: 0.3)");
    let raw: Value = serde_json::from_str(&std::fs::read_to_string(&raw).unwrap()).unwrap();
    let config = &raw["config"];
    assert_eq!(config["params"], "dls(max_step: 0.05)");
    let settings = config["settings"].as_str().unwrap();
    assert!(settings.contains("max_step: 0.05"), "{settings}");
    let t = config["tolerances"]["position"].as_f64().unwrap();
    assert!(t < 1e-4 && t > 1e-5, "{t}");
    // Items comma-separated, unscoped for every method run; `tolerance` replaces the
    // criterion's (and `bias` at its default changes nothing else).
    let both = bench(
        &cases,
        &[
            "--methods",
            "dls,ccd",
            "--param",
            "tolerance=1e-3,dls.bias=1e-6",
        ],
    );
    for m in ["dls", "ccd"] {
        let r = row(&both, "arm7", m);
        assert_eq!(r["tolerances"]["position"], 1e-3);
        assert!(iters(&both, m) < iters(&plain, m), "{m}");
    }
    assert_eq!(
        row(&both, "arm7", "dls")["params"],
        "dls(tolerance: 0.001, bias: 0.000001)"
    );
}

fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let cases = subset(&dir, "ik_cases.json", &["planar3"], 2, 1e-4, 1e-3);
    let out: Output = kinema()
        .arg("ik-bench")
        .arg(&cases)
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error: --param "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// What `--param` cannot apply is refused with exit code 2 and a message naming the
/// parameter, its method and what is accepted (the parameter table's own words).
#[test]
fn a_bad_param_is_a_usage_error_naming_it() {
    let e = refused(&["--methods", "dls", "--param", "dls.nope=1"]);
    assert!(e.contains("`dls` has no parameter `nope`; it takes: max_iters, tolerance"));
    let e = refused(&["--methods", "dls", "--param", "dls.max_step=20"]);
    assert!(
        e.contains("`max_step` must be a number (rad or reach lengths) > 0 and <= 10, found 20")
    );
    assert!(e.contains("for `dls`"), "{e}");
    let e = refused(&["--methods", "dls", "--param", "damping=0.1,bias=0.1"]);
    assert!(
        e.contains("`bias` and `damping` of `dls` cannot be given together"),
        "{e}"
    );
    let e = refused(&["--methods", "jt", "--param", "max_step=fast"]);
    assert!(
        e.contains("`max_step` of `jt` (`transpose`) takes a number"),
        "{e}"
    );
    // Unscoped, it must apply to every method run (all eight by default).
    let e = refused(&["--param", "max_step=0.1"]);
    assert!(e.contains("`ccd` has no parameter `max_step`"), "{e}");
    assert!(e.contains("`dls.max_step=0.1`"), "{e}");
    let e = refused(&["--methods", "dls", "--param", "ccd.damping=0.5"]);
    assert!(
        e.contains("`ccd` is not among the methods run (dls)"),
        "{e}"
    );
    let e = refused(&["--methods", "dls", "--param", "max_iters=10"]);
    assert!(
        e.contains("`max_iters` of `dls` is the cases file's"),
        "{e}"
    );
    let e = refused(&["--methods", "dls", "--param", "dls.tolerance=0"]);
    assert!(
        e.contains("`tolerance` must be a number (m) > 0 and <= 1, found 0"),
        "{e}"
    );
}

/// The help says what the goals are solved to, with the fraction the code uses.
#[test]
fn the_help_states_the_fraction() {
    let out = kinema().args(["ik-bench", "--help"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let fraction = kinema::ik::cases::CRITERION_FRACTION;
    assert!(
        text.contains(&format!(
            "solved to {fraction} of the file's success tolerances"
        )),
        "{text}"
    );
    assert!(text.contains("--param <[METHOD.]NAME=VALUE>"), "{text}");
}

/// The table says what the solvers were asked for: the goals' tolerances (per method when
/// they differ), the parameters given, and the rows they did not reach.
#[test]
fn the_table_says_what_was_asked() {
    let dir = tempfile::tempdir().unwrap();
    let cases = subset(&dir, "ik_cases.json", &["planar3"], 3, 1e-4, 1e-3);
    let table = |args: &[&str]| {
        let out = kinema()
            .arg("ik-bench")
            .arg(&cases)
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let f = kinema::ik::cases::CRITERION_FRACTION;
    let plain = table(&["--methods", "dls,ccd"]);
    assert!(
        plain.contains(&format!(
            "solved to: position <= {}e-5, orientation <= {}e-4 rad ({f} x the criterion)",
            f * 10.0,
            f * 10.0
        )),
        "{plain}"
    );
    assert!(!plain.contains("params:"), "{plain}");
    let tuned = table(&["--methods", "dls,ccd", "--param", "dls.tolerance=1e-3"]);
    assert!(
        tuned.contains("solved to (dls): position <= 1e-3"),
        "{tuned}"
    );
    assert!(tuned.contains("solved to (ccd): position <= "), "{tuned}");
    assert!(tuned.contains("params: dls(tolerance: 0.001)"), "{tuned}");
    // The task-priority rows of multi-goal sets take no parameter, and say so.
    let body = subset(
        &dir,
        "ik_whole_body.json",
        &["humanoid_4goals"],
        2,
        1e-4,
        1e-3,
    );
    let out = kinema()
        .arg("ik-bench")
        .arg(&body)
        .args(["--methods", "dls", "--param", "dls.max_step=0.5"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("priority of humanoid_4goals: --param does not apply"),
        "{text}"
    );
}
