//! `:ik EFFECTOR -> (x, y, z) [using METHOD]` (solve, apply, report) and `:compare` (every
//! method on the same goal, in a table). `:export` waits for the export layer.

use std::fmt::Write;
use std::time::Instant;

use glam::DVec3;

use super::args::parse_vec3;
use super::diag::{ReplError, did_you_mean, span};
use super::edit::find_point;
use super::state::{CmdResult, ReplState};
use crate::ik::{IkGoal, IkReport, Method, Movable};
use crate::pose::Pose;
use crate::render::RenderTarget;
use crate::skeleton::{PointId, Skeleton};

/// Iteration budget of `:ik` and `:compare` (the language's default too).
pub const IK_ITERATIONS: usize = 200;

/// A parsed `EFFECTOR -> (x, y, z) [using METHOD]`.
struct IkArgs {
    point: PointId,
    target: DVec3,
    method: Option<Method>,
}

fn usage(entry: &str, cmd: miette::SourceSpan, name: &str, with_method: bool) -> ReplError {
    ReplError::Usage {
        message: format!(
            "expected `{name} EFFECTOR -> (x, y, z){}`",
            if with_method { " [using METHOD]" } else { "" }
        ),
        span: span(cmd.offset(), entry.trim_end().len()),
        label: "here".into(),
        help: Some(format!("e.g. `{name} hand -> (0.4, 1.5, 0.2)`")),
    }
}

fn parse_ik_args(
    skeleton: &Skeleton,
    entry: &str,
    args: &str,
    args_at: usize,
    cmd: miette::SourceSpan,
    name: &str,
    with_method: bool,
) -> Result<IkArgs, ReplError> {
    let arrow = args
        .find("->")
        .ok_or_else(|| usage(entry, cmd, name, with_method))?;
    let effector = args[..arrow].trim();
    if effector.is_empty() || effector.contains(char::is_whitespace) {
        return Err(usage(entry, cmd, name, with_method));
    }
    let effector_at = args_at + args[..arrow].find(effector).unwrap_or(0);
    let point = find_point(skeleton, effector, effector_at, "effector or joint", false)?;
    let rest = &args[arrow + 2..];
    let rest_at = args_at + arrow + 2;
    let (target_text, method) = match rest.find(" using ") {
        Some(u) => {
            let m = rest[u + 7..].trim();
            let m_at = rest_at + u + 7 + (rest[u + 7..].len() - rest[u + 7..].trim_start().len());
            if !with_method {
                return Err(usage(entry, cmd, name, false));
            }
            let method = Method::from_name(m).ok_or_else(|| ReplError::UnknownName {
                what: "IK method",
                name: m.into(),
                context: String::new(),
                span: span(m_at, m_at + m.len()),
                help: did_you_mean(m, Method::ALL.iter().map(|m| m.name())).or_else(|| {
                    Some(format!(
                        "methods: {}",
                        Method::ALL
                            .iter()
                            .map(|m| m.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                }),
            })?;
            (&rest[..u], Some(method))
        }
        None => (rest, None),
    };
    let target = parse_vec3(target_text, rest_at)?;
    Ok(IkArgs {
        point,
        target,
        method,
    })
}

/// Solves one goal with `method` from `pose` (changed in place); the report and the time.
fn solve(
    method: Method,
    skeleton: &Skeleton,
    pose: &mut Pose,
    goal: &IkGoal,
) -> (Result<IkReport, String>, f64) {
    let solver = method.solver(IK_ITERATIONS);
    let started = Instant::now();
    let report = solver
        .solve(skeleton, pose, std::slice::from_ref(goal))
        .map_err(|e| e.to_string());
    (report, started.elapsed().as_secs_f64() * 1e6)
}

fn goal_for(point: PointId, target: DVec3) -> IkGoal {
    let mut goal = IkGoal::position(point, target);
    goal.movable = Movable::PathToRoot {
        include_root: false,
    };
    goal
}

impl ReplState {
    pub(super) fn ik_cmd(
        &mut self,
        entry: &str,
        args: &str,
        args_at: usize,
        cmd: miette::SourceSpan,
    ) -> CmdResult {
        let (_, skeleton, current) = self.need_current(cmd)?;
        let a = parse_ik_args(skeleton, entry, args, args_at, cmd, ":ik", true)?;
        let method = a.method.unwrap_or(Method::Dls);
        let goal = goal_for(a.point, a.target);
        let mut pose = current.pose.clone();
        let (report, micros) = solve(method, skeleton, &mut pose, &goal);
        let report = report.map_err(|message| ReplError::Failed {
            message,
            span: span(args_at, entry.trim_end().len()),
            label: "this goal".into(),
        })?;
        let name = skeleton.point_name(a.point).to_string();
        let reached = crate::fk::WorldTransforms::compute(skeleton, &pose).position(a.point);
        let t = a.target;
        let text = format!(
            "{}: {} in {} iterations ({}), position error {:.2e} m, {:.0} µs\n{name} at ({:.4}, {:.4}, {:.4}), target ({}, {}, {})",
            method.name(),
            if report.converged {
                "converged"
            } else {
                "did not converge"
            },
            report.iterations,
            report.stop.name(),
            report.position_error,
            micros,
            reached.x,
            reached.y,
            reached.z,
            t.x,
            t.y,
            t.z,
        );
        self.change(entry, move |this| {
            if let Some(c) = this.doc.current.as_mut() {
                c.pose = pose;
                c.from = None;
            }
            this.doc.targets = vec![RenderTarget {
                position_world: t,
                point: Some(a.point),
                label: format!("{name} -> ({}, {}, {})", t.x, t.y, t.z),
            }];
            Ok(text)
        })
    }

    pub(super) fn compare_cmd(
        &mut self,
        entry: &str,
        args: &str,
        args_at: usize,
        cmd: miette::SourceSpan,
    ) -> CmdResult {
        let (_, skeleton, current) = self.need_current(cmd)?;
        let a = parse_ik_args(skeleton, entry, args, args_at, cmd, ":compare", false)?;
        let goal = goal_for(a.point, a.target);
        let mut out = format!(
            "{} -> ({}, {}, {}) from the current pose, {IK_ITERATIONS} iterations at most (the pose is not changed)\n",
            skeleton.point_name(a.point),
            a.target.x,
            a.target.y,
            a.target.z
        );
        let _ = writeln!(
            out,
            "{:<10} {:<9} {:>10} {:>12} {:>10}  stop",
            "method", "converged", "iterations", "error (m)", "time (µs)"
        );
        for method in Method::ALL {
            let mut pose = current.pose.clone();
            match solve(method, skeleton, &mut pose, &goal) {
                (Ok(r), us) => {
                    let _ = writeln!(
                        out,
                        "{:<10} {:<9} {:>10} {:>12.3e} {:>10.0}  {}",
                        method.name(),
                        if r.converged { "yes" } else { "no" },
                        r.iterations,
                        r.position_error,
                        us,
                        r.stop.name()
                    );
                }
                (Err(e), _) => {
                    let _ = writeln!(out, "{:<10} {:<9} {e}", method.name(), "-");
                }
            }
        }
        Ok(out)
    }

    pub(super) fn export_cmd(
        &mut self,
        args: &str,
        args_at: usize,
        cmd: miette::SourceSpan,
    ) -> CmdResult {
        let _ = (args, args_at);
        Err(ReplError::Failed {
            message: "export is not in this build yet (the export layer has not landed)".into(),
            span: cmd,
            label: "here".into(),
        }
        .into())
    }
}
