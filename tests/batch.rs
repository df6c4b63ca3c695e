//! `kinema batch` end to end: 50 clips made from the shipped scripts and generators (one
//! broken) with `-j 2`; the rerun that skips; shards that cover the list once; a run killed
//! mid-way that leaves no partial output and resumes.

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "batch_support/mod.rs"]
mod batch_support;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use batch_support::{BROKEN, KIN_CLIPS, RHAI_CLIPS, Workspace, clip_name, parses, workspace};

const CLIPS: usize = KIN_CLIPS + RHAI_CLIPS;

fn models(ws: &Workspace) -> Vec<PathBuf> {
    ws.outputs()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "glb" || e == "gltf"))
        .collect()
}

fn report(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn fifty_clips_one_broken_then_a_rerun_skips_the_rest() {
    let ws = workspace(30);
    let rep = ws.path().join("report.json");
    let out = ws.batch(&["-j", "2", "--report", rep.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let written = models(&ws);
    assert_eq!(written.len(), CLIPS - 1, "{written:?}\n{stderr}");
    for p in &written {
        parses(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    // The failure: its line, its diagnostic with the span, its exit status.
    let broken = clip_name(BROKEN);
    assert!(
        stderr.contains(&format!(
            "FAILED  clips/{broken} -> out/c13_walk.glb (exit status 1)"
        )),
        "{stderr}"
    );
    assert!(stderr.contains("unknown joint `l_kne`"), "{stderr}");
    assert!(stderr.contains(&format!("clips/{broken}:")), "{stderr}");
    assert_eq!(
        stderr.matches("\nok      ").count() + usize::from(stderr.starts_with("ok ")),
        CLIPS - 1,
        "{stderr}"
    );
    assert!(
        stderr.contains("49 written, 1 failed, 0 skipped"),
        "{stderr}"
    );
    let r = report(&rep);
    let jobs = r["jobs"].as_array().unwrap();
    assert_eq!(jobs.len(), CLIPS);
    let failed: Vec<_> = jobs.iter().filter(|j| j["status"] == "failed").collect();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["exit_status"], 1);
    assert_eq!(failed[0]["input"], format!("clips/{broken}"));
    assert!(
        failed[0]["diagnostics"]
            .as_str()
            .unwrap()
            .contains("kinema::unknown_joint")
    );
    // Frames and pins' drift: the walks' pins hold.
    let walk = jobs
        .iter()
        .find(|j| j["input"] == "clips/c00_walk.kin")
        .unwrap();
    // 31 frames of the 30 fps grid and the 4 keys off it (0.05, 0.25, 0.55, 0.75 s), each
    // at its exact time.
    assert_eq!(walk["frames"], 35);
    let pins = walk["pins"].as_array().unwrap();
    assert_eq!(pins.len(), 6);
    for p in pins {
        assert!(p["drift_max_m"].as_f64().unwrap() < 1e-3, "{p}");
        assert!(p["frames"].as_u64().unwrap() > 0);
    }
    assert_eq!(r["summary"]["ok"], 49);

    // The rerun skips all 49 and touches nothing; the broken clip fails again.
    let before: Vec<_> = written
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
        .collect();
    let again = ws.batch(&["-j", "2"]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(1), "{stderr}");
    assert_eq!(
        stderr.matches("skipped clips/").count(),
        CLIPS - 1,
        "{stderr}"
    );
    assert!(
        stderr.contains("0 written, 1 failed, 49 skipped"),
        "{stderr}"
    );
    let after: Vec<_> = written
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
        .collect();
    assert_eq!(before, after);

    // A newer jobs file, or --force, redoes them.
    let forced = ws.batch(&["-j", "2", "--force"]);
    let stderr = String::from_utf8_lossy(&forced.stderr);
    assert!(
        stderr.contains("49 written, 1 failed, 0 skipped"),
        "{stderr}"
    );
}

#[test]
fn shards_cover_every_job_exactly_once_and_merge() {
    let ws = workspace(10);
    let mut ids = Vec::new();
    let mut reports = Vec::new();
    for i in 0..3 {
        let rep = ws.path().join(format!("r{i}.json"));
        let out = ws.batch(&[
            "-j",
            "2",
            "--shard",
            &format!("{i}/3"),
            "--report",
            rep.to_str().unwrap(),
        ]);
        assert!(
            out.status.code().is_some_and(|c| c <= 1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r = report(&rep);
        assert_eq!(r["jobs_total"], CLIPS);
        let jobs = r["jobs"].as_array().unwrap();
        // Round-robin slices: 17, 17, 16 jobs.
        assert_eq!(jobs.len(), (CLIPS + 2 - i) / 3);
        ids.extend(jobs.iter().map(|j| j["id"].as_u64().unwrap()));
        reports.push(rep);
    }
    let set: BTreeSet<u64> = ids.iter().copied().collect();
    assert_eq!(ids.len(), CLIPS, "{ids:?}");
    assert_eq!(set, (0..CLIPS as u64).collect());
    assert_eq!(models(&ws).len(), CLIPS - 1);

    let merged = ws.path().join("all.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("batch")
        .arg("--merge")
        .args(&reports)
        .arg("--report")
        .arg(&merged)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "one job failed: {stderr}");
    let m = report(&merged);
    assert_eq!(m["jobs"].as_array().unwrap().len(), CLIPS);
    assert_eq!(m["summary"]["ok"], 49);
    assert_eq!(m["summary"]["failed"], 1);
    assert_eq!(m["missing_shards"].as_array().unwrap().len(), 0);
    let order: Vec<u64> = m["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_u64().unwrap())
        .collect();
    assert_eq!(order, (0..CLIPS as u64).collect::<Vec<_>>());

    // Two reports of one shard, or a missing shard, are said.
    let twice = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["batch", "--merge"])
        .args([&reports[0], &reports[0]])
        .output()
        .unwrap();
    assert_eq!(twice.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&twice.stderr).contains("shard 0/3 again"));
    let partial = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["batch", "--merge"])
        .args(&reports[..2])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&partial.stderr).contains("shards [2] have no report"));
}

#[test]
fn a_killed_run_leaves_no_partial_output_and_resumes() {
    // Fewer, longer jobs: the walks sampled at 400 fps.
    let ws = workspace(400);
    let jobs = std::fs::read_to_string(ws.jobs()).unwrap();
    let walks_only = jobs
        .split("\n[[job]]\ninputs = [\"clips/c*_tentacle")
        .next()
        .unwrap()
        .replace("c[0-2][0-9]_*.kin", "c[0-2][0-9]_walk.kin");
    std::fs::write(ws.jobs(), walks_only).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("batch")
        .arg(ws.jobs())
        .args(["-j", "2"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while models(&ws).is_empty() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    // SIGKILL: no handler runs, whatever was being written stays as it was.
    child.kill().unwrap();
    child.wait().unwrap();
    let first = models(&ws);
    let walks: Vec<usize> = (0..KIN_CLIPS)
        .filter(|i| clip_name(*i).ends_with("_walk.kin"))
        .collect();
    assert!(
        !first.is_empty() && first.len() < walks.len(),
        "killed after {} of {} outputs",
        first.len(),
        walks.len()
    );
    for p in &first {
        parses(p).unwrap_or_else(|e| panic!("partial output {}: {e}", p.display()));
    }
    // Anything else left in out/ is a hidden temporary, never at an output's name.
    for e in std::fs::read_dir(ws.out()).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        assert!(
            name.ends_with(".glb") || (name.starts_with('.') && name.ends_with(".kinema-tmp")),
            "{name}"
        );
    }
    let rerun = ws.batch(&["-j", "2"]);
    let stderr = String::from_utf8_lossy(&rerun.stderr);
    assert_eq!(
        rerun.status.code(),
        Some(1),
        "the broken walk fails: {stderr}"
    );
    assert_eq!(
        stderr.matches("skipped clips/").count(),
        first.len(),
        "{stderr}"
    );
    let all = models(&ws);
    assert_eq!(all.len(), walks.len() - 1, "{stderr}");
    for p in &all {
        parses(p).unwrap();
    }
}
