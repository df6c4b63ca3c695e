//! The three outputs of a run: the table, the JSON summary (`--json`) and the per-case results
//! file (`--raw`, docs/ik-cases.md), each naming what it measured.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::format::Criterion;
use super::run::{PRIORITY, SetResult, param_note, priority_solver};
use super::tolerances::{CRITERION_FRACTION, GoalTolerances};
use crate::ik::{Method, MethodConfig};

fn num(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, num)
}

/// `v` in scientific notation to 7 significant digits, trailing zeros dropped: `9e-4`, not
/// the `9.000000000000001e-4` that `0.9 * 1e-3` prints in full (the JSON keeps every digit).
fn short(v: f64) -> String {
    let text = format!("{v:.6e}");
    match text.split_once('e') {
        Some((mantissa, exp)) if mantissa.contains('.') => {
            format!(
                "{}e{exp}",
                mantissa.trim_end_matches('0').trim_end_matches('.')
            )
        }
        _ => text,
    }
}

fn tolerances(t: &GoalTolerances) -> Value {
    json!({"position": num(t.position), "orientation": num(t.orientation)})
}

/// The parameters a row's solver ran with, as a script writes them (`dls(max_step: 0.1)`);
/// `None` for the task-priority solver, which takes none.
fn params_of(r: &SetResult) -> Option<String> {
    (r.solver != PRIORITY).then(|| r.config.to_source())
}

/// The lines under the criterion that say what the solvers were asked for: the goals'
/// tolerances (one line when every row has the same), and the parameters given.
fn asked_lines(s: &mut String, rows: &[&SetResult], crit: &Criterion) {
    let same = rows.windows(2).all(|w| w[0].tolerances == w[1].tolerances);
    let default = GoalTolerances::of(crit, &MethodConfig::new(Method::Dls));
    match rows.first() {
        Some(r) if same => {
            let how = if r.tolerances == default {
                format!("{CRITERION_FRACTION} x the criterion")
            } else {
                "--param tolerance".to_owned()
            };
            let _ = writeln!(
                s,
                "solved to: position <= {}, orientation <= {} rad ({how})",
                short(r.tolerances.position),
                short(r.tolerances.orientation)
            );
        }
        _ => {
            let mut seen: Vec<&str> = Vec::new();
            for r in rows {
                if seen.contains(&r.solver) {
                    continue;
                }
                seen.push(r.solver);
                let _ = writeln!(
                    s,
                    "solved to ({}): position <= {}, orientation <= {} rad",
                    r.solver,
                    short(r.tolerances.position),
                    short(r.tolerances.orientation)
                );
            }
        }
    }
    let mut given: Vec<String> = Vec::new();
    for r in rows {
        if let Some(p) = params_of(r).filter(|_| r.config.values().next().is_some())
            && !given.contains(&p)
        {
            given.push(p);
        }
    }
    if !given.is_empty() {
        let _ = writeln!(s, "params: {}", given.join(", "));
    }
}

/// The table of `rows`: a header naming the criterion, what the solvers were asked for and
/// the columns, one line per set and method.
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
    asked_lines(&mut s, rows, crit);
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
    for r in rows {
        if let Some(why) = param_note(r) {
            let _ = writeln!(s, "{} of {}: {why}", r.solver, r.set);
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
            row["params"] = json!(params_of(r));
            row["tolerances"] = tolerances(&r.tolerances);
            if let Some(why) = param_note(r) {
                row["params_note"] = json!(why);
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

/// The per-case results file of `method` (docs/ik-cases.md, "Per-case results file"): the
/// settings are those the rows of `method` ran with (its parameters and the goals'
/// tolerances); a multi-goal set, solved by the task-priority solver, names it and its own.
#[must_use]
pub fn raw(results: &[SetResult], method: Method, crit: &Criterion) -> Value {
    let mut sets = serde_json::Map::new();
    let mut config = MethodConfig::new(method);
    for r in results.iter().filter(|r| r.method == method) {
        config = r.config;
        let mut v = match &r.skipped {
            Some(why) => json!({"status": "skipped", "reason": why}),
            None => {
                json!({"status": "ok", "cases": r.outcomes.iter().map(raw_case).collect::<Vec<_>>()})
            }
        };
        if r.solver == PRIORITY {
            v["solver"] = json!(PRIORITY);
            v["settings"] = json!(format!("{:?}", priority_solver(crit)));
            v["tolerances"] = tolerances(&r.tolerances);
        }
        sets.insert(r.set.clone(), v);
    }
    json!({
        "peer": "kinema", "version": env!("CARGO_PKG_VERSION"),
        "budget": format!("iterations: {}", crit.max_iterations),
        "config": {"method": method.name(), "params": config.to_source(),
                   "settings": config.describe(crit.max_iterations),
                   "tolerances": tolerances(&GoalTolerances::of(crit, &config))},
        "sets": sets,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_drop_the_rounding_digits() {
        assert_eq!(short(0.9 * 1e-3), "9e-4");
        assert_eq!(short(1.5e-7), "1.5e-7");
        assert_eq!(short(1.0), "1e0");
        assert_eq!(short(0.123_456_789), "1.234568e-1");
    }
}
