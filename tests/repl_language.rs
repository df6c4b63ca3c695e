//! The REPL speaks the language (issue 15): keys that survive `:save`, `:ik` read by the
//! language's parser and checker, `:export` through the export layer, and the conventions
//! users bring from other REPLs (`:q` leaves, a bare `joint = value` sets).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod repl_common;

use kinema::repl::ReplState;
use repl_common::{err, ok};

fn arm() -> ReplState {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/arm.kin");
    repl
}

fn elbow_of(model: &kinema::model::Model, pose: &kinema::pose::Pose) -> f64 {
    let s = &model.skeletons[0];
    pose.coords(s, s.find("elbow").unwrap())[0]
}

/// The sequence: a key at the rest pose between two bent ones. The saved script
/// re-evaluates to the session's animation frame for frame, and the elbow is straight at
/// 0.5 s (it was near -75deg when rest keys were saved as `{}`).
#[test]
fn keys_at_rest_survive_save_frame_for_frame() {
    let dir = tempfile::tempdir().unwrap();
    let mut repl = arm();
    for line in [
        ":set elbow = -90deg",
        ":key 0s",
        ":set elbow = 0deg",
        ":key 0.5s",
        ":set elbow = -60deg",
        ":key 1s",
    ] {
        ok(&mut repl, line);
    }
    let path = dir.path().join("x.kin");
    ok(&mut repl, &format!(":save {}", path.display()));
    let (saved, _) = kinema::lang::load_file(&path).unwrap();
    let session = repl.model().find_animation("take").unwrap();
    let again = saved.find_animation("take").unwrap();
    assert_eq!(session.times, again.times);
    assert_eq!(session.frames.len(), again.frames.len());
    for (k, (a, b)) in session.frames.iter().zip(&again.frames).enumerate() {
        for (x, y) in a.coords_all().iter().zip(b.coords_all()) {
            assert!((x - y).abs() <= 1e-12, "frame {k}: {x} vs {y}");
        }
        for (x, y) in a.rotations_all().iter().zip(b.rotations_all()) {
            assert!(x.dot(*y).abs() >= 1.0 - 1e-12, "frame {k}: {x} vs {y}");
        }
    }
    let half = again
        .times
        .iter()
        .position(|t| (t - 0.5).abs() < 1e-9)
        .unwrap();
    assert!(elbow_of(&saved, &again.frames[half]).abs() < 1e-9);
    let first = elbow_of(&saved, &again.frames[0]);
    assert!((first + 90f64.to_radians()).abs() < 1e-9, "{first}");
}

/// `:ik` accepts what a `solve` block's `ik` accepts, and rejects what it rejects with the
/// same message: both go through the language's parser and checker.
#[test]
fn ik_goals_are_read_by_the_language() {
    let script = std::fs::read_to_string("scripts/arm.kin").unwrap();
    let goals = [
        (
            "hand -> (0.3, 1.2, 0.3) using dls(damping: 0.1) chain shoulder",
            true,
        ),
        ("hand -> (0.3, 1.2, 0.3) using transpose", true),
        ("hand -> (0.3, 1.2, 0.3) using ccd", true),
        (
            "hand -> (0.3, 1.2, 0.3) chain shoulder orient rot(x, 90deg)",
            true,
        ),
        ("hand -> (0.3, 1.2, 0.3) weight 0.5 tolerance 1mm", true),
        ("hand -> (0.3, 1.2, 0.3) using jt", false),
        ("hand -> (0.3, 1.2, 0.3) using two-bone", false),
        ("hand -> (0.3, 1.2, 0.3) using dls(dampng: 0.1)", false),
        ("hand -> (0.3, 1.2, 0.3) chain shouldr", false),
        ("hnd -> (0.3, 1.2, 0.3)", false),
        ("hand -> (0.3, 1.2, 0.3) orient 5", false),
    ];
    for (goal, accepted) in goals {
        let text = format!("{script}\nsolve s from reach {{\n  ik {goal}\n}}\n");
        let in_script = kinema::lang::eval_source("t.kin", &text);
        assert_eq!(in_script.is_ok(), accepted, "script: {goal}");
        let mut repl = arm();
        if accepted {
            let out = ok(&mut repl, &format!(":ik {goal}"));
            assert!(out.contains("hand at ("), "{out}");
        } else {
            let out = err(&mut repl, &format!(":ik {goal}"));
            let first = in_script.err().unwrap().items[0].error.to_string();
            // A long message wraps in the rendered box.
            let unwrapped = out.replace("\n  │ ", " ");
            assert!(
                unwrapped.contains(&first),
                ":ik {goal}\n{out}\nshould say: {first}"
            );
        }
    }
    // The REPL's own old dialect is gone from completion too: `using` offers the language's
    // names.
    let repl = arm();
    let line = ":ik hand -> (0, 1, 0) using tw";
    let (_, found) = repl.complete(line, line.len());
    assert!(found.iter().any(|c| c == "two_bone"), "{found:?}");
}

/// `:q` and `:quit` leave (as in ghci, psql, vim); the coordinates are `:coords`; a bare
/// `elbow = -20deg` is `:set`; `:s` suggests the commands it starts; `:help CMD` shows the
/// command's syntax with an example, for every command in the table.
#[test]
fn conventions_users_bring_along() {
    let mut repl = arm();
    for quit in [":q", ":quit", ":exit"] {
        assert!(repl.eval_line(quit).quit, "{quit}");
    }
    let coords = ok(&mut repl, ":coords");
    assert!(coords.contains("elbow"), "{coords}");
    let set = ok(&mut repl, "elbow = -20deg");
    assert!(set.contains("elbow = -20.00deg"), "{set}");
    let (s, p) = repl.current().unwrap();
    let elbow = p.coords(s, s.find("elbow").unwrap())[0];
    assert!((elbow + 20f64.to_radians()).abs() < 1e-12);
    ok(&mut repl, "pelvis.position = (0, 1.1, 0)");
    let bad = err(&mut repl, "elbw = -20deg");
    assert!(bad.contains("did you mean `elbow`?"), "{bad}");
    let s = err(&mut repl, ":s");
    assert!(
        s.contains("did you mean one of `:set`, `:save`, `:show`?"),
        "{s}"
    );
    let sa = err(&mut repl, ":sav x.kin");
    assert!(sa.contains("did you mean `:save`?"), "{sa}");
    for c in kinema::repl::commands::COMMANDS {
        let help = ok(&mut repl, &format!(":help {}", &c.name[1..]));
        assert!(help.contains(c.name) && help.contains(c.args), "{help}");
        assert!(help.contains(&format!("example: {}", c.example)), "{help}");
    }
    let unknown = err(&mut repl, ":help nope");
    assert!(unknown.contains("unknown command"), "{unknown}");
}

/// `:export` writes `.glb`, `.gltf` (+ `.bin`) and `.bvh` through the export layer's one
/// function (the CLI's `run -o`): the same bytes as `kinema run` on the saved session, with
/// `--anim`, `--pose` and `--bake`; a bad line writes nothing.
#[test]
fn export_writes_what_run_writes_from_the_saved_script() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name);
    let mut repl = arm();
    ok(&mut repl, ":set elbow = -90deg");
    ok(&mut repl, ":key 0s");
    ok(&mut repl, ":pose rest");
    ok(&mut repl, ":key 1s");
    let glb = ok(&mut repl, &format!(":export {}", at("a.glb").display()));
    assert!(
        glb.starts_with(&format!("wrote {}", at("a.glb").display()))
            && glb.contains("animation `take` (31 frames)"),
        "{glb}"
    );
    let gltf = ok(
        &mut repl,
        &format!(
            ":export {} --bake 10 --pose current",
            at("a.gltf").display()
        ),
    );
    assert!(
        gltf.contains(".bin (") && gltf.contains("resampled at 10 fps"),
        "{gltf}"
    );
    let bvh = ok(
        &mut repl,
        &format!(":export {} --anim take", at("a.bvh").display()),
    );
    assert!(bvh.contains("as BVH"), "{bvh}");

    ok(&mut repl, &format!(":save {}", at("s.kin").display()));
    let (saved, _) = kinema::lang::load_file(&at("s.kin")).unwrap();
    let options = kinema::export::ExportOptions::default();
    kinema::export::write_model(&saved, &at("b.glb"), &options).unwrap();
    assert_eq!(
        std::fs::read(at("a.glb")).unwrap(),
        std::fs::read(at("b.glb")).unwrap()
    );
    let back = kinema::export::read_file(&at("a.bvh"), &Default::default()).unwrap();
    assert!(format!("{back:?}").contains("elbow"));

    for (line, says) in [
        (
            format!(":export {}", at("x.obj").display()),
            "names no format",
        ),
        (
            format!(":export {} --anmi x", at("x.glb").display()),
            "did you mean `--anim`?",
        ),
        (
            format!(":export {} --anim nope", at("x.glb").display()),
            "no animation named `nope`",
        ),
        (
            format!(":export {} --bake -1", at("x.glb").display()),
            "needs frames per second",
        ),
        (":export".to_string(), "needs a file"),
    ] {
        let out = err(&mut repl, &line);
        assert!(out.contains(says), "{line}: {out}");
    }
    assert!(!at("x.glb").exists() && !at("x.obj").exists());
}

/// Every command `:help` lists works: its own example runs in a session (files go to a
/// temporary folder), and `:compare` refuses a `using` it would ignore.
#[test]
fn every_listed_command_runs_its_example() {
    let dir = tempfile::tempdir().unwrap();
    let mut repl = arm();
    for c in kinema::repl::commands::COMMANDS {
        let line = match c.name {
            ":save" | ":export" | ":show" => {
                let mut words = c.example.split(' ');
                let name = words.nth(1).unwrap();
                let rest: Vec<&str> = words.collect();
                format!(
                    "{} {} {}",
                    c.name,
                    dir.path().join(name).display(),
                    rest.join(" ")
                )
            }
            ":com" => {
                // The arm has no masses: the humanoid of reach_balance.kin has.
                let mut h = kinema::repl::ReplState::new();
                assert!(!h.eval_line(":load scripts/reach_balance.kin").is_error);
                let out = h.eval_line(c.example);
                assert!(!out.is_error, "`{}` failed:\n{}", c.example, out.text);
                continue;
            }
            ":balance" => {
                // Balance along time needs masses and keys: the humanoid, keyed twice.
                let mut h = kinema::repl::ReplState::new();
                for line in [":load scripts/lean_balance.kin", ":key 0s", ":key 1s"] {
                    assert!(!h.eval_line(line).is_error, "{line}");
                }
                let out = h.eval_line(c.example);
                assert!(!out.is_error, "`{}` failed:\n{}", c.example, out.text);
                assert!(out.text.contains("balance over"), "{}", out.text);
                continue;
            }
            _ => c.example.to_string(),
        };
        let out = repl.eval_line(&line);
        if c.name == ":quit" {
            assert!(out.quit, "{line}");
            continue;
        }
        assert!(!out.is_error, "`{line}` failed:\n{}", out.text);
        assert!(
            !out.text.contains("not in this build"),
            "{line}: {}",
            out.text
        );
    }
    let out = err(&mut repl, ":compare hand -> (0.3, 1.2, 0.3) using ccd");
    assert!(out.contains("takes no `using ccd`"), "{out}");
}
