//! Warnings about what the evaluator made, which the checker cannot see: gimbal joints near
//! lock in sampled frames (between keys too) and in IK results, and animation IK goals out
//! of reach at some frames. Each points at the item in the script.

use crate::anim::GOAL_MISS_TOLERANCE;
use crate::lang::check::program::{Origin, Program};
use crate::lang::diag::LangError;
use crate::lang::report::Diagnostic;
use crate::model::{LockSite, Model};

/// The warnings of an evaluated `program`'s `model`, in model order.
#[must_use]
pub fn eval_warnings(program: &Program, model: &Model) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut push = |origin: Origin, error: LangError| {
        if let Some(file) = program.files.get(origin.file) {
            out.push(Diagnostic::new(error, file.clone()));
        }
    };
    for finding in model.gimbal_findings() {
        let origin = match &finding.site {
            // Poses the checker saw value by value are its business; a solved pose is an
            // IK result it could not see (a pose `from` one inherits its warning).
            LockSite::Pose { name, .. } => program
                .poses
                .iter()
                .find(|p| &p.name == name && p.solve.is_some())
                .map(|p| p.origin),
            LockSite::Animation { name, .. } => program
                .animations
                .iter()
                .find(|a| &a.name == name)
                .map(|a| a.origin),
        };
        let Some(origin) = origin else { continue };
        push(
            origin,
            LangError::GimbalLockAt {
                message: finding.message(),
                span: origin.span.into(),
                help: Some(format!(
                    "near lock the first and third axes of {} line up and one degree of freedom \
                     is lost; key the joint away from a middle angle of ±90deg, or make it `free`",
                    finding.order
                )),
            },
        );
    }
    for baked in &model.animations {
        let Some(def) = program.animations.iter().find(|a| a.name == baked.name) else {
            continue;
        };
        // The backend reports goals in the order of the animation's `ik` statements.
        for (metric, track) in baked.goals.iter().map(|g| &g.reached).zip(&def.ik) {
            if metric.frames_missed == 0 {
                continue;
            }
            let origin = track.what.goal.origin;
            push(
                origin,
                LangError::GoalUnreached {
                    message: format!(
                        "IK goal on `{}` misses its target by up to {:.3} m (at {:.3} s): {} of {} \
                         frames in {} s..{} s are farther than {} m",
                        metric.measured.effector_name,
                        metric.error_max,
                        metric.worst_time,
                        metric.frames_missed,
                        metric.measured.frames,
                        metric.measured.range[0],
                        metric.measured.range[1],
                        GOAL_MISS_TOLERANCE
                    ),
                    span: origin.span.into(),
                    help: Some(
                        "the target is out of the limb's reach (or blocked by joint limits) \
                         there: move it, shorten the range, or let more joints move"
                            .to_owned(),
                    ),
                },
            );
        }
    }
    out
}
