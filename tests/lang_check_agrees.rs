//! `kinema check` passes a script if and only if `eval` and `run` succeed on it, for errors of
//! the script's content (not of reading or writing files): a differential test over a
//! corpus. The corpus: every `scripts/*.kin` and `tests/ui/*.kin`, each with every numeric
//! literal replaced by a huge, tiny, zero, negated or overflowing number (`1e999` reads as
//! infinity: the grammar has no NaN), and hand-written edge cases (0 fps, empty animations,
//! keys out of order or at one time, unreachable and degenerate IK goals, limits the wrong
//! way round, zero-length bones, unknown joints, missing poses and effectors, ...).
//!
//! Three verdicts per script, through the library functions the commands call
//! (`src/cli/commands.rs`): the static check (`lang::check_with`, what the language server
//! runs; `kinema check` adds the evaluation), the evaluation (`lang::eval_source_with`, what
//! `check`, `eval` and `run` run, then `eval`'s `report::first_non_finite_world`), and the
//! exports `run -o` makes (glTF and BVH, of the rest, of each pose with `--pose` and of
//! each animation with `--anim`, in memory). Since the evaluation starts with the static
//! check, "check refuses ⟹ eval refuses" holds by construction; what is tested is
//! "the static check passes ⟹ eval and run succeed", except for the errors only sampling
//! or solving finds ([`ONLY_BY_EVALUATING`]), which `kinema check` reports because it
//! evaluates; and "eval succeeds ⟹ every export succeeds", with no exception.
//!
//! What the evaluation can refuse (`src/lang/eval/`: `kinema::eval` for the core refusing
//! what it is handed, `kinema::unsupported` for the backend's solves and bakes), and who
//! catches it first:
//! - the skeleton builder (duplicate or bad names, zero or non-perpendicular axes, limits the
//!   wrong way round or too many, swing-twist ranges, a zero rest rotation, a second root,
//!   an unsupported gimbal order): the checker, each with its code; a skeleton's rest past
//!   what the files hold: the checker (`check/fits.rs`);
//! - a pose's or key's value the core refuses (a non-finite coordinate, a rotation on a
//!   joint without one): the checker's types and units; past what the files hold: `fits.rs`;
//! - a solve: the IK problem's goals (unknown points, chains off the path, non-finite or
//!   negative weights and tolerances, method parameters out of range): the checker; a
//!   method that cannot take its chain, and a solved pose past what the files hold: only
//!   solving;
//! - a bake: keys out of order, under 1 ns apart (paths too), empty, the frame budget, bad
//!   rates, ranges and blends, eases, interpolations that do not fit the joint, balance
//!   without masses: the checker; times a glTF file cannot hold: `check/anim_times.rs`; a
//!   frame past what the files hold: only sampling; an IK frame solve refused (a pin on a
//!   motion that overflowed): the checker refuses the keys that overflow;
//! - a cancelled evaluation (the REPL's Ctrl-C): no error of the script.
//!
//! `KINEMA_AGREE_ALL=1` replaces every literal of every script that parses by every value
//! and evaluates every variant the static check passes (about ten minutes in a debug build:
//! how the disagreements fixed with this test were found); by default the scripts that pass
//! the static check are mutated, [`VALUES_PER_LITERAL`] values for each of up to
//! [`LITERALS_PER_SCRIPT`] literals, and [`EVALS_PER_SCRIPT`] variants of each are
//! evaluated, so that the test takes seconds in a debug build.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use kinema::export::{ExportOptions, bvh_string, glb_bytes};
use kinema::lang::{self, eval::backend::CoreBackend};
use kinema::script::ScriptLoader;

/// Replacements for every numeric literal: past f64 and past f32, a subnormal, zero, a
/// large length, and `-` (the literal negated: a minus sign added, or removed when one is
/// written before it).
const VALUES: &[&str] = &["1e308", "1e39", "1e-308", "0", "1e999", "1e15", "-"];

/// Replacements of each literal by default, taken from [`VALUES`] in turn (all of them with
/// `KINEMA_AGREE_ALL=1`).
const VALUES_PER_LITERAL: usize = 3;

/// Literals of one script mutated by default, spread over it (`scripts/humanoid.kin` has
/// 160).
const LITERALS_PER_SCRIPT: usize = 40;

/// Mutated variants of one script evaluated by default, spread over its literals (those the
/// static check refuses cost a check only and are all judged).
const EVALS_PER_SCRIPT: usize = 1;

/// The evaluation errors the static check cannot foresee: a sampled frame or a solve's
/// result that leaves the range the files hold, made by interpolation (an ease whose handles
/// overshoot, Catmull-Rom between far keys) or by IK pushing a slide. The evaluator reports
/// them at the animation or the solve (`kinema check` evaluates, so it reports them too);
/// the checker refuses every key and pose whose own values overflow.
///
/// And a solver asked for a chain it cannot take (`two_bone` without rotational joints at one
/// point then a hinge, `fabrik` on a slide, `two_bone` with two goals active at one frame):
/// the solver says so when it is asked, for the goals active together (in an animation,
/// frame by frame), as `kinema::unsupported` (docs/language.md, IK methods).
const ONLY_BY_EVALUATING: &[&str] = &[
    "samples a frame the files cannot hold",
    "ends in a pose the files cannot hold",
    "cannot solve this problem",
];

/// What one script makes of the three verdicts.
struct Verdict {
    /// The static check found no error.
    check: bool,
    /// Why the evaluation (with `eval`'s own refusal) failed, if it did.
    eval: Option<String>,
    /// Why an export failed, if one did (only tried when the evaluation succeeded).
    run: Option<String>,
}

impl Verdict {
    /// A disagreement between the verdicts, said, or `None` when they agree.
    fn disagreement(&self) -> Option<String> {
        match (&self.eval, &self.run) {
            (Some(e), _) if self.check && !ONLY_BY_EVALUATING.iter().any(|p| e.contains(p)) => {
                Some(format!("the static check passed, eval failed: {e}"))
            }
            (None, Some(r)) => Some(format!("eval succeeded, run failed: {r}")),
            (None, None) if !self.check => Some("check refused, eval succeeded".to_owned()),
            _ => None,
        }
    }
}

fn loader() -> ScriptLoader {
    // Some UI scripts generate from `scripts/`, as with `--allow-path scripts`.
    ScriptLoader::with_allowed(vec!["scripts".into()])
}

/// The static check of `src` as the file at `path`, reading through `loader` (one per
/// thread: it keeps the skeletons generators made).
fn static_check(path: &Path, src: &str, loader: &ScriptLoader) -> bool {
    !lang::check_with(path, src, loader).1.has_errors()
}

/// The three verdicts on `src` as the file at `path`; `check` is the static check's, given.
fn judge(path: &Path, src: &str, check: bool, loader: &ScriptLoader) -> Verdict {
    let name = path.display().to_string();
    let mut v = Verdict {
        check,
        eval: None,
        run: None,
    };
    let model = match lang::eval_source_with(&name, src, loader, &CoreBackend::default()) {
        Ok((m, _)) => m,
        Err(d) => {
            let errors: Vec<_> = d.items.into_iter().filter(|x| !x.is_warning()).collect();
            v.eval = Some(first_lines(&lang::render_diagnostics(&errors)));
            return v;
        }
    };
    if let Some(at) = kinema::report::first_non_finite_world(&model) {
        v.eval = Some(format!("`eval` refuses the model: {at}"));
        return v;
    }
    v.run = run(&model);
    v
}

/// Why `run -o out.glb` or `-o out.bvh` (plain, `--pose P` or `--anim A`) fails, if one does.
fn run(model: &kinema::model::Model) -> Option<String> {
    if model.skeletons.is_empty() {
        // `run -o` of a script without a skeleton: "nothing to export", a usage error of
        // the command (exit 2), not of the script, which `eval` prints.
        return None;
    }
    let mut options = vec![ExportOptions::default()];
    options.extend(model.poses.iter().map(|p| ExportOptions {
        pose: Some(p.name.clone()),
        ..ExportOptions::default()
    }));
    options.extend(model.animations.iter().map(|a| ExportOptions {
        animation: Some(a.name.clone()),
        ..ExportOptions::default()
    }));
    options.iter().find_map(|o| {
        let which = format!("--pose {:?} --anim {:?}", o.pose, o.animation);
        let glb = glb_bytes(model, o)
            .err()
            .map(|e| format!(".glb {which}: {e}"));
        glb.or_else(|| {
            bvh_string(model, o)
                .err()
                .map(|e| format!(".bvh {which}: {e}"))
        })
    })
}

/// The message lines of rendered diagnostics (without the source excerpts).
fn first_lines(rendered: &str) -> String {
    rendered
        .lines()
        .filter(|l| l.contains('×') || l.contains("kinema::"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Every `.kin` file of `scripts/` and `tests/ui/` that reads as text, sorted.
fn corpus() -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    for dir in ["scripts", "tests/ui"] {
        let mut paths: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "kin"))
            .collect();
        paths.sort();
        for p in paths {
            if let Ok(s) = std::fs::read_to_string(&p) {
                out.push((p, s));
            }
        }
    }
    out
}

/// Byte ranges of the numeric literals of `src` (outside comments and strings; a digit run
/// inside a name such as `j0` is no literal).
fn numbers(src: &str) -> Vec<(usize, usize)> {
    let b = src.as_bytes();
    let digits = |mut i: usize| {
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        i
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == b'/' && next == Some(b'/') {
            i = src[i..].find('\n').map_or(b.len(), |n| i + n);
        } else if c == b'/' && next == Some(b'*') {
            i = src[i + 2..].find("*/").map_or(b.len(), |n| i + n + 4);
        } else if c == b'"' {
            i = src[i + 1..].find('"').map_or(b.len(), |n| i + n + 2);
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while b
                .get(i)
                .is_some_and(|&c| c.is_ascii_alphanumeric() || c == b'_')
            {
                i += 1;
            }
        } else if c.is_ascii_digit() {
            let start = i;
            i = digits(i);
            if b.get(i) == Some(&b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit) {
                i = digits(i + 1);
            }
            if matches!(b.get(i), Some(b'e' | b'E')) {
                let j = i + 1 + usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
                if b.get(j).is_some_and(u8::is_ascii_digit) {
                    i = digits(j);
                }
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// `src` with the literal at `a..b` replaced by `value` (`-`: negated).
fn mutate(src: &str, (a, b): (usize, usize), value: &str) -> String {
    if value != "-" {
        return format!("{}{value}{}", &src[..a], &src[b..]);
    }
    let before = src[..a].trim_end();
    match before.strip_suffix('-') {
        Some(kept) => format!("{kept}{}", &src[a..]),
        None => format!("{}-{}", &src[..a], &src[a..]),
    }
}

/// The disagreements over the mutated variants of `scripts`, said with the file, line,
/// literal and replacement, and how many variants were judged. `all`: every replacement of
/// every literal, each variant the static check passes evaluated; else
/// [`VALUES_PER_LITERAL`] replacements (in turn) of up to [`LITERALS_PER_SCRIPT`] literals
/// and [`EVALS_PER_SCRIPT`] evaluations per script. Two threads (the test machines have two cores).
fn sweep(scripts: &[(PathBuf, String)], all: bool) -> (usize, Vec<String>) {
    let even: Vec<&(PathBuf, String)> = scripts.iter().step_by(2).collect();
    let odd: Vec<&(PathBuf, String)> = scripts.iter().skip(1).step_by(2).collect();
    let (a, b) = std::thread::scope(|s| {
        let h = s.spawn(|| sweep_part(&even, all));
        let b = sweep_part(&odd, all);
        (h.join().unwrap(), b)
    });
    let mut found = a.1;
    found.extend(b.1);
    (a.0 + b.0, found)
}

fn sweep_part(scripts: &[&(PathBuf, String)], all: bool) -> (usize, Vec<String>) {
    let loader = loader();
    let mut judged = 0;
    let mut found = Vec::new();
    let per_literal = if all {
        VALUES.len()
    } else {
        VALUES_PER_LITERAL
    };
    for (path, src) in scripts {
        let mut passing = Vec::new();
        let literals = numbers(src);
        let stride = if all {
            1
        } else {
            literals.len().div_ceil(LITERALS_PER_SCRIPT).max(1)
        };
        for (k, &at) in literals.iter().enumerate().step_by(stride) {
            for r in 0..per_literal {
                let value = VALUES[(k * per_literal + r) % VALUES.len()];
                let m = mutate(src, at, value);
                let line = src[..at.0].matches('\n').count() + 1;
                let what = format!(
                    "{}:{line}: `{}` -> `{value}`",
                    path.display(),
                    &src[at.0..at.1]
                );
                judged += 1;
                if static_check(path, &m, &loader) {
                    passing.push((what, m));
                }
            }
        }
        // Spread over the script's literals when not all are evaluated.
        let step = if all {
            1
        } else {
            passing.len().div_ceil(EVALS_PER_SCRIPT).max(1)
        };
        for (what, m) in passing.iter().step_by(step) {
            if let Some(d) = judge(path, m, true, &loader).disagreement() {
                found.push(format!("{what}: {d}"));
            }
        }
    }
    (judged, found)
}

#[test]
fn every_corpus_script_agrees() {
    let mut found = Vec::new();
    let loader = loader();
    for (path, src) in corpus() {
        let check = static_check(&path, &src, &loader);
        if let Some(d) = judge(&path, &src, check, &loader).disagreement() {
            found.push(format!("{}: {d}", path.display()));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn every_number_mutated_agrees() {
    let all = std::env::var_os("KINEMA_AGREE_ALL").is_some_and(|v| v == "1");
    let t0 = std::time::Instant::now();
    // Scripts the static check passes (`scripts/`, the UI scripts of warnings); with `all`,
    // every one that parses: a literal replaced rarely mends a refused script.
    let targets: Vec<(PathBuf, String)> = corpus()
        .into_iter()
        .filter(|(path, src)| {
            if all {
                lang::parse_source("x.kin", src).is_ok()
            } else {
                static_check(path, src, &loader())
            }
        })
        .collect();
    let (judged, found) = sweep(&targets, all);
    eprintln!("{judged} variants judged in {:?}", t0.elapsed());
    assert!(judged > 500, "only {judged} variants");
    assert!(
        found.is_empty(),
        "{} disagreements:\n{}",
        found.len(),
        found.join("\n")
    );
}

#[test]
fn the_mutations_find_literals_and_negate_them() {
    let src = "let a = -0.5 // 3\nlet j2 = 1e-3 + 2.5E+2\npose p \"x9\" { t: 0s..1.5s }";
    let found: Vec<&str> = numbers(src).iter().map(|&(a, b)| &src[a..b]).collect();
    assert_eq!(found, ["0.5", "1e-3", "2.5E+2", "0", "1.5"]);
    let at = numbers(src)[0];
    assert_eq!(mutate(src, at, "-"), src.replacen("-0.5", "0.5", 1));
    let at = numbers(src)[1];
    assert!(mutate(src, at, "-").contains("j2 = -1e-3"));
}

/// The rig the edge cases below are written on: two hinges to an effector, a slide to
/// another, every joint at a positive length from its parent.
const RIG: &str = "skeleton t {
  root r at (0, 1, 0) {
    joint a: hinge(z) at (0, 0.5, 0) limits(-120deg..120deg) {
      joint b: hinge(z) at (0, 0.5, 0) {
        effector e at (0, 0.3, 0)
      }
    }
    joint s: translational(y) at (0.2, 0, 0) limits(-1..1) {
      effector f at (0, 0.1, 0)
    }
  }
}
";

/// What an edge case must do.
#[derive(Debug)]
enum Expect {
    /// The static check passes, and eval and every export succeed.
    Runs,
    /// The static check refuses it with this code.
    Refused(&'static str),
    /// The static check passes; eval refuses it, saying this (one of [`ONLY_BY_EVALUATING`]).
    Evaluating(&'static str),
}

/// Edge cases written by hand: `(name, items after RIG (or a whole script when it starts
/// with `skeleton`), what must happen)`.
const EDGES: &[(&str, &str, Expect)] = &[
    (
        "fps 0",
        "animation m on t {\n fps 0\n 0s: rest\n 1s: rest\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "fps negative",
        "animation m on t {\n fps -30\n 0s: rest\n 1s: rest\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "fps subnormal",
        "animation m on t {\n fps 1e-320\n 0s: rest\n 1s: rest\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "fps huge",
        "animation m on t {\n fps 1e300\n 0s: rest\n 1s: rest\n}",
        Expect::Refused("kinema::frame_budget"),
    ),
    (
        "empty animation",
        "animation m on t {\n}",
        Expect::Refused("kinema::no_keys"),
    ),
    (
        "animation of options only",
        "animation m on t {\n fps 24\n loop\n}",
        Expect::Refused("kinema::no_keys"),
    ),
    ("one key", "animation m on t {\n 0s: rest\n}", Expect::Runs),
    (
        "one empty key",
        "animation m on t {\n 0s: {}\n}",
        Expect::Runs,
    ),
    (
        "empty keys around a key",
        "animation m on t {\n 0s: {}\n 0.5s: { a = 20deg }\n 1s: {}\n}",
        Expect::Runs,
    ),
    (
        "keys out of order",
        "animation m on t {\n 1s: rest\n 0s: rest\n}",
        Expect::Refused("kinema::time_order"),
    ),
    (
        "keys at one time",
        "animation m on t {\n 0s: rest\n 0s: { a = 10deg }\n}",
        Expect::Refused("kinema::time_order"),
    ),
    (
        "keys 0.1 ns apart",
        "animation m on t {\n 0s: rest\n 1e-10s: { a = 10deg }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "keys 2 ns apart",
        "animation m on t {\n 0s: rest\n 2e-9s: { a = 10deg }\n}",
        Expect::Runs,
    ),
    (
        "key before 0 s",
        "animation m on t {\n -1s: rest\n 1s: { a = 10deg }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "frames past f32 time",
        "animation m on t {\n 1e6s: rest\n 1000001s: { a = 10deg }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "keys within f32 time",
        "animation m on t {\n 1000s: rest\n 1000.00001s: { a = 10deg }\n}",
        Expect::Refused("kinema::value"),
    ),
    // The grid frame at 1 s gives way to the key within f32 rounding of it.
    (
        "last key within f32 of a frame",
        "animation m on t {\n 0s: rest\n 1.00000005s: { a = 10deg }\n}",
        Expect::Runs,
    ),
    (
        "one key past f32 time",
        "animation m on t {\n 1e39s: rest\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "late but coarse",
        "animation m on t {\n fps 1\n 1e6s: rest\n 1000010s: { a = 10deg }\n}",
        Expect::Runs,
    ),
    (
        "path keys 0.1 ns apart",
        "animation m on t {\n 0s: rest\n 1s: rest\n ik e -> path { 0s: (0, 2, 0), 1e-10s: (0, 2.1, 0) } during 0s..1s\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "path keys out of order",
        "animation m on t {\n 0s: rest\n 1s: rest\n ik e -> path { 1s: (0, 2, 0), 0s: (0, 2.1, 0) } during 0s..1s\n}",
        Expect::Refused("kinema::time_order"),
    ),
    (
        "path of one key",
        "animation m on t {\n 0s: rest\n 1s: rest\n ik e -> path { 0.5s: (0.3, 2, 0) } during 0s..1s\n}",
        Expect::Runs,
    ),
    (
        "unreachable goal",
        "solve x from rest on t {\n ik e -> (100, 0, 0)\n}\nanimation m on t {\n 0s: rest\n 1s: x\n ik e -> (0, -100, 0) during 0s..1s\n}",
        Expect::Runs,
    ),
    (
        "target at the effector",
        "solve x from rest on t {\n ik e -> (0, 2.3, 0)\n}",
        Expect::Runs,
    ),
    (
        "target at the root",
        "solve x from rest on t {\n ik e -> (0, 1, 0)\n}",
        Expect::Runs,
    ),
    (
        "target past f32",
        "solve x from rest on t {\n ik f -> (0.2, 1e39, 0)\n}",
        Expect::Runs,
    ),
    (
        "goal on the root",
        "solve x from rest on t {\n ik r -> (0, 2, 0)\n}",
        Expect::Runs,
    ),
    (
        "goal on a joint",
        "solve x from rest on t {\n ik b -> (0.2, 1.4, 0)\n}",
        Expect::Runs,
    ),
    (
        "chain of the effector's own joint",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0) chain b\n}",
        Expect::Runs,
    ),
    (
        "chain off the path",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0) chain s\n}",
        Expect::Refused("kinema::skeleton_mismatch"),
    ),
    (
        "orientation goal",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0) orient rot(z, 90deg)\n}",
        Expect::Runs,
    ),
    (
        "two goals on one effector",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0)\n ik e -> (-0.2, 2, 0)\n}",
        Expect::Runs,
    ),
    (
        "zero weight",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0) weight 0\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "zero tolerance",
        "solve x from rest on t {\n ik e -> (0.2, 2, 0) tolerance 0mm\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "pole past f64 when squared",
        "solve x from rest on t using two_bone(pole: (0, 1e308, 1e308)) {\n ik e -> (0.3, 1.9, 0)\n}",
        Expect::Runs,
    ),
    (
        "two-bone on a slide",
        "solve x from rest on t using two_bone {\n ik f -> (0.2, 1.5, 0)\n}",
        Expect::Evaluating("cannot solve this problem"),
    ),
    (
        "fabrik on a slide",
        "solve x from rest on t using fabrik {\n ik f -> (0.2, 1.5, 0)\n}",
        Expect::Evaluating("cannot solve this problem"),
    ),
    (
        "limits the wrong way round",
        "skeleton w {\n root r {\n  joint a: hinge(z) at (0, 1, 0) limits(10deg..-10deg) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::range"),
    ),
    (
        "limits of one value",
        "skeleton w {\n root r {\n  joint a: hinge(z) at (0, 1, 0) limits(10deg..10deg) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { a = 30deg }\nsolve q from p {\n ik e -> (1, 0, 0)\n}",
        Expect::Runs,
    ),
    (
        "swing and twist of zero",
        "skeleton w {\n root r {\n  joint a: free at (0, 1, 0) limits(swing: 0deg, twist: 0deg..0deg) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { a = rot(x, 90deg) }\nsolve q from p {\n ik e -> (1, 1, 0)\n}",
        Expect::Runs,
    ),
    (
        "zero-length bones",
        "skeleton z {\n root r {\n  joint a: hinge(z) {\n   joint b: free {\n    joint c: translational(x) {\n     effector e\n    }\n   }\n  }\n }\n}\nsolve x from rest on z {\n ik e -> (0, 1, 0)\n}\nsolve y from rest on z using ccd {\n ik e -> (0, 0, 0)\n}\nanimation m on z {\n 0s: rest\n 1s: { a = 30deg }\n ik e -> (1, 0, 0) during 0s..1s\n pin e during 0.2s..0.4s\n pin e auto\n}",
        Expect::Runs,
    ),
    (
        "two-bone on zero-length bones",
        "skeleton z {\n root r {\n  joint a: hinge(z) {\n   joint b: hinge(z) {\n    effector e\n   }\n  }\n }\n}\nsolve y from rest on z using two_bone {\n ik e -> (0, 0, 0)\n}",
        Expect::Runs,
    ),
    (
        "zero axis",
        "skeleton w {\n root r {\n  joint a: hinge((0, 0, 0)) at (0, 1, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::axis"),
    ),
    (
        "subnormal axis",
        "skeleton w {\n root r {\n  joint a: hinge((1e-308, 0, 0)) at (0, 1, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::axis"),
    ),
    (
        "axis past f64 when squared",
        "skeleton w {\n root r {\n  joint a: translational(x, (0, 1e308, 1)) at (0, 1, 0) {\n   effector e at (0, 1, 0)\n  }\n  joint u: universal((1e308, 0, 0), (0, 1e308, 1e308)) {\n   effector g at (0, 1, 0)\n  }\n }\n}\npose p on w { a = (1cm, 2cm)\n u = (10deg, 20deg) }",
        Expect::Runs,
    ),
    (
        "axes almost perpendicular",
        "skeleton w {\n root r {\n  joint a: translational(x, (0.0000001, 1, 0)) at (0, 1, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Runs,
    ),
    (
        "axes not quite perpendicular",
        "skeleton w {\n root r {\n  joint a: translational(x, (0.00001, 1, 0)) at (0, 1, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::axis"),
    ),
    (
        "rotation about a huge axis",
        "pose p on t { r.orientation = rot((1e308, 1e308, 0), 30deg) }",
        Expect::Runs,
    ),
    (
        "tiny quaternion",
        "pose p on t { r.orientation = quat(1e-300, 0, 0, 0) }",
        Expect::Refused("kinema::value"),
    ),
    (
        "huge quaternion",
        "pose p on t { r.orientation = quat(1e308, 1e308, 0, 0) }",
        Expect::Runs,
    ),
    (
        "zero quaternion",
        "pose p on t { r.orientation = quat(0, 0, 0, 0) }",
        Expect::Refused("kinema::value"),
    ),
    ("huge angle", "pose p on t { b = 1e308deg }", Expect::Runs),
    (
        "offset past f32",
        "skeleton w {\n root r at (0, 1e39, 0) {\n  joint a: hinge(z) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "rest past f32",
        "skeleton w {\n root r at (3e38, 0, 0) {\n  joint a: hinge(z) at (3e38, 0, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "effector past f32",
        "skeleton w {\n root r at (3e38, 0, 0) {\n  effector e at (3e38, 0, 0)\n }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "rest near f32, no further",
        "skeleton w {\n root r at (1e38, 0, 0) {\n  joint a: hinge(z) at (1e38, 0, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { a = 90deg }",
        Expect::Runs,
    ),
    ("slide past f32", "pose p on t { s = 1e39 }", Expect::Runs),
    (
        "slide past f32, unlimited",
        "skeleton w {\n root r {\n  joint s: translational(y) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { s = 1e39 }",
        Expect::Refused("kinema::value"),
    ),
    (
        "slides past f32 together",
        "skeleton w {\n root r {\n  joint s: translational(y) at (0, 3e38, 0) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { s = 3e38 }",
        Expect::Refused("kinema::value"),
    ),
    (
        "slides near f32 in a chain",
        "skeleton w {\n root r {\n  joint s: translational(y) {\n   joint u: translational(y) {\n    effector e at (0, 1, 0)\n   }\n  }\n }\n}\npose p on w {\n s = 3e38\n u = 3e38\n}",
        Expect::Runs,
    ),
    (
        "root position past f32",
        "pose p on t { r.position = (0, -1e39, 0) }",
        Expect::Refused("kinema::value"),
    ),
    (
        "key slide past f32",
        "skeleton w {\n root r {\n  joint s: translational(y) {\n   effector e at (0, 1, 0)\n  }\n }\n}\nanimation m on w {\n 0s: rest\n 1s: { s = 1e39 }\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "pose from a refused pose",
        "skeleton w {\n root r {\n  joint s: translational(y) {\n   effector e at (0, 1, 0)\n  }\n }\n}\npose p on w { s = 1e39 }\npose q on w from p { s = 1 }",
        Expect::Refused("kinema::value"),
    ),
    (
        "ease overshooting past f32",
        "skeleton w {\n root r {\n  joint s: translational(y) {\n   effector e at (0, 1, 0)\n  }\n }\n}\nanimation m on w {\n 0s: { s = 0 }\n 1s: { s = 1 } ease cubic-bezier(0.5, 1e308, 0.5, 1e308)\n}",
        Expect::Evaluating("samples a frame the files cannot hold"),
    ),
    (
        "key outside the limits",
        "animation m on t {\n 0s: { a = 170deg }\n 1s: rest\n}",
        Expect::Runs,
    ),
    (
        "unknown joint in a pose",
        "pose p on t { knee = 10deg }",
        Expect::Refused("kinema::unknown_joint"),
    ),
    (
        "unknown joint in a key",
        "animation m on t {\n 0s: { knee = 10deg }\n}",
        Expect::Refused("kinema::unknown_joint"),
    ),
    (
        "missing pose in a key",
        "animation m on t {\n 0s: rest\n 1s: nowhere\n}",
        Expect::Refused("kinema::unknown_pose"),
    ),
    (
        "missing base pose",
        "pose p on t from nowhere { a = 10deg }",
        Expect::Refused("kinema::unknown_pose"),
    ),
    (
        "pin on a missing effector",
        "animation m on t {\n 0s: rest\n 1s: rest\n pin hand during 0s..1s\n}",
        Expect::Refused("kinema::unknown_joint"),
    ),
    (
        "auto pin on a missing effector",
        "animation m on t {\n 0s: rest\n 1s: rest\n pin hand auto\n}",
        Expect::Refused("kinema::unknown_joint"),
    ),
    (
        "pin on the root and a joint",
        "animation m on t {\n 0s: rest\n 1s: { a = 30deg }\n pin r during 0s..1s\n pin a during 0s..1s\n}",
        Expect::Runs,
    ),
    (
        "pin outside the keys",
        "animation m on t {\n 0s: rest\n 1s: { a = 30deg }\n pin e during 2s..3s\n}",
        Expect::Runs,
    ),
    (
        "empty range",
        "animation m on t {\n 0s: rest\n 1s: rest\n pin e during 0.5s..0.5s\n}",
        Expect::Refused("kinema::range"),
    ),
    (
        "negative blend",
        "animation m on t {\n 0s: rest\n 1s: rest\n pin e during 0.2s..0.5s blend -1s\n}",
        Expect::Refused("kinema::value"),
    ),
    (
        "goal on a missing effector",
        "solve x from rest on t {\n ik hand -> (0, 1, 0)\n}",
        Expect::Refused("kinema::unknown_joint"),
    ),
    (
        "balance without masses",
        "solve x from rest on t {\n ik e -> (0, 2, 0)\n balance over e, f\n}",
        Expect::Refused("kinema::value"),
    ),
    ("script without a skeleton", "let x = 1", Expect::Runs),
];

#[test]
fn every_edge_case_agrees_and_does_what_it_should() {
    let loader = loader();
    let mut wrong = Vec::new();
    for (name, items, expect) in EDGES {
        let src = if items.starts_with("skeleton") || items.starts_with("let") {
            (*items).to_owned()
        } else {
            format!("{RIG}{items}\n")
        };
        let path = Path::new("edge.kin");
        let (_, diags) = lang::check_with(path, &src, &loader);
        let codes: Vec<String> = diags
            .items
            .iter()
            .filter(|d| !d.is_warning())
            .map(|d| d.code())
            .collect();
        let v = judge(path, &src, codes.is_empty(), &loader);
        let ok = match expect {
            Expect::Runs => codes.is_empty() && v.eval.is_none() && v.run.is_none(),
            Expect::Refused(code) => codes.iter().any(|c| c == code),
            Expect::Evaluating(says) => {
                codes.is_empty() && v.eval.as_deref().is_some_and(|e| e.contains(says))
            }
        };
        if let Some(d) = v.disagreement() {
            wrong.push(format!("{name}: {d}\n{src}"));
        } else if !ok {
            wrong.push(format!(
                "{name}: expected {expect:?}; check {codes:?}, eval {:?}, run {:?}\n{src}",
                v.eval, v.run
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}
