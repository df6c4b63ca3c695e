//! What the files can hold: every skeleton's rest, every pose and every key of an animation
//! is put through the core's forward kinematics ([`crate::report::first_unfit`], the rule
//! the evaluator and the importer ask too), and the value that takes a joint past what `eval`
//! prints or `run` writes is an error at its span. Each value is finite on its own (the
//! expression checker refuses `1e999`), but a slide of `1e308` on top of an offset of `1e308`
//! is not, and a slide of `1e39` m is finite but past the f32 that glTF holds.
//!
//! The checker computes a pose as the evaluator does ([`crate::lang::eval::posed`]: the base,
//! the values set, the limits applied), so a pose it passes is the pose `eval` makes. A
//! solve's result and an animation's sampled frames are only known by solving and sampling:
//! the evaluator checks those (`kinema check` evaluates, so it reports them too).

use crate::fk::WorldTransforms;
use crate::lang::ast::{PoseBody, Span};
use crate::lang::check::expr::Sink;
use crate::lang::check::program::{Assigned, JointKindDef, SkeletonDef};
use crate::lang::diag::LangError;
use crate::pose::Pose;
use crate::report::{MAX_SKIN_JOINTS, Unfit, first_unfit, point_name};
use crate::skeleton::Skeleton;

/// The help of an offset that does not fit.
const OFFSET_HELP: &str = "offsets are in metres (a unit suffix converts: `mm`, `cm`); a length \
                           this large is a slip of the exponent or the unit";

/// The help of a slide or a root position that does not fit.
const LENGTH_HELP: &str = "lengths are in metres (a unit suffix converts: `mm`, `cm`); a length \
                           this large is a slip of the exponent or the unit";

/// The help of a pose or key value that does not fit.
const VALUE_HELP: &str = "lengths are in metres (a unit suffix converts: `mm`, `cm`) and angles \
                          need their unit (`deg`, `rad`); a value this large is a slip of the \
                          exponent or the unit";

/// Where the rest of a skeleton comes from, for the span of its error.
pub(crate) enum RestSpans<'a> {
    /// Declared: the span of each joint's offset (its name when it has none), by the
    /// skeleton's joint index.
    Offsets(&'a [Span]),
    /// Made by a generator: its path.
    Generated(Span),
}

/// The core skeleton of `def` when its rest fits what the files hold, else `None`: the
/// error is reported at the offset of the first joint that does not fit (its name then says
/// why). `None` without an error when the core refuses `def` (the checker has said why).
pub(crate) fn rest(def: &SkeletonDef, spans: RestSpans<'_>, sink: &mut Sink) -> Option<Skeleton> {
    let sk = crate::lang::eval::build_skeleton(def).ok()?;
    if sk.len() > MAX_SKIN_JOINTS {
        let span = match spans {
            RestSpans::Offsets(_) => def.origin.span,
            RestSpans::Generated(path) => path,
        };
        sink.errors.push(LangError::Value {
            message: format!(
                "skeleton `{}` has {} joints; a glTF skin holds at most {MAX_SKIN_JOINTS}",
                def.name,
                sk.len()
            ),
            label: "too many joints for a glTF file".to_owned(),
            span: span.into(),
            help: Some("split the skeleton, or make fewer joints".to_owned()),
        });
        return None;
    }
    let mut world = WorldTransforms::new(&sk);
    let Some((at, why)) = first_unfit(&sk, &Pose::rest(&sk), &mut world, true) else {
        return Some(sk);
    };
    let name = point_name(&sk, at);
    let k = def.find(name);
    let (span, label) = match spans {
        RestSpans::Offsets(offsets) => {
            let span = k.and_then(|k| offsets.get(k)).copied();
            let label = match why {
                Unfit::World => "this offset takes the chain past f64",
                Unfit::Local => "this offset is past f32",
                Unfit::Rest => "this offset takes the chain past f32",
            };
            (span.unwrap_or(def.origin.span), label)
        }
        RestSpans::Generated(path) => (path, "the skeleton this generator makes"),
    };
    let message = match why {
        Unfit::World => format!(
            "`{name}` rests past the largest number from the origin: the offsets up the chain \
             add up past {} m",
            why.bound()
        ),
        Unfit::Local => format!(
            "the offset of `{name}` is past {} m, the largest number a glTF file holds (f32)",
            why.bound()
        ),
        Unfit::Rest => format!(
            "`{name}` rests farther than {} m from the origin, the largest number a glTF file \
             holds (f32): the offsets up the chain add up past it",
            why.bound()
        ),
    };
    sink.errors.push(LangError::Value {
        message,
        label: label.to_owned(),
        span: span.into(),
        help: Some(OFFSET_HELP.to_owned()),
    });
    None
}

/// The spans of `values`' expressions in `body` (where a value's assignment is not found,
/// the assignment's span): what a pose error points at. The assignments are looked up by
/// span through one map (a search of the body for each value made a key of 20,000 joints
/// cost 4 x 10^8 comparisons: 80 % of importing a 20,000-joint BVH).
pub(crate) fn value_spans(body: &PoseBody, values: &[Assigned]) -> Vec<Span> {
    let by_span: std::collections::HashMap<Span, Span> = body
        .assignments
        .iter()
        .rev()
        .map(|a| (a.span, a.value.span))
        .collect();
    values
        .iter()
        .map(|v| {
            by_span
                .get(&v.origin.span)
                .copied()
                .unwrap_or(v.origin.span)
        })
        .collect()
}

/// A pose to check: what it is called in messages and where its values are written.
pub(crate) struct Posed<'a> {
    /// "pose `p`", "the key at 0.5 s".
    pub(crate) what: String,
    /// The values set on the base.
    pub(crate) values: &'a [Assigned],
    /// The span of each value's expression ([`value_spans`]).
    pub(crate) spans: &'a [Span],
    /// Where the pose is declared, for an error no value is to blame for.
    pub(crate) fallback: Span,
}

/// `base` with `p`'s values set and clamped, as the evaluator makes it, when every point of
/// it fits what the files hold; else `None`, the error reported at the value nearest the
/// point that does not fit (its own value, else the nearest one up its chain).
pub(crate) fn pose(
    sk: &Skeleton,
    def: &SkeletonDef,
    base: Pose,
    p: &Posed<'_>,
    sink: &mut Sink,
) -> Option<Pose> {
    let (pose, refused) = crate::lang::eval::posed(sk, def, base, p.values);
    let span_of = |i: usize| p.spans.get(i).copied().unwrap_or(p.fallback);
    if let Some((origin, why)) = refused.first() {
        let i = p.values.iter().position(|v| v.origin == *origin);
        sink.errors.push(LangError::Value {
            message: format!("{}: {why}", p.what),
            label: "the kinematics core refuses this value".to_owned(),
            span: i.map_or(origin.span, span_of).into(),
            help: Some(VALUE_HELP.to_owned()),
        });
        return None;
    }
    let mut world = WorldTransforms::new(sk);
    let Some((at, why)) = first_unfit(sk, &pose, &mut world, false) else {
        return Some(pose);
    };
    let name = point_name(sk, at);
    // The value to blame: on the point's own joint, else the nearest one up its chain.
    let chain = std::iter::successors(def.find(name), |&k| def.joints.get(k)?.parent);
    let blamed = chain
        .filter(|&k| {
            !matches!(
                def.joints.get(k).map(|j| &j.kind),
                Some(JointKindDef::Effector)
            )
        })
        .find_map(|k| p.values.iter().position(|v| v.joint == k));
    let span = blamed.map_or(p.fallback, span_of);
    let is_root = def.find(name).is_some_and(|k| k == 0);
    let (message, label, help) = match why {
        Unfit::Local => (
            format!(
                "{} moves `{name}` more than {} m from {}, the largest number a glTF file \
                 holds (f32)",
                p.what,
                why.bound(),
                if is_root { "the origin" } else { "its parent" }
            ),
            format!("this value takes `{name}` past f32"),
            LENGTH_HELP,
        ),
        Unfit::World | Unfit::Rest => (
            format!(
                "{} puts `{name}` past the largest number: the offsets and coordinates up the \
                 chain add up past {} m",
                p.what,
                Unfit::World.bound()
            ),
            "this value takes the chain past f64".to_owned(),
            VALUE_HELP,
        ),
    };
    sink.errors.push(LangError::Value {
        message,
        label,
        span: span.into(),
        help: Some(help.to_owned()),
    });
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::check::program::{JointValue, Origin};
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};
    use glam::DVec3;

    /// `root r at (0, root_y, 0)` with `count` hinges under it, each `y` above its parent,
    /// as the checker's program holds it.
    fn def_of(root_y: f64, y: f64, count: usize) -> SkeletonDef {
        let mut b = SkeletonBuilder::new("t");
        let mut parent = b.add_root("r", DVec3::Y * root_y).unwrap();
        for i in 0..count {
            let def = JointDef::new(
                format!("j{i}"),
                JointKind::Hinge { axis: DVec3::X },
                DVec3::Y * y,
            );
            parent = b.add_joint(parent, def).unwrap();
        }
        let origin = Origin {
            file: 0,
            span: Span::new(0, 1),
        };
        crate::lang::check::built_skeleton_def("t", &b.build().unwrap(), origin)
    }

    fn message(sink: &Sink) -> String {
        sink.errors
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn a_rest_is_refused_at_the_first_offset_past_what_files_hold() {
        let spans: Vec<Span> = (0..3).map(|k| Span::new(10 * k, 10 * k + 5)).collect();
        for (root, y, says, at) in [
            (1.0, 0.5, None, 0),
            (1e39, 0.5, Some("the offset of `r` is past 3.4e38 m"), 0),
            (
                3e38,
                3e38,
                Some("`j0` rests farther than 3.4e38 m from the origin"),
                1,
            ),
        ] {
            let mut sink = Sink::default();
            let core = rest(&def_of(root, y, 2), RestSpans::Offsets(&spans), &mut sink);
            assert_eq!(core.is_some(), says.is_none(), "{}", message(&sink));
            if let Some(says) = says {
                assert!(message(&sink).contains(says), "{}", message(&sink));
                let LangError::Value { span, .. } = &sink.errors[0] else {
                    panic!("{}", message(&sink));
                };
                assert_eq!(span.offset(), spans[at].start);
            }
        }
    }

    #[test]
    fn a_skeleton_no_gltf_skin_can_hold_is_refused() {
        let mut sink = Sink::default();
        let def = def_of(0.0, 0.01, MAX_SKIN_JOINTS);
        assert!(rest(&def, RestSpans::Generated(Span::new(3, 9)), &mut sink).is_none());
        assert!(
            message(&sink).contains("has 65536 joints; a glTF skin holds at most 65535"),
            "{}",
            message(&sink)
        );
    }

    #[test]
    fn a_value_is_blamed_where_it_is_written() {
        // `j1` turned by 90 degrees is fine; the root moved past f32 is not, at its value.
        let def = def_of(1.0, 0.5, 2);
        let sk = crate::lang::eval::build_skeleton(&def).unwrap();
        let at = |k: usize| Origin {
            file: 0,
            span: Span::new(100 * k, 100 * k + 50),
        };
        let values = [
            Assigned {
                joint: 2,
                value: JointValue::Coords(vec![1.5]),
                origin: at(1),
            },
            Assigned {
                joint: 0,
                value: JointValue::RootPosition(DVec3::new(0.0, -1e39, 0.0)),
                origin: at(2),
            },
        ];
        let spans = [Span::new(110, 115), Span::new(220, 225)];
        fn posed<'a>(values: &'a [Assigned], spans: &'a [Span]) -> Posed<'a> {
            Posed {
                what: "pose `p`".to_owned(),
                values,
                spans,
                fallback: Span::new(0, 1),
            }
        }
        let mut sink = Sink::default();
        assert!(
            pose(
                &sk,
                &def,
                Pose::rest(&sk),
                &posed(&values[..1], &spans),
                &mut sink
            )
            .is_some()
        );
        assert!(sink.errors.is_empty());
        assert!(
            pose(
                &sk,
                &def,
                Pose::rest(&sk),
                &posed(&values, &spans),
                &mut sink
            )
            .is_none()
        );
        let text = message(&sink);
        assert!(
            text.contains("pose `p` moves `r` more than 3.4e38 m from the origin"),
            "{text}"
        );
        let LangError::Value { span, .. } = &sink.errors[0] else {
            panic!("{text}");
        };
        assert_eq!(span.offset(), 220);
    }
}
