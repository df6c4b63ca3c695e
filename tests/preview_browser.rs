//! The preview in a real browser: runs `tests/preview/preview.test.mjs` (node, Debian's
//! chromium at /usr/bin/chromium, playwright-core from `.ci/node_modules`), which starts
//! `kinema preview` on a copy of `scripts/walk.kin` and checks the page against
//! `kinema eval --json`, the reload on save, the error overlay, a screenshot
//! (`target/preview/preview.png`) and the `Host` check. `.ci/run` installs the tools and
//! runs it with `--ignored`; without them it fails and says what is missing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

#[test]
#[ignore = "needs node, /usr/bin/chromium and .ci/node_modules/playwright-core (installed by .ci/run, which runs this with --ignored)"]
fn preview_in_chromium() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let missing: Vec<&str> = [
        (
            "node",
            Command::new("node").arg("--version").output().is_ok(),
        ),
        ("/usr/bin/chromium", Path::new("/usr/bin/chromium").exists()),
        (
            "playwright-core (npm ci --prefix .ci)",
            root.join(".ci/node_modules/playwright-core").is_dir(),
        ),
    ]
    .into_iter()
    .filter(|(_, ok)| !ok)
    .map(|(name, _)| name)
    .collect();
    assert!(missing.is_empty(), "missing: {missing:?}");
    let work = tempfile::tempdir().unwrap();
    std::fs::create_dir(work.path().join("probe")).unwrap();
    for f in ["walk.kin", "humanoid.kin"] {
        std::fs::copy(root.join("scripts").join(f), work.path().join(f)).unwrap();
        std::fs::copy(
            root.join("scripts").join(f),
            work.path().join("probe").join(f),
        )
        .unwrap();
    }
    let shot = root.join("target/preview/preview.png");
    let out = Command::new("node")
        .arg(root.join("tests/preview/preview.test.mjs"))
        .env("KINEMA_BIN", env!("CARGO_BIN_EXE_kinema"))
        .env("WORK", work.path())
        .env("SHOT", &shot)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the browser test failed:\n{stdout}");
    assert!(stdout.contains(" passed, 0 failed"));
}
