//! `:ik EFFECTOR -> (x, y, z) [using METHOD(k: v, ..)]` (solve, apply, report; methods and
//! parameters from the one table, [`crate::ik::params::METHODS`]) and `:compare` (every
//! method on the same goal, in a table). `:export` waits for the export layer.

use std::fmt::Write;
use std::time::Instant;

use glam::DVec3;

use super::args::parse_vec3;
use super::diag::{ReplError, did_you_mean, span};
use super::edit::find_point;
use super::state::{CmdResult, ReplState};
use crate::ik::params::{METHODS, ParamUnit, ParamValue, find_method, method_list};
use crate::ik::{IkGoal, IkReport, Method, MethodConfig, Movable};
use crate::pose::Pose;
use crate::render::RenderTarget;
use crate::skeleton::{PointId, Skeleton};

/// Iteration budget of `:ik` and `:compare` (the language's default too).
pub const IK_ITERATIONS: usize = crate::ik::params::DEFAULT_ITERATIONS;

/// A parsed `EFFECTOR -> (x, y, z) [using METHOD]`.
struct IkArgs {
    point: PointId,
    target: DVec3,
    method: Option<MethodConfig>,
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
            let method = parse_method(m, m_at)?;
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

/// `NAME` or `NAME(k: v, ..)` (numbers in SI units, a direction as `(x, y, z)`), checked
/// against the table of methods and parameters.
fn parse_method(text: &str, at: usize) -> Result<MethodConfig, ReplError> {
    let (name, params) = match text.find('(') {
        Some(open) => (text[..open].trim_end(), Some(open)),
        None => (text, None),
    };
    let row = find_method(name).ok_or_else(|| ReplError::UnknownName {
        what: "IK method",
        name: name.into(),
        context: String::new(),
        span: span(at, at + name.len()),
        help: did_you_mean(
            name,
            METHODS
                .iter()
                .flat_map(|m| std::iter::once(m.name).chain(m.aliases.iter().copied())),
        )
        .or_else(|| Some(format!("methods: {}", method_list()))),
    })?;
    let mut config = MethodConfig::new(row.method);
    let Some(open) = params else {
        return Ok(config);
    };
    let bad = |message: String, from: usize, to: usize| ReplError::Usage {
        message,
        span: span(at + from, at + to.max(from + 1)),
        label: "here".into(),
        help: Some(format!(
            "`{}` takes: {} (numbers in metres or radians), e.g. `using {}({}: {})`",
            row.name,
            row.param_list(),
            row.name,
            row.params.first().map_or("", |p| p.name),
            row.params
                .first()
                .map_or_else(String::new, |p| match p.example {
                    ParamValue::Number(v) => v.to_string(),
                    ParamValue::Direction(d) => format!("({}, {}, {})", d.x, d.y, d.z),
                })
        )),
    };
    let Some(inner) = text[open + 1..].strip_suffix(')') else {
        return Err(bad(
            "the parameter list has no closing `)`".into(),
            open,
            text.len(),
        ));
    };
    // Split at commas outside parentheses (a direction holds its own).
    let mut items = Vec::new();
    let (mut depth, mut start) = (0usize, 0usize);
    for (i, c) in inner.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                items.push((start, &inner[start..i]));
                start = i + 1;
            }
            _ => {}
        }
    }
    if !inner[start..].trim().is_empty() || !items.is_empty() {
        items.push((start, &inner[start..]));
    }
    for (off, item) in items {
        let from = open + 1 + off;
        let to = from + item.len();
        let Some((key, value)) = item.split_once(':') else {
            return Err(bad(
                format!("expected `name: value`, found `{}`", item.trim()),
                from,
                to,
            ));
        };
        let key = key.trim();
        let Some(param) = row.param(key) else {
            return Err(bad(
                format!("`{}` has no parameter `{key}`", row.name),
                from,
                to,
            ));
        };
        let value = if param.unit == ParamUnit::Direction {
            ParamValue::Direction(parse_vec3(value, at + from + key.len() + 1)?)
        } else {
            match value.trim().parse::<f64>() {
                Ok(v) => ParamValue::Number(v),
                Err(_) => {
                    return Err(bad(
                        format!("`{key}` takes a number, found `{}`", value.trim()),
                        from,
                        to,
                    ));
                }
            }
        };
        config.set(key, value).map_err(|m| bad(m, from, to))?;
    }
    Ok(config)
}

/// Solves one goal with `method` from `pose` (changed in place); the report and the time.
fn solve(
    method: MethodConfig,
    skeleton: &Skeleton,
    pose: &mut Pose,
    goal: &IkGoal,
) -> (Result<IkReport, String>, f64) {
    let solver = method.solver();
    let mut goals = [*goal];
    method.apply_tolerance(&mut goals, &[false]);
    let started = Instant::now();
    let report = solver
        .solve(skeleton, pose, &goals)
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
        let method = a.method.unwrap_or_else(|| MethodConfig::new(Method::Dls));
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
            method.to_source(),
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
            match solve(MethodConfig::new(method), skeleton, &mut pose, &goal) {
                (Ok(r), us) => {
                    let _ = writeln!(
                        out,
                        "{:<10} {:<9} {:>10} {:>12.3e} {:>10.0}  {}",
                        method.spec().name,
                        if r.converged { "yes" } else { "no" },
                        r.iterations,
                        r.position_error,
                        us,
                        r.stop.name()
                    );
                }
                (Err(e), _) => {
                    let _ = writeln!(out, "{:<10} {:<9} {e}", method.spec().name, "-");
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
