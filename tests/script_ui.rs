//! Snapshot tests: each broken script in `tests/script_ui/` has its rendered diagnostic
//! (no colour, 80 columns) stored beside it as `.stderr`. A changed message, code or span
//! fails; `KINEMA_BLESS=1 cargo test --test script_ui` rewrites the snapshots. The runs use
//! a small operation budget and a long time limit, so the limit an endless loop hits (and
//! its message) does not depend on the machine's speed.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use std::time::Duration;

use kinema::script::{Limits, Runner};

#[test]
fn rendered_diagnostics_match_their_snapshots() {
    let bless = std::env::var_os("KINEMA_BLESS").is_some();
    let dir = Path::new("tests/script_ui");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("rhai"))
        .collect();
    files.sort();
    assert!(files.len() >= 15, "only {} broken scripts", files.len());
    let runner = Runner {
        limits: Limits {
            max_operations: 2_000_000,
            time_limit: Duration::from_secs(60),
            max_array_size: 10_000,
            ..Limits::default()
        },
        echo: None,
    };
    let mut failures = Vec::new();
    for path in files {
        let err = match runner.run_file(&path, &vec![]) {
            Ok(_) => {
                failures.push(format!("{} ran without an error", path.display()));
                continue;
            }
            Err(e) => e,
        };
        let rendered = err.render_plain(80);
        let snap = path.with_extension("stderr");
        if bless {
            std::fs::write(&snap, &rendered).unwrap();
            continue;
        }
        match std::fs::read_to_string(&snap) {
            Ok(expected) if expected == rendered => {}
            Ok(expected) => failures.push(format!(
                "{} changed:\n--- expected\n{expected}\n--- got\n{rendered}",
                path.display()
            )),
            Err(_) => failures.push(format!(
                "{} has no snapshot; got:\n{rendered}",
                path.display()
            )),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
