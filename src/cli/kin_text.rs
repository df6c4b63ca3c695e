//! Source text of values for the `.kin` writer ([`super::kin_emit`]): numbers in their
//! shortest round-trip form, vectors, quaternions `quat(w, x, y, z)`, axes, joint types and
//! limits, and comment lines. A non-finite number is recorded (the first one wins) and the
//! whole script refused, never written as text that would not parse.

use glam::{DQuat, DVec3};

use crate::skeleton::{Joint, JointKind};

/// Source text with a record of the first non-finite number written.
#[derive(Debug, Default)]
pub(super) struct Out {
    /// The source written so far.
    pub(super) text: String,
    /// What the first non-finite number was, if any.
    pub(super) bad: Option<String>,
}

impl Out {
    /// The text of `v`; a non-finite `v` is recorded (described by `what`) and written as 0.
    pub(super) fn num(&mut self, v: f64, what: &dyn Fn() -> String) -> String {
        if !v.is_finite() {
            self.bad.get_or_insert_with(what);
            return "0".to_owned();
        }
        number(v)
    }
}

/// A number that parses back to the same `f64`: plain decimal in `[1e-6, 1e15)`, else
/// exponent form; the sign as a unary minus; `-0` as `0`.
#[must_use]
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    let a = v.abs();
    let digits = if (1e-6..1e15).contains(&a) {
        format!("{a}")
    } else {
        format!("{a:e}")
    };
    if v < 0.0 {
        format!("-{digits}")
    } else {
        digits
    }
}

pub(super) fn vec3_text(out: &mut Out, v: DVec3, what: &dyn Fn() -> String) -> String {
    let [x, y, z] = v.to_array().map(|c| out.num(c, what));
    format!("({x}, {y}, {z})")
}

pub(super) fn quat_text(out: &mut Out, q: DQuat, what: &dyn Fn() -> String) -> String {
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        q
    };
    let [w, x, y, z] = [q.w, q.x, q.y, q.z].map(|c| out.num(c, what));
    format!("quat({w}, {x}, {y}, {z})")
}

pub(super) fn axis_text(out: &mut Out, a: DVec3, what: &dyn Fn() -> String) -> String {
    for (unit, name) in [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")] {
        if a == unit {
            return name.to_owned();
        }
        if a == -unit {
            return format!("-{name}");
        }
    }
    vec3_text(out, a, what)
}

/// The joint type as the grammar writes it (`free`, `gimbal(ZXY)`, `hinge(x)`, ...).
pub(super) fn kind_text(out: &mut Out, kind: &JointKind, what: &dyn Fn() -> String) -> String {
    match *kind {
        JointKind::Root | JointKind::Free => "free".to_owned(),
        JointKind::Hinge { axis } => format!("hinge({})", axis_text(out, axis, what)),
        JointKind::Universal { axis1, axis2 } => format!(
            "universal({}, {})",
            axis_text(out, axis1, what),
            axis_text(out, axis2, what)
        ),
        JointKind::Gimbal { order } => format!("gimbal({})", order.name()),
        JointKind::Translational { axes, count } => {
            let list: Vec<String> = axes
                .iter()
                .take(count)
                .map(|a| axis_text(out, *a, what))
                .collect();
            format!("translational({})", list.join(", "))
        }
    }
}

/// Backticked names in an importer note (`` `Leg.L` is named `Leg_L` ``).
pub(super) fn quoted_names(note: &str) -> Vec<&str> {
    note.split('`').skip(1).step_by(2).collect()
}

/// One line of comment text: no line breaks.
pub(super) fn comment_line(text: &str) -> String {
    text.replace(['\n', '\r'], " ")
}

/// `lo..hi` per coordinate when every coordinate of a non-free joint has a limit.
pub(super) fn limits_text(out: &mut Out, j: &Joint, what: &dyn Fn() -> String) -> Option<String> {
    let kind = j.kind();
    if let Some(st) = j.swing_twist() {
        // A free joint: its swing cone (one half-angle or two) and twist range.
        let mut parts = Vec::new();
        if let Some((ax, az)) = st.swing {
            parts.push(if ax == az {
                format!("swing: {}rad", out.num(ax, what))
            } else {
                format!(
                    "swing: ({}rad, {}rad)",
                    out.num(ax, what),
                    out.num(az, what)
                )
            });
        }
        if let Some(t) = st.twist {
            parts.push(format!(
                "twist: {}rad..{}rad",
                out.num(t.lo, what),
                out.num(t.hi, what)
            ));
        }
        return (!parts.is_empty()).then(|| parts.join(", "));
    }
    if kind.has_rotation() || kind.dof() == 0 {
        return None;
    }
    let unit = if kind.coord_is_angle() { "rad" } else { "" };
    let mut parts = Vec::new();
    for i in 0..kind.dof() {
        let l = j.limit(i)?;
        parts.push(format!(
            "{}{unit}..{}{unit}",
            out.num(l.lo, what),
            out.num(l.hi, what)
        ));
    }
    Some(parts.join(", "))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -0.5,
            1e-7,
            -3.25e-9,
            1e20,
            0.1 + 0.2,
            std::f64::consts::PI,
        ] {
            let t = number(v);
            let back: f64 = t.trim_start_matches('-').parse().unwrap();
            let back = if t.starts_with('-') { -back } else { back };
            assert_eq!(back, if v == 0.0 { 0.0 } else { v }, "{t}");
            assert!(!t.contains('+'), "{t}");
        }
    }

    #[test]
    fn notes_name_their_joints() {
        assert_eq!(
            quoted_names("`Leg.L` is named `Leg_L` (rules)"),
            vec!["Leg.L", "Leg_L"]
        );
        assert!(quoted_names("no names").is_empty());
    }
}
