//! Where the REPL meets the language: evaluating the session's source into a model, reading a
//! `:set` value as a pose block would, and formatting saved scripts.
//!
//! INTERIM (until `src/lang` lands on main): no evaluator is available, so statements and
//! `:load` report that, and `:set` reads numbers with units directly.

use glam::DVec3;

use super::args::{parse_length, parse_vec3};
use super::diag::{ReplError, span};
use super::session::Source;
use super::state::{CmdResult, Fail, ReplState};
use crate::math::quat_from_wxyz;
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::JointKind;

/// A `:set` value read by the language: a pose from rest with only that joint set, and the
/// rendered warnings (a value outside a limit, say).
#[derive(Debug, Clone)]
pub struct JointSet {
    /// The pose from rest with the joint set.
    pub pose: Pose,
    /// Rendered warnings.
    pub warnings: Vec<String>,
}

impl ReplState {
    /// Evaluates `source` into a model and its rendered warnings.
    pub(super) fn evaluate(&self, source: &Source) -> Result<(Model, Vec<String>), Fail> {
        let _ = source;
        Err(Fail::Rendered("error: the Kinema language is not in this build yet\n".into()))
    }

    /// A language statement typed at the prompt.
    pub(super) fn statement(&mut self, entry: &str) -> CmdResult {
        let _ = entry;
        Err(Fail::Rendered("error: the Kinema language is not in this build yet\n".into()))
    }

    /// Formats a script with the language's formatter (`None` if it does not parse).
    pub(super) fn format_source(&self, text: &str) -> Option<String> {
        let _ = text;
        None
    }

    /// Reads `value` (typed at byte `value_at`) for `target` (`joint` or `root.field`) of the
    /// skeleton `skeleton`.
    pub(super) fn joint_value(&self, skeleton: &str, target: &str, value: &str, value_at: usize) -> Result<JointSet, Fail> {
        let Some(s) = self.doc.model.find_skeleton(skeleton).and_then(|i| self.doc.model.skeleton(i)) else {
            return Err(Fail::Rendered(format!("error: no skeleton `{skeleton}`\n")));
        };
        let (joint_name, field) = target.split_once('.').map_or((target, None), |(j, f)| (j, Some(f)));
        let id = s.find(joint_name).map_err(|e| Fail::Rendered(format!("error: {e}\n")))?;
        let mut pose = Pose::rest(s);
        let lead = value.len() - value.trim_start().len();
        let end = value_at + value.trim_end().len();
        let bad = |message: String| ReplError::BadValue {
            message,
            span: span(value_at + lead, end),
            label: "this value".into(),
            help: Some(super::inspect::value_shape(s, id).into()),
        };
        let parts: Vec<&str> = {
            let t = value.trim();
            match t.strip_prefix('(').and_then(|b| b.strip_suffix(')')) {
                Some(inner) => inner.split(',').collect(),
                None => vec![t],
            }
        };
        let angle = |t: &str| -> Result<f64, ReplError> {
            let t = t.trim();
            if let Some(d) = t.strip_suffix("deg") {
                d.trim().parse::<f64>().map(f64::to_radians).map_err(|_| bad(format!("`{t}` is not an angle")))
            } else if let Some(r) = t.strip_suffix("rad") {
                r.trim().parse::<f64>().map_err(|_| bad(format!("`{t}` is not an angle")))
            } else {
                Err(bad(format!("`{t}` needs a unit: `deg` or `rad`")))
            }
        };
        let kind = *s.joint(id).kind();
        let fail = |e: crate::skeleton::SkeletonError| Fail::Repl(bad(e.to_string()));
        match (kind, field) {
            (JointKind::Root, Some("position")) => {
                let p: DVec3 = parse_vec3(value, value_at)?;
                pose.set_coords(s, id, &p.to_array()).map_err(fail)?;
            }
            (JointKind::Root, Some("orientation")) | (JointKind::Free, None) => {
                let t = value.trim();
                let inner = t.strip_prefix("quat(").and_then(|b| b.strip_suffix(')')).ok_or_else(|| bad("expected quat(w, x, y, z)".into()))?;
                let n: Vec<f64> = inner.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad("expected four numbers".into()))?;
                let &[w, x, y, z] = n.as_slice() else {
                    return Err(bad("expected four numbers".into()).into());
                };
                pose.set_rotation(s, id, quat_from_wxyz(w, x, y, z)).map_err(fail)?;
            }
            (JointKind::Translational { .. }, None) => {
                let v: Vec<f64> = parts.iter().map(|p| parse_length(p, value_at)).collect::<Result<_, _>>()?;
                pose.set_coords(s, id, &v).map_err(fail)?;
            }
            (JointKind::Hinge { .. } | JointKind::Universal { .. } | JointKind::Gimbal { .. }, None) => {
                let v: Vec<f64> = parts.iter().map(|p| angle(p)).collect::<Result<_, _>>()?;
                pose.set_coords(s, id, &v).map_err(fail)?;
            }
            _ => return Err(bad(format!("`{target}` cannot be set this way")).into()),
        }
        let warnings = pose
            .limit_violations(s, 1e-9)
            .iter()
            .map(|v| format!("warning: `{joint_name}` coordinate {} is outside its limit [{}, {}]", v.coord + 1, v.limit.lo, v.limit.hi))
            .collect();
        Ok(JointSet { pose, warnings })
    }

    /// Samples every take into the model's animations (replacing earlier bakes of takes).
    pub(super) fn bake_takes(&mut self) {
        let takes = self.doc.takes.clone();
        self.doc.model.animations.retain(|a| !takes.iter().any(|t| t.name == a.name));
        for take in &takes {
            if let Some(baked) = super::bake::bake(&self.doc.model, take) {
                self.doc.model.animations.push(baked);
            }
        }
    }
}
