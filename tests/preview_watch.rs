//! `kinema run FILE -o OUT --watch`: a change rewrites OUT, a broken change keeps it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn next_line(lines: &Receiver<String>) -> String {
    lines
        .recv_timeout(Duration::from_secs(30))
        .expect("a line from `run --watch` within 30 s")
}

#[test]
fn a_change_rewrites_out_and_a_broken_change_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    for f in ["walk.kin", "humanoid.kin"] {
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scripts")
                .join(f),
            dir.path().join(f),
        )
        .unwrap();
    }
    let script = dir.path().join("walk.kin");
    let out = dir.path().join("walk.glb");
    let mut child = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args([
            "run",
            script.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--watch",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let stderr = child.stderr.take().unwrap();
    let _child = Killed(child);
    let (tx, lines) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let (etx, errors) = channel();
    std::thread::spawn(move || {
        let text: String = BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
            .map(|l| l + "\n")
            .collect();
        let _ = etx.send(text);
    });

    let first = next_line(&lines);
    assert!(first.contains("wrote") && first.contains(" ms"), "{first}");
    let v1 = std::fs::read(&out).unwrap();

    // A key changes: OUT is rewritten with the new model.
    let text = std::fs::read_to_string(&script).unwrap();
    let edited = text.replacen(
        "hips.position = (0, 0.94, 0)",
        "hips.position = (0, 1.04, 0)",
        1,
    );
    assert_ne!(edited, text);
    std::fs::write(&script, &edited).unwrap();
    let second = next_line(&lines);
    assert!(second.contains("wrote"), "{second}");
    let v2 = std::fs::read(&out).unwrap();
    assert_ne!(v1, v2);
    let (model, _) = kinema::lang::load_file(&script).unwrap();
    assert_eq!(
        v2,
        kinema::export::glb_bytes(&model, &Default::default()).unwrap()
    );

    // A broken change: OUT stays as it was, the line says so.
    std::fs::write(
        &script,
        edited.replacen("l_knee = 22.02deg", "l_kneee = 22.02deg", 1),
    )
    .unwrap();
    let third = next_line(&lines);
    assert!(third.contains("kept"), "{third}");
    assert_eq!(std::fs::read(&out).unwrap(), v2);
    // No temporary is left beside OUT.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("kinema-tmp")), "{names:?}");
    drop(_child);
    let stderr = errors.recv_timeout(Duration::from_secs(10)).unwrap();
    assert!(stderr.contains("kinema::"), "{stderr}");
}
