//! The fast recursive-descent parser (`kinema::lang::syntax::descent`) against pest, the grammar
//! of record: on every script, on scripts with comments and whitespace moved into every
//! gap (where pest's spans are the subtlest), and on the grammar's corners. The random
//! and mutated inputs of `lang_props.rs` run the same comparison.

mod lang_common;
use lang_common::{parsers_agree, scripts};

/// A skeleton, pose, solve and animation touching most rules.
const TOUR: &str = r#"
let upper = 0.3
skeleton arm {
  root pelvis at (0, 1, 0) rest rot(y, 10deg) mass 8kg {
    joint spine: gimbal(ZXY) at (0, 0.1, 0) limits(-30deg..30deg, -20deg..20deg, -45deg..45deg) {
      joint shoulder: free at (0.2, 0.4, 0) limits(swing: 120deg, twist: -90deg..90deg,) {
        joint elbow: hinge(-x) at (0, -upper, 0) limits(-150deg..0deg) mass 1200g com at (0, -0.1, 0) {
          joint wrist: universal(x, (0, 0, 1)) at (0, -0.25, 0) {
            effector hand at (0, -0.08, 0)
          }
        }
      }
    }
    joint lift: translational(y, z) limits(0..10cm, 0..1mm)
    effector tail
  }
}
pose reach on arm from rest {
  shoulder = euler(XYZ, 0deg, 0deg, 80deg)
  elbow = -45deg
  wrist = (10deg, 0deg)
  pelvis.position = (0, 1 + 0.02 * sin(30deg), 0)
  pelvis.orientation = quat(1, 0, 0, 0)
}
pose bend on arm from reach { elbow = - - 90deg }
solve reach2 from reach on arm using dls(damping: 0.05, iterations: 40,) {
  ik hand -> (0.4, 1.5, 0.2) orient rot((0, 1, 0), 30deg) weight 2 tolerance 1mm chain shoulder
  ik tail -> (0, 0.5, 0) using ccd
}
solve poised from reach {
  ik hand -> (0.4, 1.5, 0.2) priority 1 weight 2
  balance over tail, hand weight 2 tolerance 1mm priority 0
  ik tail -> (0, 0.5, 0)
  balance over (0, 0, 0.1 + 1cm) priority 2
}
animation wave on arm {
  fps 30
  loop
  interpolate shoulder slerp
  interpolate * linear
  0s: reach
  0.5s: { elbow = -90deg } ease in-out interpolate catmull-rom
  12f: bend interpolate step ease cubic-bezier(0.4, 0, 0.6, 1)
  1s: reach ease out
  1500ms: reach ease in
  ik hand -> path bezier { 0s: (0.4, 1.5, 0.2), 1s: (0.3, 1.4, 0.2), } using dls during 0.2s..0.8s blend 0.1s
  ik hand -> (0, 1, 0) during 0s..1s
  pin tail during 0.8s..1s
  pin hand, tail auto(height: 2cm, speed: 0.3m/s, blend: 3f,)
  pin tail auto
  pin tail auto ( )
  balance over tail, hand tolerance 1mm during 0s..0.5s
  balance over (0, 0, 0.1) during 12f..1s
  balance over hand weight 2 priority 1 during 1s..1.5s
  clamp
}
"#;

#[test]
fn every_script_takes_the_fast_path() {
    let all = scripts();
    assert!(all.len() > 50, "found only {} scripts", all.len());
    let mut parsed = 0;
    for src in &all {
        if parsers_agree(src) {
            parsed += 1;
        }
    }
    // The UI scripts that fail to parse are the syntax-error cases; most parse.
    assert!(parsed > all.len() / 2, "{parsed} of {} parsed", all.len());
    for entry in std::fs::read_dir("scripts").into_iter().flatten().flatten() {
        let p = entry.path();
        if p.extension().is_some_and(|x| x == "kin") {
            let src = std::fs::read_to_string(&p).unwrap_or_default();
            assert!(parsers_agree(&src), "{} must parse", p.display());
        }
    }
    assert!(parsers_agree(TOUR));
}

/// Variants of `src` with comments and whitespace in every gap between tokens.
fn respaced(src: &str) -> Vec<String> {
    vec![
        src.replace(' ', " /* c */ "),
        src.replace(' ', "\t\r\n"),
        src.replace('\n', " // note )\n"),
        src.replace('\n', "\n\n  /* a\n b */\n"),
        src.replace('\n', "\r\n"),
        src.replace('\n', "\x0B\x0C\n"),
        src.replace(", ", ","),
        src.replace(" {", "{").replace("{\n", "{"),
        format!("/* head */{src}// tail"),
        format!("{src}   \n\n  "),
    ]
}

#[test]
fn comments_and_whitespace_anywhere() {
    let mut corpus = scripts();
    corpus.push(TOUR.to_owned());
    for src in &corpus {
        for v in respaced(src) {
            parsers_agree(&v);
        }
    }
    for v in respaced(TOUR) {
        // Comments and whitespace may sit between any two tokens of the tour (the `, ` ->
        // `,` and ` {` -> `{` variants remove some).
        assert!(parsers_agree(&v), "does not parse:\n{v}");
    }
}

#[test]
fn grammar_corners() {
    let parse = [
        "",
        "   \n\t",
        "// only a comment",
        "/* block */",
        "let quat = 1\nlet a = quat * 2",
        "let rot = 2\nlet b = rot",
        "let euler = 3\nlet c = euler",
        "let a = rotate(1)",
        "let a = sin()",
        "let a = f(1,)",
        "let a = (1,)",
        "let a = (1, 2,)",
        "let a = ((((1))))",
        "let a = - - 1",
        "let a = --1",
        "let a = 1 - -1",
        "let a = -1 * 2 + 3 / 4 - 5 * -6 / 7",
        "let a = 1 / 2 // comment",
        "let a = 1 /* c */ + 2",
        "let a = 2e5 + 2E-3deg + 1.5 + 7e+2",
        "let a = 1 + 2   \n  let b = 3   ",
        "let a = 1\n\n// trailing comment\n",
        "let at = 1\nlet limits = at",
        "import \"other.kin\"",
        "import \"ünïcödé.kin\" // ünï",
        "skeleton s = generate \"x.rhai\"",
        "skeleton s = generate \"x.rhai\" ()",
        "skeleton s = generate \"x.rhai\" (a: 1, b: 2,) // c)",
        "skeleton s = generate \"x.rhai\" // (",
        "skeleton s { root r { joint j: hinge(x) limits(swing..1) } }",
        "skeleton s { root r { joint j: hinge(x) limits(twist..1, swing: 1) } }",
        "skeleton s { root r { joint j: hinge(- x) } }",
        "skeleton s { root r { joint j: hinge((1, 0, 0)) {} } }",
        "skeleton s { root r { joint j: translational(x, y, z) effector e } }",
        "skeleton s { root r {} }",
        "skeleton s { root r }",
        "skeleton s { root r at (0, 0, 0) rest quat(1, 0, 0, 0) }",
        "pose p on s from restx { }",
        "pose p on s from rest { r.position = (0, 0, 0) }",
        "pose p on s { }",
        "solve q from p { }",
        "solve q from p using dls { ik e -> path }",
        "solve q from p using dls // ( c )\n { ik e -> (1, 2, 3) using ccd // )\n }",
        "animation a on s { fps: p }",
        "animation a on s { loop clamp }",
        "animation a on s { 0s: p ease in-out 1s: q interpolate bspline ease out }",
        "animation a on s { ik e -> path { } during 0s..1s }",
        "animation a on s { pin e during 0s..1s blend 0.1s 2s: p }",
        "animation a on s { interpolate * squad interpolate j nlerp interpolate k euler }",
    ];
    for src in parse {
        assert!(parsers_agree(src), "must parse:\n{src}");
    }
    let fail_or_error = [
        "let a = quat(1, 0, 0)",
        "let a = 1 /* open",
        "let a = 2e",
        "let a = 3degs",
        "let a = 1.",
        "let a = (1 2)",
        "let é = 1",
        "import \"open",
        "import \"a\nb\"",
        "skeleton s { root r { joint j: hinge(-x + y) } }",
        "skeleton s { root r { joint j: gimbal(XXY) } }",
        "skeleton s { root r { joint j: gimbal(XYZ1) } }",
        "skeleton s { root r { joint j: universal(x) } }",
        "skeleton s { root r { joint j: translational() } }",
        "skeleton s { root r { joint j: free limits() } }",
        "pose p on s { a . b = 1 }",
        "pose p on s { a.b.c = 1 }",
        "animation a on s { loop: p }",
        "animation a on s { interpolate j catmull-romx }",
        "animation a on s { 0s: p ease in-outx }",
        "animation a on s { 0s: p ease inx }",
        "animation a on s { ik e -> (0, 0, 0) }",
        "animation a on s { 0s: p ease in ease out }",
        "skeleton s = generate \"x.rhai\" (a 1)",
        "solve q from p using dls (1) { }",
    ];
    for src in fail_or_error {
        assert!(!parsers_agree(src), "must not parse:\n{src}");
    }
    // Expressions too deep for the lowering: pest's path reports them, the fast path
    // gives up.
    let chain = format!("let a = {}1", "1 + ".repeat(600));
    assert!(!parsers_agree(&chain));
    let negs = format!("let a = {}1", "- ".repeat(200));
    assert!(parsers_agree(&negs));
}

#[test]
fn nesting_limits_hold_without_the_prescan() {
    let parens = |n: usize| format!("let a = {}1{}", "(".repeat(n), ")".repeat(n));
    assert!(parsers_agree(&parens(256)));
    assert!(!parsers_agree(&parens(257)));
    let minus = |n: usize, sep: &str| format!("let a = 1 {}1", format!("-{sep}").repeat(n));
    assert!(parsers_agree(&minus(256, " ")));
    assert!(!parsers_agree(&minus(257, " ")));
    assert!(!parsers_agree(&minus(257, " /* c */ ")));
    assert!(!parsers_agree(&minus(257, "\n")));
    // A vertical tab is whitespace to the grammar but ends a run for the pre-scan.
    assert!(parsers_agree(&minus(300, "\x0B")));
    assert!(parsers_agree(&minus(200, " \x0B -")));
    assert!(!parsers_agree(&minus(300, " /* \x0B */ ")));
    let braces = |n: usize| {
        let mut s = String::from("skeleton s { root r ");
        for i in 0..n {
            s.push_str(&format!("{{ joint j{i}: free "));
        }
        s.push_str(&"}".repeat(n));
        s.push_str(" }");
        s
    };
    let max = kinema::lang::syntax::limits::MAX_BRACE_DEPTH;
    assert!(parsers_agree(&braces(max - 2)));
    assert!(!parsers_agree(&braces(max)));
    assert!(!parsers_agree(&"(".repeat(100_000)));
    assert!(!parsers_agree(&format!("let a = {}", "(".repeat(100_000))));
    assert!(!parsers_agree(&format!("let a = {}", "-".repeat(100_000))));
}

#[test]
fn large_generated_rig() {
    let mut src = String::from("skeleton big {\n  root r {\n");
    for i in 0..2_000 {
        src.push_str(&format!(
            "    joint j{i}: hinge(x) at (0, {}, 0) limits(-{i}deg..{i}deg) {{ effector e{i} }}\n",
            i as f64 * 0.001
        ));
    }
    src.push_str("  }\n}\n");
    let mut chain = String::from("skeleton deep { root r ");
    for i in 0..1_000 {
        chain.push_str(&format!("{{ joint c{i}: free at (0, 0.1, 0) "));
    }
    chain.push_str(&"}".repeat(1_000));
    chain.push_str(" }");
    assert!(parsers_agree(&src));
    assert!(parsers_agree(&chain));
}
