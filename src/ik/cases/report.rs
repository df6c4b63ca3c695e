//! The three outputs of a run: the table, the JSON summary (`--json`) and the per-case results
//! file (`--raw`, docs/ik-cases.md), each naming what it measured.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::format::Criterion;
use super::run::SetResult;
use crate::ik::Method;

fn num(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, num)
}

/// The table of `rows`: a header naming the criterion and the columns, one line per set and
/// method.
#[must_use]
pub fn table(rows: &[&SetResult], crit: &Criterion, repeat: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "budget: {} per case; success: position < {:e}, orientation < {:e} rad, limits +-{:e}; time: median of {} per case",
        crate::plural::count(crit.max_iterations, "iteration"),
        crit.position_tolerance,
        crit.orientation_tolerance,
        crit.limit_slack,
        crate::plural::count(repeat.max(1), "solve")
    );
    let _ = writeln!(
        s,
        "out_lim = answers outside a joint limit (all cases); unreachable cases: nan = NaN results, claimed = claimed success; least_med/least_max = median/max of final error / least error inside the limits (searched, docs/ik-cases.md); bound_med/bound_max = the same over the file's min_position_error (a lower bound)"
    );
    let _ = writeln!(
        s,
        "{:<16} {:<10} {:>5} {:>9} {:>10} {:>10} {:>8} {:>7} | {:>7} {:>4} {:>7} {:>9} {:>9} {:>9} {:>9}",
        "set",
        "method",
        "cases",
        "success%",
        "median_us",
        "p95_us",
        "iters",
        "out_lim",
        "unreach",
        "nan",
        "claimed",
        "least_med",
        "least_max",
        "bound_med",
        "bound_max"
    );
    for r in rows {
        if let Some(why) = &r.skipped {
            let _ = writeln!(s, "{:<16} {:<10} skipped: {why}", r.set, r.solver);
            continue;
        }
        let st = r.stats();
        let ratio = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4}"));
        let _ = writeln!(
            s,
            "{:<16} {:<10} {:>5} {:>9.2} {:>10.2} {:>10.2} {:>8.1} {:>7} | {:>7} {:>4} {:>7} {:>9} {:>9} {:>9} {:>9}",
            r.set,
            r.solver,
            st.cases,
            100.0 * st.success_rate,
            st.median_us,
            st.p95_us,
            st.mean_iters,
            st.outside_limits,
            st.unreachable,
            st.nan,
            st.claimed,
            ratio(st.least.median),
            ratio(st.least.max),
            ratio(st.bound.median),
            ratio(st.bound.max),
        );
    }
    // Blank `least_*` columns say why, once per set.
    let mut noted: Vec<&str> = Vec::new();
    for r in rows {
        if let Some(why) = r.least_note
            && !noted.contains(&r.set.as_str())
        {
            noted.push(&r.set);
            let _ = writeln!(s, "least_* of {}: not computed: {why}", r.set);
        }
    }
    s
}

/// The JSON summary of `rows` (`{"results": [...]}`, one object per set and method).
#[must_use]
pub fn summary(rows: &[&SetResult]) -> Value {
    let rows: Vec<Value> = rows
        .iter()
        .map(|r| {
            let s = r.stats();
            let mut row = json!({
                "set": r.set, "method": r.solver, "cases": s.cases,
                "reachable": s.reachable,
                "success_rate": num(s.success_rate), "median_us": num(s.median_us),
                "p95_us": num(s.p95_us), "mean_iters": num(s.mean_iters),
                "outside_limits": s.outside_limits,
                "unreachable": {"cases": s.unreachable, "nan": s.nan, "claimed_success": s.claimed,
                                "least_cases": s.least.cases,
                                "least_ratio_median": opt(s.least.median),
                                "least_ratio_max": opt(s.least.max),
                                "bound_cases": s.bound.cases,
                                "bound_ratio_median": opt(s.bound.median),
                                "bound_ratio_max": opt(s.bound.max)},
            });
            if let Some(why) = &r.skipped {
                row["skipped"] = json!(why);
            }
            if let Some(why) = r.least_note {
                row["unreachable"]["least_note"] = json!(why);
            }
            row
        })
        .collect();
    json!({ "results": rows })
}

/// One case of the per-case results file; `least_position_error` on unreachable cases only.
fn raw_case(o: &super::run::Outcome) -> Value {
    let mut v = json!({
        "id": o.id, "q": o.q.iter().map(|v| num(*v)).collect::<Vec<_>>(), "us": o.us,
        "iters": o.iters, "claimed_success": o.claimed, "error": o.error,
    });
    if let Some(least) = o.least_err {
        v["least_position_error"] = num(least);
    }
    v
}

/// The per-case results file of `method` (docs/ik-cases.md, "Per-case results file").
#[must_use]
pub fn raw(results: &[SetResult], method: Method, crit: &Criterion) -> Value {
    let mut sets = serde_json::Map::new();
    for r in results.iter().filter(|r| r.method == method) {
        let v = match &r.skipped {
            Some(why) => json!({"status": "skipped", "reason": why}),
            None => {
                json!({"status": "ok", "cases": r.outcomes.iter().map(raw_case).collect::<Vec<_>>()})
            }
        };
        sets.insert(r.set.clone(), v);
    }
    json!({
        "peer": "kinema", "version": env!("CARGO_PKG_VERSION"),
        "budget": format!("iterations: {}", crit.max_iterations),
        "config": {"method": method.name(), "settings": method.describe(crit.max_iterations)},
        "sets": sets,
    })
}
