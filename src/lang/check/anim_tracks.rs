//! Warnings about an animation's pins and IK goals over time: a range that reaches past
//! the animation's keys (those times are never sampled in a clamped animation, and wrap
//! around in a looping one), and two goals on one effector whose weights overlap (the
//! solver then trades one off against the other, and a pin drifts).

use crate::lang::ast::Span;
use crate::lang::check::expr::Sink;
use crate::lang::check::program::SkeletonDef;
use crate::lang::check::value::fmt_num;
use crate::lang::diag::LangError;

/// A pin or an IK goal of an animation, as the checks here need it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrackSpan {
    /// True for a pin, false for an IK goal.
    pub pin: bool,
    /// The effector (index into the skeleton's joints).
    pub effector: usize,
    /// Declared range (s).
    pub range: (f64, f64),
    /// Blend time (s), ramps outside the range.
    pub blend: f64,
    /// The statement.
    pub span: Span,
}

impl TrackSpan {
    fn what(&self, sk: &SkeletonDef) -> String {
        let name = sk
            .joints
            .get(self.effector)
            .map_or("?", |j| j.name.as_str());
        let kind = if self.pin { "pin" } else { "IK goal" };
        format!(
            "{kind} on `{name}` during {} s..{} s",
            fmt_num(self.range.0),
            fmt_num(self.range.1)
        )
    }

    /// Where the weight is above 0: `[a - blend, b + blend]`.
    fn support(&self) -> (f64, f64) {
        (self.range.0 - self.blend, self.range.1 + self.blend)
    }
}

/// Warns about ranges outside `[key_start, key_end]` (s) and overlapping goals on one
/// effector. `looping` says whether the animation cycles (with period `key_end -
/// key_start`).
pub(crate) fn warn_tracks(
    sk: &SkeletonDef,
    tracks: &[TrackSpan],
    (key_start, key_end): (f64, f64),
    looping: bool,
    sink: &mut Sink,
) {
    let eps = 1e-9;
    for t in tracks {
        let (a, b) = t.range;
        if a >= key_start - eps && b <= key_end + eps {
            continue;
        }
        let outside = b < key_start - eps || a > key_end + eps;
        let help = if looping {
            "the animation loops over its keys' range: the part outside it wraps around to the other end"
        } else if outside {
            "frames are sampled only from the first key to the last: this goal never acts"
        } else {
            "frames are sampled only from the first key to the last: the part outside is never solved"
        };
        sink.warn(LangError::TrackRange {
            message: format!(
                "{} {} the animation's keys ({} s..{} s)",
                t.what(sk),
                if outside {
                    "lies outside"
                } else {
                    "reaches past"
                },
                fmt_num(key_start),
                fmt_num(key_end)
            ),
            span: t.span.into(),
            label: if outside {
                "never sampled".to_owned()
            } else {
                "partly never sampled".to_owned()
            },
            help: Some(help.to_owned()),
        });
    }
    let period = key_end - key_start;
    for (i, first) in tracks.iter().enumerate() {
        for second in tracks.iter().skip(i + 1) {
            if first.effector != second.effector {
                continue;
            }
            let Some((lo, hi)) = overlap(first, second, (key_start, key_end), looping, period)
            else {
                continue;
            };
            sink.warn(LangError::GoalOverlap {
                message: format!(
                    "{} and {} both act over {} s..{} s",
                    second.what(sk),
                    first.what(sk),
                    fmt_num(round_ms(lo)),
                    fmt_num(round_ms(hi))
                ),
                span: second.span.into(),
                other: first.span.into(),
                help: Some(
                    "two goals on one effector pull it toward two targets and it meets neither \
                     (a pin drifts); end one goal, ramps included, before the other begins"
                        .to_owned(),
                ),
            });
        }
    }
}

fn round_ms(t: f64) -> f64 {
    (t * 1e3).round() / 1e3
}

/// The times (s) where both goals have weight above 0, within the sampled keys' range
/// (wrapped by one period in a looping animation), if any.
fn overlap(
    a: &TrackSpan,
    b: &TrackSpan,
    (key_start, key_end): (f64, f64),
    looping: bool,
    period: f64,
) -> Option<(f64, f64)> {
    let (a0, a1) = a.support();
    let shifts: &[f64] = if looping && period > 0.0 {
        &[0.0, -1.0, 1.0]
    } else {
        &[0.0]
    };
    for &k in shifts {
        let (b0, b1) = b.support();
        let (b0, b1) = (b0 + k * period, b1 + k * period);
        let lo = a0.max(b0).max(key_start);
        let hi = a1.min(b1).min(key_end);
        if hi > lo {
            return Some((lo, hi));
        }
    }
    None
}
