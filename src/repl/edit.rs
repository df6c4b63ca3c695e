//! Commands that change the working pose or the takes: `:set`, `:pose`, `:fk` (read-only,
//! here for its name lookup), `:anim`, `:key`.

use super::args::{DEFAULT_FPS, parse_time, split_word};
use super::diag::{ReplError, did_you_mean, span};
use super::inspect::{fk_text, value_text};
use super::session::{Current, Take};
use super::state::{CmdLine, CmdResult, ReplState};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton, validate_name};

/// A joint or effector of `skeleton` named `name` (typed at `at`), or the diagnostic.
pub(super) fn find_point(
    skeleton: &Skeleton,
    name: &str,
    at: usize,
    what: &'static str,
    effectors_only: bool,
) -> Result<PointId, ReplError> {
    let found = if effectors_only {
        skeleton.find_effector(name).map(PointId::Effector).ok()
    } else {
        skeleton.find_point(name).ok()
    };
    found.ok_or_else(|| {
        let mut names: Vec<&str> = skeleton.effectors().iter().map(|e| e.name()).collect();
        if !effectors_only {
            names.extend(skeleton.joints().iter().map(|j| j.name()));
        }
        ReplError::UnknownName {
            what,
            name: name.into(),
            context: format!(" in skeleton `{}`", skeleton.name()),
            span: span(at, at + name.len()),
            help: did_you_mean(name, names),
        }
    })
}

impl ReplState {
    pub(super) fn fk_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (args, args_at, cmd) = (line.args, line.args_at, line.cmd);
        let (_, skeleton, current) = self.need_current(cmd)?;
        let (word, lead, rest) = split_word(args);
        if !rest.trim().is_empty() {
            return Err(ReplError::Usage {
                message: "`:fk` takes at most one joint".into(),
                span: span(
                    args_at + args.len() - rest.trim_start().len(),
                    args_at + args.trim_end().len(),
                ),
                label: "unexpected".into(),
                help: Some("`:fk` or `:fk JOINT`".into()),
            }
            .into());
        }
        let only = if word.is_empty() {
            None
        } else {
            Some(find_point(
                skeleton,
                word,
                args_at + lead,
                "joint or effector",
                false,
            )?)
        };
        Ok(fk_text(skeleton, &current.pose, only))
    }

    pub(super) fn pose_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let (word, lead, rest) = split_word(args);
        if word.is_empty() || !rest.trim().is_empty() {
            return Err(ReplError::usage(
                "`:pose` takes one pose name".into(),
                span(cmd.offset(), entry.trim_end().len()),
                Some(format!(
                    "poses: rest{}",
                    self.doc
                        .model
                        .poses
                        .iter()
                        .map(|p| format!(", {}", p.name))
                        .collect::<String>()
                )),
            )
            .into());
        }
        let at = args_at + lead;
        self.change(entry, |this| {
            if word == "rest" {
                let (_, skeleton, _) = this.need_current(cmd)?;
                let pose = Pose::rest(skeleton);
                let name = skeleton.name().to_string();
                this.doc.current = Some(Current {
                    skeleton: name.clone(),
                    pose,
                    from: Some("rest".into()),
                });
                return Ok(format!("current pose: rest of `{name}`"));
            }
            let Some(named) = this.doc.model.find_pose(word) else {
                return Err(ReplError::UnknownName {
                    what: "pose",
                    name: word.into(),
                    context: String::new(),
                    span: span(at, at + word.len()),
                    help: did_you_mean(
                        word,
                        this.doc
                            .model
                            .poses
                            .iter()
                            .map(|p| p.name.as_str())
                            .chain(["rest"]),
                    ),
                }
                .into());
            };
            let skeleton = this
                .doc
                .model
                .skeleton(named.skeleton)
                .map(|s| s.name().to_string())
                .unwrap_or_default();
            this.doc.current = Some(Current {
                skeleton: skeleton.clone(),
                pose: named.pose.clone(),
                from: Some(word.into()),
            });
            this.doc.targets.clear();
            Ok(format!("current pose: `{word}` on `{skeleton}`"))
        })
    }

    pub(super) fn set_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let malformed = || {
            ReplError::usage("expected `JOINT = VALUE`".into(), span(cmd.offset(), entry.trim_end().len()), Some("`:set JOINT = VALUE`, e.g. `:set elbow = -45deg` or `:set pelvis.position = (0, 1, 0)`".into()))
        };
        let Some(eq) = args.find('=') else {
            return Err(malformed().into());
        };
        let target = &args[..eq];
        let value = &args[eq + 1..];
        let (name, lead, rest) = split_word(target);
        if name.is_empty() || !rest.trim().is_empty() || value.trim().is_empty() {
            return Err(malformed().into());
        }
        let (joint_name, field) = match name.split_once('.') {
            Some((j, f)) => (j, Some(f)),
            None => (name, None),
        };
        let name_at = args_at + lead;
        let (_, skeleton, _) = self.need_current(cmd)?;
        let joint = skeleton
            .find(joint_name)
            .map_err(|_| ReplError::UnknownName {
                what: "joint",
                name: joint_name.into(),
                context: format!(" in skeleton `{}`", skeleton.name()),
                span: span(name_at, name_at + joint_name.len()),
                help: did_you_mean(joint_name, skeleton.joints().iter().map(|j| j.name())),
            })?;
        let value_at = args_at + eq + 1;
        // The language reads the value exactly as in a pose block.
        let set = self.joint_value(skeleton.name(), entry, args, args_at)?;
        self.change(entry, |this| {
            let Some(current) = this.doc.current.as_mut() else {
                return Err(ReplError::NoSkeleton { span: cmd }.into());
            };
            let Some(skeleton) = this.doc.model.skeleton_named(&current.skeleton) else {
                return Err(ReplError::NoSkeleton { span: cmd }.into());
            };
            let value_span = span(value_at, args_at + args.trim_end().len());
            set_joint(current, skeleton, joint, field, &set.pose, value_span)?;
            let mut text = joint_text(current, skeleton, joint, field, name);
            for w in &set.warnings {
                text.push('\n');
                text.push_str(w.trim_end());
            }
            Ok(text)
        })
    }

    pub(super) fn anim_cmd(&mut self, entry: &str, args: &str, args_at: usize) -> CmdResult {
        let (word, lead, rest) = split_word(args);
        if word.is_empty() {
            let mut out = format!("current animation: `{}`\n", self.doc.take);
            for t in &self.doc.takes {
                let times: Vec<String> =
                    t.keys.iter().map(|(time, _)| format!("{time}s")).collect();
                out.push_str(&format!(
                    "  {} on {}: {} ({})\n",
                    t.name,
                    t.skeleton,
                    crate::plural::count(t.keys.len(), "key"),
                    times.join(", ")
                ));
                for b in &t.balance {
                    out.push_str(&format!("    {b}\n"));
                }
            }
            return Ok(out);
        }
        if !rest.trim().is_empty()
            || validate_name(word).is_err()
            || !word.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(ReplError::usage(
                format!("`{word}` is not an animation name"),
                span(args_at + lead, args_at + args.trim_end().len()),
                Some("`:anim NAME` with NAME letters, digits and `_`".into()),
            )
            .into());
        }
        self.change(entry, |this| {
            this.doc.take = word.to_string();
            Ok(format!("`:key` now records into `{word}`"))
        })
    }

    pub(super) fn key_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        if args.trim().is_empty() {
            return Err(ReplError::usage(
                "`:key` needs a time".into(),
                cmd,
                Some("`:key 0.5s` (also `500ms`, `15f`)".into()),
            )
            .into());
        }
        let fps = self
            .doc
            .takes
            .iter()
            .find(|t| t.name == self.doc.take)
            .map_or(DEFAULT_FPS, |t| t.fps);
        let time = parse_time(args, args_at, fps)?;
        self.change(entry, |this| {
            let (_, skeleton, current) = this.need_current(cmd)?;
            let (skeleton_name, pose) = (skeleton.name().to_string(), current.pose.clone());
            let take_name = this.doc.take.clone();
            if let Some(take) = this.doc.takes.iter().find(|t| t.name == take_name)
                && take.skeleton != skeleton_name
            {
                return Err(ReplError::Failed {
                    message: format!(
                        "animation `{take_name}` animates `{}`, not `{skeleton_name}`",
                        take.skeleton
                    ),
                    span: cmd,
                    label: "here".into(),
                }
                .into());
            }
            if this.doc.model.find_animation(&take_name).is_some()
                && !this.doc.takes.iter().any(|t| t.name == take_name)
            {
                return Err(ReplError::Failed {
                    message: format!("the script already defines an animation `{take_name}`"),
                    span: cmd,
                    label: "choose another name with `:anim NAME`".into(),
                }
                .into());
            }
            let take = match this.doc.takes.iter_mut().position(|t| t.name == take_name) {
                Some(i) => &mut this.doc.takes[i],
                None => {
                    this.doc.takes.push(Take {
                        name: take_name.clone(),
                        skeleton: skeleton_name.clone(),
                        fps: DEFAULT_FPS,
                        keys: Vec::new(),
                        balance: Vec::new(),
                    });
                    let last = this.doc.takes.len() - 1;
                    &mut this.doc.takes[last]
                }
            };
            let replaced = take.insert(time, pose);
            let times: Vec<String> = take.keys.iter().map(|(t, _)| format!("{t}s")).collect();
            let summary = format!(
                "{} key at {time}s in `{take_name}`: {} ({})",
                if replaced { "replaced the" } else { "added a" },
                crate::plural::count(take.keys.len(), "key"),
                times.join(", ")
            );
            this.bake_takes()?;
            let mut summary = summary;
            if let Some(baked) = this.doc.model.find_animation(&take_name) {
                for l in super::take_balance::held_lines(baked) {
                    summary.push_str("\n  ");
                    summary.push_str(&l);
                }
            }
            Ok(summary)
        })
    }
}

/// Copies `joint`'s value from `from_pose` into the current pose: coordinates unless only
/// the orientation is set (`root.orientation`), the rotation unless only the position is.
fn set_joint(
    current: &mut Current,
    skeleton: &Skeleton,
    joint: JointId,
    field: Option<&str>,
    from_pose: &Pose,
    value_span: miette::SourceSpan,
) -> Result<(), ReplError> {
    let fail = |e: crate::skeleton::SkeletonError| ReplError::Failed {
        message: e.to_string(),
        span: value_span,
        label: "this value".into(),
    };
    if field != Some("orientation") {
        current
            .pose
            .set_coords(skeleton, joint, from_pose.coords(skeleton, joint))
            .map_err(fail)?;
    }
    if skeleton.joint(joint).kind().has_rotation() && field != Some("position") {
        current
            .pose
            .set_rotation(skeleton, joint, from_pose.rotation(skeleton, joint))
            .map_err(fail)?;
    }
    current.from = None;
    Ok(())
}

/// `name = VALUE` as the joint now stands: a quaternion `(w, x, y, z)` for a rotation, else
/// its coordinates (angles in degrees).
fn joint_text(
    current: &Current,
    skeleton: &Skeleton,
    joint: JointId,
    field: Option<&str>,
    name: &str,
) -> String {
    let kind = *skeleton.joint(joint).kind();
    if kind.has_rotation() && field != Some("position") {
        let [w, x, y, z] = crate::math::quat_to_wxyz(current.pose.rotation(skeleton, joint));
        format!("{name} = quat({w:.4}, {x:.4}, {y:.4}, {z:.4})")
    } else {
        let shown: Vec<String> = current
            .pose
            .coords(skeleton, joint)
            .iter()
            .map(|&v| value_text(v, kind.coord_is_angle()))
            .collect();
        format!("{name} = {}", shown.join(", "))
    }
}
