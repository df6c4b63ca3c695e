//! Balance along time in the REPL (issue 19): `:balance over .. during ..` adds the
//! language's `balance over .. during` to the current animation (the take `:key` records
//! into), read and checked by the language inside the take's `animation` item, baked with
//! it and reported as `kinema run` reports it; `:save` writes it, `:export` reports it,
//! `:undo` takes it back, and a bad statement is a diagnostic on the typed line.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod balance_common;
mod repl_common;

use kinema::model::Model;
use kinema::repl::ReplState;
use repl_common::{err, ok};

const FEET: [&str; 4] = ["l_sole", "r_sole", "l_toe_tip", "r_toe_tip"];
const BALANCE: &str = ":balance over l_sole, r_sole, l_toe_tip, r_toe_tip during 0s..2s blend 0.2s";

/// The humanoid of `lean_balance.kin` keyed in the REPL: stand, lean right, stand.
fn leaning() -> ReplState {
    let mut repl = ReplState::new();
    for line in [
        ":load scripts/lean_balance.kin",
        ":pose stand",
        ":key 0s",
        ":pose lean_right",
        ":key 1s",
        ":pose stand",
        ":key 2s",
    ] {
        ok(&mut repl, line);
    }
    repl
}

/// The worst distance from the feet's polygon over `range` of animation `take`.
fn worst_distance(model: &Model, range: [f64; 2]) -> f64 {
    let a = model.find_animation("take").unwrap();
    balance_common::worst_distance(model, a, &FEET, range)
}

/// How many balances the baked `take` reports.
fn balances(repl: &ReplState) -> usize {
    repl.model().find_animation("take").unwrap().balance.len()
}

#[test]
fn balance_in_the_take_lowers_the_worst_distance_and_survives_save() {
    let dir = tempfile::tempdir().unwrap();
    let mut repl = leaning();
    let without = worst_distance(repl.model(), [0.2, 1.8]);
    assert_eq!(balances(&repl), 0);
    let out = ok(&mut repl, BALANCE);
    assert!(
        out.contains("balance over l_sole, r_sole, l_toe_tip, r_toe_tip 0.200..1.800 s: CoM"),
        "{out}"
    );
    let baked = repl.model().find_animation("take").unwrap();
    assert_eq!(baked.balance.len(), 1);
    let held = baked.balance[0].held.clone();
    assert_eq!(held.range, [0.2, 1.8]);
    assert_eq!(held.frames, 49);
    let with = worst_distance(repl.model(), held.range);
    // The keyed lean leaves the support by centimetres; balanced, the worst frame is within
    // the default tolerance, and the metrics are what the frames show.
    assert!(without > 0.01, "the lean alone is {without} m outside");
    balance_common::assert_held(&held, without, with, 100.0);

    // Listed, kept through a new key (re-baked with it), written by `:save`.
    assert!(ok(&mut repl, ":balance").contains("during 0s..2s blend 0.2s"));
    assert!(ok(&mut repl, ":anim").contains("    balance over l_sole"));
    let keyed = ok(&mut repl, ":key 2s");
    assert!(keyed.contains("balance over l_sole"), "{keyed}");
    // The saved script imports humanoid.kin from beside it, as lean_balance.kin does.
    std::fs::copy("scripts/humanoid.kin", dir.path().join("humanoid.kin")).unwrap();
    let path = dir.path().join("s.kin");
    ok(&mut repl, &format!(":save {}", path.display()));
    let saved_text = std::fs::read_to_string(&path).unwrap();
    assert!(saved_text.contains("balance over l_sole, r_sole, l_toe_tip, r_toe_tip"));
    let (saved, _) = kinema::lang::load_file(&path).unwrap();
    let again = saved.find_animation("take").unwrap();
    let session = repl.model().find_animation("take").unwrap();
    assert_eq!(again.balance, session.balance);
    assert_eq!(again.frames, session.frames);

    // `:balance clear` and `:undo` take it back.
    assert!(ok(&mut repl, ":balance clear").contains("removed 1 balance"));
    assert_eq!(balances(&repl), 0);
    ok(&mut repl, ":undo");
    assert_eq!(balances(&repl), 1);

    // `:export` reports it as `kinema run` does.
    let glb = dir.path().join("s.glb");
    let out = ok(&mut repl, &format!(":export {} --anim take", glb.display()));
    assert!(out.contains("animation take: balance over l_sole"), "{out}");
    assert!(glb.exists());
}

#[test]
fn bad_balances_are_diagnostics_on_the_typed_line() {
    let mut repl = leaning();
    ok(&mut repl, ":balance over l_sole, r_sole during 0s..1s");
    for (line, says, hint) in [
        (
            ":balance over l_sol during 1s..2s",
            "unknown joint `l_sol`",
            "did you mean `l_sole`?",
        ),
        (
            ":balance over l_sole weight 2 during 1s..2s",
            "`weight` does not apply to an animation's `balance`",
            "remove `weight`",
        ),
        (
            ":balance over l_sole priority 1 during 1s..2s",
            "`priority` does not apply",
            "remove `priority`",
        ),
        (
            ":balance over l_sole during 2s..1s",
            "time range 2 s..1 s is empty",
            "the smaller end first",
        ),
        (
            ":balance over l_sole tolerance -1mm during 1s..2s",
            "a tolerance must be positive",
            "not positive",
        ),
        (
            ":balance over l_sole during 1s..2s blend 0.6s",
            "longer than half the range",
            "both ramps must fit",
        ),
        (
            ":balance over r_sole during 0.5s..2s",
            "overlaps another balance's 0 s..1 s",
            "one balance holds at a time",
        ),
    ] {
        let out = err(&mut repl, line);
        assert!(out.contains(says), "{line}:\n{out}");
        assert!(out.contains(hint), "{line}:\n{out}");
        // Shown against the typed line, not the session's script.
        assert!(out.contains(&format!("1 │ {line}")), "{line}:\n{out}");
    }
    // Nothing of that was kept.
    assert_eq!(balances(&repl), 1);

    // No keys yet, and no masses: REPL diagnostics with a hint.
    let mut empty = ReplState::new();
    ok(&mut empty, ":load scripts/lean_balance.kin");
    let out = err(&mut empty, ":balance over l_sole during 0s..1s");
    assert!(
        out.contains("has no keys to balance") && out.contains(":key 0s"),
        "{out}"
    );
    let mut arm = ReplState::new();
    ok(&mut arm, ":load scripts/arm.kin");
    ok(&mut arm, ":key 0s");
    ok(&mut arm, ":key 1s");
    let out = err(&mut arm, ":balance over hand during 0s..1s");
    assert!(out.contains("needs the masses"), "{out}");
    assert!(out.contains("mass 8kg"), "{out}");
}

#[test]
fn a_bad_argument_gets_the_usage_hint_not_the_languages_parse_error() {
    let mut repl = leaning();
    for (line, bad) in [
        (":balance foo", "foo"),
        (":balance ovr l_sole during 0s..1s", "ovr"),
        (":balance clear now", "clear now"),
    ] {
        let out = err(&mut repl, line);
        // The help may wrap: read it with the white space collapsed.
        let flat = out.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(flat.contains(&format!("not `{bad}`")), "{line}:\n{out}");
        assert!(
            flat.contains("`:balance clear` removes them"),
            "{line}:\n{out}"
        );
        assert!(
            flat.contains("e.g. `:balance over l_sole"),
            "{line}:\n{out}"
        );
        assert!(out.contains(&format!("1 │ {line}")), "{line}:\n{out}");
    }
    let out = err(&mut repl, ":balance ovr l_sole during 0s..1s");
    assert!(out.contains("did you mean `over`?"), "{out}");
    assert!(!err(&mut repl, ":balance foo").contains("did you mean"));
    assert_eq!(balances(&repl), 0);
    // The statement itself still goes to the language.
    ok(&mut repl, ":balance over l_sole, r_sole during 0s..1s");
    assert_eq!(balances(&repl), 1);
}
