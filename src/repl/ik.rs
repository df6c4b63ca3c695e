//! `:ik GOAL` (solve, apply, report) and `:compare GOAL` (every method on the same goal, in
//! a table). GOAL is what follows `ik` in a script's `solve` block, read by the language's
//! own parser and checker: `hand -> (0.4, 1.5, 0.2) using dls(damping: 0.1) chain shoulder
//! orient rot(x, 90deg) weight 1 tolerance 1mm` is accepted exactly when a `solve` block
//! accepts it, with the same diagnostics, shown against the typed line.

use std::fmt::Write;
use std::sync::Mutex;
use std::time::Instant;

use glam::DVec3;

use super::diag::ReplError;
use super::lang_bridge::MemoBackend;
use super::state::{CmdLine, CmdResult, Fail, ReplState};
use crate::lang::check::program::SolverSpec;
use crate::lang::eval::backend::{Backend, BakeRequest, SolveRequest, TargetRequest};
use crate::model::{BakedAnimation, SolveSummary};
use crate::plural::count;
use crate::pose::Pose;
use crate::render::RenderTarget;
use crate::skeleton::{PointId, Skeleton};

/// The pose the REPL's solve starts from (the working pose, written as a pose block).
const IK_START: &str = "__repl_ik_start";
/// The REPL's solve block.
const IK_SOLVE: &str = "__repl_ik";

/// One solve of the REPL's goal: the method as named, the result and the time.
struct Run {
    method: String,
    result: Result<(Pose, SolveSummary), String>,
    micros: f64,
}

/// The backend `:ik` and `:compare` evaluate with: the script's own solves go to the session's
/// memo; the REPL's solve is run fresh and timed, as written (`methods` empty) or once per
/// method of the language's table.
struct IkBackend<'a> {
    memo: &'a MemoBackend,
    methods: Vec<SolverSpec>,
    runs: Mutex<Vec<Run>>,
    /// The goals' effectors and fixed targets, as the language lowered them.
    goal: Mutex<Vec<(PointId, Option<DVec3>)>>,
    /// The method the typed goal names with `using`, if any.
    typed_method: Mutex<Option<String>>,
}

impl IkBackend<'_> {
    fn timed(&self, req: &SolveRequest<'_>) -> Run {
        let started = Instant::now();
        let result = self.memo.core().solve(req);
        // The method that ran, as the solve's report names it.
        let method = match &result {
            Ok((_, summary)) => summary.method.clone(),
            Err(_) => req
                .method
                .map_or_else(|| "dls".to_string(), |m| m.spec().name.to_string()),
        };
        Run {
            method,
            result,
            micros: started.elapsed().as_secs_f64() * 1e6,
        }
    }
}

impl Backend for IkBackend<'_> {
    fn solve(&self, req: &SolveRequest<'_>) -> Result<(Pose, SolveSummary), String> {
        if req.name != IK_SOLVE {
            return self.memo.solve(req);
        }
        if req.prioritized && !self.methods.is_empty() {
            return Err(
                "`:compare` runs every method on one goal; goals with `balance` or `priority` \
                 have one solver (use `:ik`)"
                    .to_owned(),
            );
        }
        if let Ok(mut g) = self.goal.lock() {
            let goals = req.goals.iter().map(|goal| {
                let target = match goal.target {
                    TargetRequest::Point(p) => Some(p),
                    TargetRequest::Path(..) => None,
                };
                (goal.effector, target)
            });
            *g = goals.collect();
        }
        if let (Ok(mut m), Some(spec)) = (self.typed_method.lock(), req.method) {
            *m = Some(spec.spec().name.to_string());
        }
        let runs: Vec<Run> = if self.methods.is_empty() {
            vec![self.timed(req)]
        } else {
            self.methods
                .iter()
                // After Ctrl-C the methods not yet run are left out.
                .take_while(|_| !self.memo.is_cancelled())
                .map(|spec| {
                    self.timed(&SolveRequest {
                        method: Some(spec),
                        ..req.clone()
                    })
                })
                .collect()
        };
        let answer = runs
            .iter()
            .find(|r| r.result.is_ok())
            .or(runs.first())
            .map_or_else(|| Err("no IK method".to_string()), |r| r.result.clone());
        if let Ok(mut all) = self.runs.lock() {
            all.extend(runs);
        }
        answer
    }

    fn bake(&self, req: &BakeRequest<'_>) -> Result<BakedAnimation, String> {
        self.memo.bake(req)
    }

    fn is_cancelled(&self) -> bool {
        self.memo.is_cancelled()
    }
}

/// What the language made of a typed goal.
struct Solved {
    runs: Vec<Run>,
    effector: PointId,
    target: Option<DVec3>,
    /// The goals after the first (`:ik A -> .. ; ik B -> ..`).
    more: Vec<(PointId, Option<DVec3>)>,
    warnings: Vec<String>,
    /// The method the goal named with `using`, if any.
    typed_method: Option<String>,
}

impl ReplState {
    /// Evaluates `solve __repl_ik from <working pose> { ik ARGS }` after the session's script
    /// and solves it with `methods` (empty: as written).
    fn solve_typed(&self, line: CmdLine<'_>, methods: Vec<SolverSpec>) -> Result<Solved, Fail> {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let (_, skeleton, current) = self.need_current(cmd)?;
        if args.trim().is_empty() {
            return Err(ReplError::usage("expected a goal: `EFFECTOR -> (x, y, z)` and the options of a `solve` block's `ik`".into(), cmd, Some("e.g. `:ik hand -> (0.4, 1.5, 0.2) using dls(damping: 0.1) chain shoulder`".into()))
            .into());
        }
        let start = super::save::pose_text(IK_START, skeleton, &current.pose)
            .map_err(|e| Fail::Rendered(format!("error: {e}\n")))?;
        let head = format!("solve {IK_SOLVE} from {IK_START} {{\n  ik ");
        let backend = IkBackend {
            memo: &self.memo,
            methods,
            runs: Mutex::new(Vec::new()),
            goal: Mutex::new(Vec::new()),
            typed_method: Mutex::new(None),
        };
        // Several goals are separated by `;` (each after the first written as in a solve
        // block: `ik B -> ..` or `balance over ..`): a `;` becomes a line break, one byte for
        // one, so the diagnostics still point into the typed line.
        let lines = args.replace(';', "\n");
        let (_, warnings) = self.eval_embedded(
            (&head, "\n}"),
            Some(&start),
            entry,
            (&lines, args_at),
            &backend,
        )?;
        let runs = backend.runs.into_inner().unwrap_or_default();
        let goal = backend.goal.into_inner().unwrap_or_default();
        let typed_method = backend.typed_method.into_inner().ok().flatten();
        match goal.as_slice() {
            [(effector, target), more @ ..] if !runs.is_empty() => Ok(Solved {
                runs,
                effector: *effector,
                target: *target,
                more: more.to_vec(),
                warnings,
                typed_method,
            }),
            _ => Err(ReplError::Failed {
                message: "the goal did not reach the solver".into(),
                span: cmd,
                label: "here".into(),
            }
            .into()),
        }
    }

    pub(super) fn ik_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args_at, cmd) = (line.entry, line.args_at, line.cmd);
        let mut solved = self.solve_typed(line, Vec::new())?;
        let Some(run) = std::mem::take(&mut solved.runs).into_iter().next() else {
            return Err(Fail::Rendered("error: nothing was solved\n".into()));
        };
        let (pose, report) = run.result.map_err(|message| ReplError::Failed {
            message,
            span: super::diag::span(args_at, entry.trim_end().len()),
            label: "this goal".into(),
        })?;
        let (_, skeleton, _) = self.need_current(cmd)?;
        let text = ik_text(&run.method, run.micros, &report, skeleton, &pose, &solved);
        let goals: Vec<(PointId, Option<DVec3>)> =
            std::iter::once((solved.effector, solved.target))
                .chain(solved.more.iter().copied())
                .collect();
        let names: Vec<String> = goals
            .iter()
            .map(|(p, _)| skeleton.point_name(*p).to_string())
            .collect();
        self.change(entry, move |this| {
            if let Some(c) = this.doc.current.as_mut() {
                c.pose = pose;
                c.from = None;
            }
            this.doc.targets = goals
                .iter()
                .zip(&names)
                .filter_map(|((effector, target), name)| {
                    let t = (*target)?;
                    Some(RenderTarget {
                        position_world: t,
                        point: Some(*effector),
                        label: format!("{name} -> ({}, {}, {})", t.x, t.y, t.z),
                    })
                })
                .collect();
            Ok(text)
        })
    }

    pub(super) fn compare_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let methods = crate::ik::params::METHODS
            .iter()
            .map(|m| SolverSpec::new(m.method))
            .collect();
        let solved = self.solve_typed(line, methods)?;
        if let Some(method) = &solved.typed_method {
            let at = args.find("using").map_or(args_at, |u| args_at + u);
            return Err(ReplError::Usage {
                message: format!("`:compare` runs every method, so it takes no `using {method}`"),
                span: super::diag::span(at, entry.trim_end().len()),
                label: "leave this out".into(),
                help: Some(format!("`:ik ... using {method}` solves with one method")),
            }
            .into());
        }
        let (_, skeleton, _) = self.need_current(cmd)?;
        let mut out = format!(
            "{}{} from the current pose, each method with its defaults (the pose is not changed)\n",
            skeleton.point_name(solved.effector),
            solved
                .target
                .map(|t| format!(" -> ({}, {}, {})", t.x, t.y, t.z))
                .unwrap_or_default(),
        );
        let _ = writeln!(
            out,
            "{:<10} {:<9} {:>10} {:>12} {:>10}  stop",
            "method", "converged", "iterations", "error (m)", "time (µs)"
        );
        for run in &solved.runs {
            match &run.result {
                Ok((_, r)) => {
                    let _ = writeln!(
                        out,
                        "{:<10} {:<9} {:>10} {:>12.3e} {:>10.0}  {}",
                        run.method,
                        if r.converged { "yes" } else { "no" },
                        r.iterations,
                        r.position_error,
                        run.micros,
                        r.stop_reason
                    );
                }
                Err(e) => {
                    let _ = writeln!(out, "{:<10} {:<9} {e}", run.method, "-");
                }
            }
        }
        for w in &solved.warnings {
            out.push_str(w.trim_end());
            out.push('\n');
        }
        Ok(out)
    }
}

/// What `:ik` prints of a solve by `method` (in `micros` µs): whether it converged and its
/// errors, where each goal's point ended (and its target), the balance, the warnings.
fn ik_text(
    method: &str,
    micros: f64,
    report: &SolveSummary,
    skeleton: &Skeleton,
    pose: &Pose,
    solved: &Solved,
) -> String {
    let name = skeleton.point_name(solved.effector).to_string();
    let reached = crate::fk::WorldTransforms::compute(skeleton, pose).position(solved.effector);
    let mut text = format!(
        "{}: {} in {} ({}), position error {:.2e} m",
        method,
        if report.converged {
            "converged"
        } else {
            "did not converge"
        },
        count(report.iterations, "iteration"),
        report.stop_reason,
        report.position_error,
    );
    if report.orientation_error > 0.0 {
        let _ = write!(
            text,
            ", orientation error {:.2e} rad",
            report.orientation_error
        );
    }
    let _ = write!(
        text,
        ", {:.0} µs\n{name} at ({:.4}, {:.4}, {:.4})",
        micros, reached.x, reached.y, reached.z
    );
    if let Some(t) = solved.target {
        let _ = write!(text, ", target ({}, {}, {})", t.x, t.y, t.z);
    }
    let world = crate::fk::WorldTransforms::compute(skeleton, pose);
    for (p, t) in &solved.more {
        let at = world.position(*p);
        let _ = write!(
            text,
            "\n{} at ({:.4}, {:.4}, {:.4})",
            skeleton.point_name(*p),
            at.x,
            at.y,
            at.z
        );
        if let Some(t) = t {
            let _ = write!(text, ", target ({}, {}, {})", t.x, t.y, t.z);
        }
    }
    if let Some(b) = &report.balance {
        text.push('\n');
        text.push_str(&crate::report::balance_line(b));
    }
    for w in &solved.warnings {
        text.push('\n');
        text.push_str(w.trim_end());
    }
    text
}
