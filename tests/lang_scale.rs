//! Large legitimate rigs and hostile nesting: no stack overflow, fast enough.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use kinema::lang::{check_source, eval_source, format_source};

fn chain(depth: usize) -> String {
    let mut s = String::from("skeleton chain {\n  root base at (0, 0, 0) {\n");
    for i in 0..depth {
        let _ = writeln!(s, "joint j{i}: hinge(z) at (0, 0.01, 0) {{");
    }
    s.push_str("effector tip at (0, 0.01, 0)\n");
    for _ in 0..depth {
        s.push_str("}\n");
    }
    s.push_str("  }\n}\npose bent on chain {\n  j0 = 10deg\n  j999 = 5deg\n}\n");
    s
}

fn wide(n: usize) -> String {
    let mut s = String::from("skeleton wide {\n  root base {\n");
    for i in 0..n {
        let _ = writeln!(
            s,
            "    joint j{i}: universal(x, z) at ({}, 0, 0.1) limits(-1rad..1rad, -45deg..45deg)",
            i % 7
        );
    }
    s.push_str("  }\n}\npose p on wide {\n");
    for i in (0..n).step_by(10) {
        let _ = writeln!(s, "  j{i} = (0.1rad, 5deg)");
    }
    s.push_str("}\n");
    s
}

/// Runs `f` and checks it took less than `limit` in an optimised build. Unoptimised
/// builds run the generated parser at opt-level 0 (about 30x slower), so there the bound
/// is 60x looser: still enough to catch quadratic behaviour.
fn timed<T>(what: &str, limit: Duration, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    let took = t.elapsed();
    let limit = if cfg!(debug_assertions) {
        limit * 60
    } else {
        limit
    };
    assert!(took < limit, "{what} took {took:?} (limit {limit:?})");
    out
}

#[test]
fn chain_of_1000_levels() -> Result<(), Box<dyn std::error::Error>> {
    let src = chain(1000);
    let (program, _) = timed("check", Duration::from_secs(1), || {
        check_source("chain.kin", &src)
    })
    .map_err(|e| e.render(100))?;
    assert_eq!(program.skeletons[0].joints.len(), 1002);
    let (model, _) = timed("eval", Duration::from_secs(1), || {
        eval_source("chain.kin", &src)
    })
    .map_err(|e| e.render(100))?;
    assert_eq!(model.skeletons[0].len(), 1001);
    let out = timed("fmt", Duration::from_secs(1), || format_source(&src))?;
    assert!(out.contains("joint j999: hinge(z)"));
    Ok(())
}

#[test]
fn skeleton_of_10000_joints() -> Result<(), Box<dyn std::error::Error>> {
    let src = wide(10_000);
    let (model, _) = timed("check+eval", Duration::from_secs(1), || {
        eval_source("wide.kin", &src)
    })
    .map_err(|e| e.render(100))?;
    assert_eq!(model.skeletons[0].len(), 10_001);
    timed("fmt", Duration::from_secs(1), || format_source(&src))?;
    Ok(())
}

#[test]
fn deep_nesting_is_a_diagnostic() {
    for src in [
        format!("let a = {}1{}", "(".repeat(100_000), ")".repeat(100_000)),
        format!("skeleton s {{ root r {}", "{".repeat(100_000)),
        format!("let a = {}1", "-".repeat(100_000)),
        format!("let a = 1{}", " + 1".repeat(100_000)),
        "(".repeat(100_000),
    ] {
        let Err(diags) = check_source("deep.kin", &src) else {
            panic!("deep nesting accepted")
        };
        let codes = diags.codes();
        assert!(
            codes
                .iter()
                .any(|c| c == "kinema::nesting" || c == "kinema::syntax"),
            "{codes:?}"
        );
    }
}
