//! Runs one method on one set of a cases file, timing the solve call alone (setting the target
//! and resetting to `q0` are outside the clock), and judges every answer.

use std::collections::BTreeMap;
use std::time::Instant;

use glam::DVec3;

use super::chain::{BuiltChain, orientation_of};
use super::format::{CasesError, CasesFile, ChainSpec, Criterion, SetSpec};
use super::judge::{Verdict, judge, judge_multi};
use super::least::least_position_error;
use super::multi::MultiProblem;
use super::stats::SetStats;
use super::tolerances::GoalTolerances;
use crate::ik::{IkError, IkProblem, Method, MethodConfig, PrioritySolver, WithGoalTerms};

/// Largest number of solves per case (`--repeat`): the per-case times are kept to take their
/// median.
pub const MAX_REPEAT: usize = 10_000;

/// One case's outcome.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case id.
    pub id: String,
    /// Whether the file marks it reachable.
    pub reachable: bool,
    /// The returned joint values, in `joints` order.
    pub q: Vec<f64>,
    /// Solve time, the median over the repeats (microseconds).
    pub us: f64,
    /// Iterations the solver reported.
    pub iters: usize,
    /// Whether the solver claimed convergence.
    pub claimed: bool,
    /// The solver's error message, when it refused.
    pub error: Option<String>,
    /// What the judge's FK finds in the answer; its errors and success stay unjudged (NaN,
    /// `None`, `false`) when the solver refused or the answer has a NaN.
    pub verdict: Verdict,
    /// The file's lower bound of the error (unreachable cases).
    pub min_err: Option<f64>,
    /// The least error any joint vector inside the limits reaches (unreachable cases): the
    /// file's `least_position_error`, or else [`least_position_error`]'s search.
    pub least_err: Option<f64>,
}

/// Results of one method on one set.
#[derive(Debug, Clone)]
pub struct SetResult {
    /// The set's name.
    pub set: String,
    /// The method run.
    pub method: Method,
    /// The method's row of the parameter table with the parameters it was given
    /// (`--param`); a row of the task-priority solver takes none of them (it has no row in
    /// the table), and keeps the method's here only for the report to say so.
    pub config: MethodConfig,
    /// The tolerances every goal was given: [`GoalTolerances::of`] the criterion.
    pub tolerances: GoalTolerances,
    /// The solver's name in the table: the method's, or `priority` where a multi-goal set
    /// runs the task-priority solver in the default method's row.
    pub solver: &'static str,
    /// Why the method did not run on this set (it cannot express its goal, ...).
    pub skipped: Option<String>,
    /// One outcome per case, in file order (empty when skipped).
    pub outcomes: Vec<Outcome>,
    /// Why the set has no least-error ratio (`least_*`), when it has none ([`least_note`]).
    pub least_note: Option<&'static str>,
}

impl Outcome {
    /// Takes the judge's verdict (its errors only when the solver returned an answer).
    fn record(&mut self, v: &Verdict) {
        self.verdict = if self.error.is_none() && !v.nan {
            *v
        } else {
            Verdict {
                nan: v.nan,
                inside_limits: v.inside_limits,
                ..self.verdict
            }
        };
    }
}

impl SetResult {
    /// The set's numbers.
    #[must_use]
    pub fn stats(&self) -> SetStats {
        SetStats::of(&self.outcomes)
    }
}

/// The least position error of each case of `set` (`None` for reachable cases): the file's
/// `least_position_error` when it has one, otherwise the search of [`super::least`]. Done once
/// per set, whatever the number of methods.
///
/// The search knows serial chains of 1-DOF joints only: on a multi-goal set, or a chain with
/// a free joint or a branch, a case has a least error only when the file gives it.
#[must_use]
pub fn least_errors(set: &SetSpec, spec: &ChainSpec) -> Vec<Option<f64>> {
    let searchable = !set.is_multi() && spec.is_serial();
    set.cases
        .iter()
        .map(|c| {
            if c.reachable {
                return None;
            }
            c.least_position_error.or_else(|| {
                searchable.then(|| least_position_error(spec, &c.q0, c.single().position))
            })
        })
        .collect()
}

/// Why `set` has no least error on any case (`least`: its [`least_errors`]), so that the
/// report says so instead of leaving the `least_*` ratios blank: it has no unreachable case,
/// or the search does not apply (several goals, or a chain with a free joint or a branch)
/// and the file gives no `least_position_error`. `None` when some case has one.
#[must_use]
pub fn least_note(set: &SetSpec, spec: &ChainSpec, least: &[Option<f64>]) -> Option<&'static str> {
    if least.iter().any(Option::is_some) {
        return None;
    }
    if set.cases.iter().all(|c| c.reachable) {
        Some("no unreachable cases")
    } else if set.is_multi() {
        Some(
            "several goals: the least-error search takes one position goal, and the file gives \
             no least_position_error",
        )
    } else if !spec.is_serial() {
        Some(
            "a free joint or a branch: the least-error search takes serial chains of 1-DOF \
             joints, and the file gives no least_position_error",
        )
    } else {
        None
    }
}

/// One method's run of one set: what [`run_set`] takes.
#[derive(Clone, Copy)]
pub struct SetRun<'a> {
    /// The set.
    pub set: &'a SetSpec,
    /// Its chain as the file gives it.
    pub spec: &'a ChainSpec,
    /// Its chain built.
    pub chain: &'a BuiltChain,
    /// The method and its parameters.
    pub config: &'a MethodConfig,
    /// The file's success criterion.
    pub crit: &'a Criterion,
    /// Solves per case (at least one).
    pub repeat: usize,
    /// [`least_errors`] of the set (or empty, to leave them out).
    pub least: &'a [Option<f64>],
}

/// Runs the method of `config`, with its parameters, on every case of `set`, each solved
/// `repeat` times (at least once), every goal given [`GoalTolerances::of`] the criterion;
/// `least` is [`least_errors`] of the set (or empty, to leave them out).
// Long: the checks that pick the solver or skip the set, then the loop over its cases, each
// through the same steps (target, timed solve from q0, report, judged answer).
#[must_use]
pub fn run_set(run: &SetRun<'_>) -> SetResult {
    let SetRun {
        set,
        spec,
        chain,
        config,
        crit,
        repeat,
        least,
    } = *run;
    let method = config.method;
    let tol = GoalTolerances::of(crit, config);
    let skipped = |why: String| SetResult {
        set: set.name.clone(),
        method,
        config: *config,
        tolerances: tol,
        solver: method.name(),
        skipped: Some(why),
        outcomes: Vec::new(),
        least_note: None,
    };
    if set.is_multi() {
        if method != Method::Dls {
            return skipped(
                "several goals with priorities: the task-priority solver runs in the dls row"
                    .into(),
            );
        }
        return run_multi(run);
    }
    let solver = config.configured(crit.max_iterations);
    let goal_of = |c: &super::format::CaseSpec| {
        let t = c.single();
        chain
            .goal(
                DVec3::from_array(t.position),
                orientation_of(set, t.orientation),
            )
            .with_tolerances(tol.position, tol.orientation)
    };
    let Some(first) = set.cases.first() else {
        return skipped("no cases".into());
    };
    let mut problem = match IkProblem::new(&chain.skeleton, &[goal_of(first)]) {
        Ok(p) => p,
        Err(e) => return skipped(e.to_string()),
    };
    let mut outcomes = Vec::with_capacity(set.cases.len());
    for (i, case) in set.cases.iter().enumerate() {
        let goal = goal_of(case);
        let mut out = blank(case, least.get(i).copied().flatten());
        if let Err(e) = problem.set_target(0, goal.target_world, goal.orientation_world) {
            out.error = Some(e.to_string());
            outcomes.push(out);
            continue;
        }
        let mut pose = chain.pose_at(&case.q0);
        let (result, us) = timed(
            repeat,
            &mut pose,
            |p| *p = chain.pose_at(&case.q0),
            |p| solver.solve_problem(&mut problem, p),
        );
        out.us = us;
        match result {
            Ok(report) => {
                out.iters = report.iterations;
                out.claimed = report.converged;
            }
            Err(e @ IkError::Unsupported { .. }) => return skipped(e.to_string()),
            Err(e) => out.error = Some(e.to_string()),
        }
        out.q = chain.values_of(&pose);
        let v = judge(spec, case, set.is_pose(), &out.q, out.iters, crit);
        out.record(&v);
        outcomes.push(out);
    }
    SetResult {
        set: set.name.clone(),
        method,
        config: *config,
        tolerances: tol,
        solver: method.name(),
        skipped: None,
        outcomes,
        least_note: None,
    }
}

/// Runs `solve` on `state` `repeat` times (at least once), each after `reset` (outside the
/// clock); returns the last result and the median time of the solves (microseconds).
fn timed<S, R>(
    repeat: usize,
    state: &mut S,
    reset: impl Fn(&mut S),
    mut solve: impl FnMut(&mut S) -> R,
) -> (R, f64) {
    let mut times = Vec::with_capacity(repeat.max(1));
    reset(state);
    let t0 = Instant::now();
    let mut last = solve(state);
    times.push(t0.elapsed().as_secs_f64() * 1e6);
    for _ in 1..repeat.max(1) {
        reset(state);
        let t0 = Instant::now();
        last = solve(state);
        times.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    times.sort_by(f64::total_cmp);
    (last, times[times.len() / 2])
}

/// A fresh outcome of `case` before the solve.
fn blank(case: &super::format::CaseSpec, least: Option<f64>) -> Outcome {
    Outcome {
        id: case.id.clone(),
        reachable: case.reachable,
        q: Vec::new(),
        us: 0.0,
        iters: 0,
        claimed: false,
        error: None,
        verdict: Verdict::unjudged(&[]),
        min_err: case.min_position_error,
        least_err: least,
    }
}

/// Runs the task-priority solver on every case of the multi-goal `set` (docs/ik-cases.md):
/// in the default method's row, named `priority`. The solver has no row in the parameter
/// table, so `config`'s parameters do not reach it (as a script's `using` does not apply to
/// a prioritized solve): its goals get [`GoalTolerances::of`] the criterion alone.
fn run_multi(run: &SetRun<'_>) -> SetResult {
    let (set, chain, crit) = (run.set, run.chain, run.crit);
    let tol = GoalTolerances::of(crit, &MethodConfig::new(Method::Dls));
    let mut result = SetResult {
        set: set.name.clone(),
        method: Method::Dls,
        config: *run.config,
        tolerances: tol,
        solver: PRIORITY,
        skipped: None,
        outcomes: Vec::new(),
        least_note: None,
    };
    let mut problem = match MultiProblem::new(set, chain) {
        Ok(p) => p,
        Err(e) => {
            result.skipped = Some(e);
            return result;
        }
    };
    problem.set_tolerances(tol);
    let solver = priority_solver(crit);
    for (i, case) in set.cases.iter().enumerate() {
        let mut out = blank(case, run.least.get(i).copied().flatten());
        problem.point_at(case);
        let mut pose = chain.pose_at(&case.q0);
        let (report, us) = timed(
            run.repeat,
            &mut pose,
            |p| *p = chain.pose_at(&case.q0),
            |p| problem.solve(&solver, &chain.skeleton, p),
        );
        out.us = us;
        match report {
            Ok(r) => {
                out.iters = r.iterations;
                out.claimed = r.converged;
            }
            Err(e) => out.error = Some(e.to_string()),
        }
        out.q = chain.values_of(&pose);
        let v = judge_multi(run.spec, set, case, &out.q, out.iters, crit);
        out.record(&v);
        result.outcomes.push(out);
    }
    result
}

/// The task-priority solver of multi-goal sets: its defaults under the file's budget.
pub(super) fn priority_solver(crit: &Criterion) -> PrioritySolver {
    PrioritySolver {
        max_iterations: crit.max_iterations,
        ..PrioritySolver::default()
    }
}

/// Why a row's parameters did not reach its solver: a row of the task-priority solver
/// whose method was given `--param`s. `None` when they did, or none were given.
#[must_use]
pub fn param_note(r: &SetResult) -> Option<&'static str> {
    (r.solver == PRIORITY && r.config.values().next().is_some()).then_some(
        "--param does not apply: the task-priority solver has no row in the parameter table \
         (as `using` does not apply to a prioritized solve in a script)",
    )
}

/// The solver name of a multi-goal set's row.
pub const PRIORITY: &str = "priority";

/// Runs every method of `methods`, each with its default parameters, on every set of
/// `file` ([`run_configs`]).
///
/// # Errors
/// As [`run_configs`].
pub fn run_file(
    file: &CasesFile,
    methods: &[Method],
    repeat: usize,
) -> Result<Vec<SetResult>, CasesError> {
    let configs: Vec<MethodConfig> = methods.iter().map(|&m| MethodConfig::new(m)).collect();
    run_configs(file, &configs, repeat)
}

/// Runs every method of `configs`, with its parameters, on every set of `file`, set by set,
/// each case solved `repeat` times.
///
/// # Errors
/// [`CasesError::Invalid`] when a chain cannot be built, or the file has no set (nothing to
/// measure: a run that printed an empty table would pass for one that measured).
pub fn run_configs(
    file: &CasesFile,
    configs: &[MethodConfig],
    repeat: usize,
) -> Result<Vec<SetResult>, CasesError> {
    let crit = file.criterion();
    let mut chains = BTreeMap::new();
    for (name, spec) in &file.chains {
        let built = BuiltChain::build(name, spec).map_err(CasesError::Invalid)?;
        chains.insert(name.clone(), built);
    }
    if file.sets.is_empty() {
        return Err(CasesError::Invalid(
            "the file has no sets: nothing to measure".into(),
        ));
    }
    let mut results = Vec::new();
    for set in &file.sets {
        let (Some(spec), Some(chain)) = (file.chains.get(&set.chain), chains.get(&set.chain))
        else {
            continue;
        };
        let least = least_errors(set, spec);
        let note = least_note(set, spec, &least);
        for config in configs {
            let mut r = run_set(&SetRun {
                set,
                spec,
                chain,
                config,
                crit: &crit,
                repeat,
                least: &least,
            });
            r.least_note = note;
            results.push(r);
        }
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = r#"{"format": "ik-cases/1",
      "chains": {"two": {"joints": [
        {"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [-3.14, 3.14]},
        {"name": "b", "type": "revolute", "offset": [1, 0, 0], "axis": [0, 0, 1], "limits": [-3.0, 3.0]}],
        "effector_offset": [1, 0, 0]}},
      "sets": [{"name": "two", "chain": "two", "goal": "position", "cases": [
        {"id": "r", "reachable": true, "target": {"position": [1.2, 0.8, 0]}, "q0": [0, 0]},
        {"id": "u", "reachable": false, "target": {"position": [3, 0, 0]}, "q0": [0, 0], "min_position_error": 1.0}]}]}"#;

    #[test]
    fn the_default_solver_reaches_and_never_claims_the_unreachable() {
        let file = CasesFile::parse(TWO, "two").unwrap();
        let results = run_file(&file, &[Method::Dls, Method::Fabrik], 2).unwrap();
        assert_eq!(results.len(), 2);
        let dls = &results[0];
        assert!(dls.skipped.is_none());
        assert!(dls.outcomes[0].verdict.success && dls.outcomes[0].verdict.position_error < 1e-4);
        let u = &dls.outcomes[1];
        assert!(!u.verdict.success && !u.claimed && !u.verdict.nan);
        // Stretched straight at the target: 1 short of it, the least error possible.
        let e = u.verdict.position_error;
        assert!((e - 1.0).abs() < 1e-6, "{e}");
        // The search finds the same least error (straight at the target is inside the box).
        let least = u.least_err.unwrap();
        assert!((least - 1.0).abs() < 1e-9, "{least}");
        assert_eq!(dls.outcomes[0].least_err, None);
    }

    #[test]
    fn a_files_least_error_is_used_instead_of_searching() {
        let text = TWO.replace(
            "\"min_position_error\": 1.0",
            "\"min_position_error\": 1.0, \"least_position_error\": 0.5",
        );
        let file = CasesFile::parse(&text, "two").unwrap();
        let results = run_file(&file, &[Method::Dls], 1).unwrap();
        assert_eq!(results[0].outcomes[1].least_err, Some(0.5));
        let bad = TWO.replace(
            "\"min_position_error\": 1.0",
            "\"least_position_error\": -1",
        );
        assert!(matches!(
            CasesFile::parse(&bad, "two"),
            Err(CasesError::Invalid(m)) if m.contains("least_position_error")
        ));
    }

    #[test]
    fn a_set_without_least_errors_says_why() {
        let file = CasesFile::parse(TWO, "two").unwrap();
        assert_eq!(
            run_file(&file, &[Method::Dls], 1).unwrap()[0].least_note,
            None
        );
        // Only the reachable case: nothing to compare.
        let reach_only = TWO.replace(
            r#",
        {"id": "u", "reachable": false, "target": {"position": [3, 0, 0]}, "q0": [0, 0], "min_position_error": 1.0}"#,
            "",
        );
        let file = CasesFile::parse(&reach_only, "two").unwrap();
        let r = &run_file(&file, &[Method::Dls], 1).unwrap()[0];
        assert_eq!(r.least_note, Some("no unreachable cases"));
        // A free shoulder: the search does not apply, and the table and JSON say so.
        let free = TWO
            .replace(
                r#"{"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0, 0, 1], "limits": [-3.14, 3.14]}"#,
                r#"{"name": "a", "type": "free", "offset": [0, 0, 0], "swing": [1.0]}"#,
            )
            .replace("\"q0\": [0, 0]", "\"q0\": [0, 0, 0, 0]");
        let file = CasesFile::parse(&free, "two").unwrap();
        let rows = run_file(&file, &[Method::Dls], 1).unwrap();
        let note = rows[0].least_note.unwrap();
        assert!(note.starts_with("a free joint or a branch"), "{note}");
        let shown: Vec<&SetResult> = rows.iter().collect();
        let table = super::super::report::table(&shown, &file.criterion(), 1);
        assert!(
            table.contains("least_* of two: not computed: a free joint"),
            "{table}"
        );
        let json = super::super::report::summary(&shown);
        assert_eq!(json["results"][0]["unreachable"]["least_note"], note);
    }

    #[test]
    fn a_file_without_sets_is_an_error_not_an_empty_table() {
        let file =
            CasesFile::parse(r#"{"format": "ik-cases/1", "chains": {}, "sets": []}"#, "f").unwrap();
        assert!(matches!(
            run_file(&file, &[Method::Dls], 1),
            Err(CasesError::Invalid(m)) if m.contains("no sets")
        ));
    }

    #[test]
    fn a_chain_that_cannot_be_built_is_invalid() {
        let text = TWO.replace("\"revolute\", \"offset\": [1", "\"screw\", \"offset\": [1");
        let file = CasesFile::parse(&text, "two").unwrap();
        assert!(matches!(
            run_file(&file, &[Method::Dls], 1),
            Err(CasesError::Invalid(m)) if m.contains("unknown type `screw`")
        ));
    }
}
